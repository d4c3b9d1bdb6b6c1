// Local frames for detail vectors (DESIGN 2.3).  The frame of a removed vertex
// is built from its one-ring only (never from the vertex itself), through two
// fixed masks: t1 = sum alpha_k p_k, t2 = sum beta_k p_k.  Both masks sum to
// zero, so a translation leaves the frame unchanged and a rotation turns it
// with the mesh: rigid motions leave the details unchanged.
#pragma once

#include <cmath>
#include "container/FormatConstants.h"
#include <cstdint>
#include <vector>

namespace awc {

// Masks for an ordered ring starting at the collapse target.  Closed ring:
// Loop's tangent masks cos(2 pi k / K), sin(2 pi k / K).  Open ring (boundary
// vertex): t1 along the boundary (last - first), t2 across it (sin-weighted
// interior ring minus the chord midpoint), signed so that t1 x t2 points to
// the same side as the triangles' normals.
void ringMasks(size_t ringSize, bool boundary, std::vector<double>& alpha, std::vector<double>& beta);

// The degenerate-ring branch of localFrame (t1, t2 from the masks too short
// or parallel): kept out of line so that the common path inlines into the
// per-vertex loops.
bool localFrameFallback(const int32_t* ring, int32_t n, const double* X, double tiny, double e[3][3]);

// Orthonormal frame rows e1, e2, e3 (= normal) of one vertex from positions X.
// A degenerate ring falls back to a frame from the ring centroid and the ring
// polygon's area vector, and to the world axes as the last resort; all
// branches depend on X and the fixed threshold `tiny` only, so encoder and
// decoder take the same one for the same positions.  Returns false when a
// fallback was used.
inline bool localFrame(const int32_t* ring, const double* alpha, const double* beta, int32_t n, const double* X,
                       double tiny, double e[3][3]) {
  double t1[3] = {0, 0, 0}, t2[3] = {0, 0, 0};
  for (int32_t k = 0; k < n; ++k) {
    const double* p = X + 3 * size_t(ring[k]);
    for (int d = 0; d < 3; ++d) {
      t1[d] += alpha[k] * p[d];
      t2[d] += beta[k] * p[d];
    }
  }
  const double nn[3] = {t1[1] * t2[2] - t1[2] * t2[1], t1[2] * t2[0] - t1[0] * t2[2], t1[0] * t2[1] - t1[1] * t2[0]};
  const double l1 = t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2];
  const double l2 = t2[0] * t2[0] + t2[1] * t2[1] + t2[2] * t2[2];
  const double ln = nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2];
  if (!(l1 > tiny && l2 > tiny && ln > format::kLocalFrameNormal * l1 * l2)) return localFrameFallback(ring, n, X, tiny, e);
  // Two independent square roots and one division (the latencies of the
  // per-vertex path): 1/|t1| = |nn| / (|t1| |nn|) and likewise 1/|nn|.
  const double s1 = std::sqrt(l1), sn = std::sqrt(ln);
  const double inv = 1.0 / (s1 * sn);
  const double inv1 = sn * inv, invn = s1 * inv;
  for (int d = 0; d < 3; ++d) {
    e[0][d] = t1[d] * inv1;
    e[2][d] = nn[d] * invn;
  }
  // e3 is orthogonal to e1 by construction (t1 x t2), so e2 = e3 x e1
  // completes an orthonormal right-handed frame.
  e[1][0] = e[2][1] * e[0][2] - e[2][2] * e[0][1];
  e[1][1] = e[2][2] * e[0][0] - e[2][0] * e[0][2];
  e[1][2] = e[2][0] * e[0][1] - e[2][1] * e[0][0];
  return true;
}

// The degeneracy threshold of localFrame for a ring: a tiny fraction of the
// ring's squared spread in M_par (fixed per vertex, so the per-frame path does
// not measure it again).
inline double frameThreshold(const int32_t* ring, int32_t n, const double* X) {
  double c[3] = {0, 0, 0}, s = 0;
  for (int32_t k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) c[d] += X[3 * size_t(ring[k]) + d] / n;
  for (int32_t k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) {
      const double q = X[3 * size_t(ring[k]) + d] - c[d];
      s += q * q;
    }
  return format::kLocalFrameTiny * (s > 0 ? s : 1.0);
}

} // namespace awc
