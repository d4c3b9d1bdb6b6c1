// Local frames for detail vectors (DESIGN 2.3).  The frame of a removed vertex
// is built from its one-ring only (never from the vertex itself), through two
// fixed masks: t1 = sum alpha_k p_k, t2 = sum beta_k p_k.  Both masks sum to
// zero, so a translation leaves the frame unchanged and a rotation turns it
// with the mesh: rigid motions leave the details unchanged.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace awc {

// Masks for an ordered ring starting at the collapse target.  Closed ring:
// Loop's tangent masks cos(2 pi k / K), sin(2 pi k / K).  Open ring (boundary
// vertex): t1 along the boundary (last - first), t2 across it (sin-weighted
// interior ring minus the chord midpoint), signed so that t1 x t2 points to
// the same side as the triangles' normals.
void ringMasks(size_t ringSize, bool boundary, std::vector<double>& alpha, std::vector<double>& beta);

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
  auto crossInto = [](const double* a, const double* b, double* r) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
  };
  auto n2 = [](const double* a) { return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]; };
  double nn[3];
  crossInto(t1, t2, nn);
  const double l1 = n2(t1), l2 = n2(t2), ln = n2(nn);
  const bool primary = l1 > tiny && l2 > tiny && ln > 1e-18 * l1 * l2;
  if (!primary) {
    // Fallback: first ring vertex relative to the centroid, and the ring
    // polygon's area vector as the normal.
    double c[3] = {0, 0, 0};
    for (int32_t k = 0; k < n; ++k)
      for (int d = 0; d < 3; ++d) c[d] += X[3 * size_t(ring[k]) + d] / n;
    const double* p0 = X + 3 * size_t(ring[0]);
    for (int d = 0; d < 3; ++d) t1[d] = p0[d] - c[d];
    nn[0] = nn[1] = nn[2] = 0;
    for (int32_t k = 0; k + 1 < n; ++k) {
      const double* a = X + 3 * size_t(ring[k]);
      const double* b = X + 3 * size_t(ring[k + 1]);
      const double ca[3] = {a[0] - c[0], a[1] - c[1], a[2] - c[2]};
      const double cb[3] = {b[0] - c[0], b[1] - c[1], b[2] - c[2]};
      double r[3];
      crossInto(ca, cb, r);
      for (int d = 0; d < 3; ++d) nn[d] += r[d];
    }
    const double lnn = n2(nn);
    if (n2(t1) > tiny && lnn > tiny * tiny) {
      // Make t1 orthogonal to the normal.
      const double proj = (t1[0] * nn[0] + t1[1] * nn[1] + t1[2] * nn[2]) / lnn;
      for (int d = 0; d < 3; ++d) t1[d] -= proj * nn[d];
    }
    if (!(n2(t1) > tiny && lnn > tiny * tiny)) {
      for (int r = 0; r < 3; ++r)
        for (int d = 0; d < 3; ++d) e[r][d] = r == d ? 1.0 : 0.0;
      return false;
    }
  }
  const double inv1 = 1.0 / std::sqrt(n2(t1));
  const double invn = 1.0 / std::sqrt(n2(nn));
  for (int d = 0; d < 3; ++d) {
    e[0][d] = t1[d] * inv1;
    e[2][d] = nn[d] * invn;
  }
  // e3 is orthogonal to e1 by construction (t1 x t2, or projected), so
  // e2 = e3 x e1 completes an orthonormal right-handed frame.
  crossInto(e[2], e[0], e[1]);
  return primary;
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
  return 1e-24 * (s > 0 ? s : 1.0);
}

} // namespace awc
