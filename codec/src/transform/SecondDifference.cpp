#include "transform/SecondDifference.h"
#include "container/FormatConstants.h"

#include "mesh/Vec3.h"

#include <algorithm>
#include <cmath>

namespace awc {
namespace {

// A hinge triangle whose height is below this fraction of its base edge makes
// the coefficients (~ 1/height) meaningless; such hinges are left out.
constexpr double kMinRelativeHeight = format::kMinHingeHeight;

Vec3 v3(const double* p) { return {p[0], p[1], p[2]}; }

// The angle between two normals of lengths n1 and n2 (both > 0 or 0).
double angleBetween(const Vec3& a, const Vec3& b, double na, double nb) {
  const double d = na * nb;
  if (!(d > 0)) return 0;
  return std::acos(std::clamp(dot(a, b) / d, -1.0, 1.0));
}

} // namespace

// Each cross product is computed once and shared (the start-up's stencils
// evaluate millions of hinges): the two at j are the triangles' doubled
// areas, the one at k in t2 is hingeDihedralAngle's second normal.  Each
// cotangent is dot(u, w) / |u x w| of the edges from its corner, the same
// expression on the same operands as when each was computed on its own, so
// the bits do not change (the library is built with -ffp-contract=off).
HingeCoefficients hingeCoefficients(const double* pj, const double* pk, const double* pl1, const double* pl2,
                                    bool withAngle) {
  HingeCoefficients h;
  const Vec3 j = v3(pj), k = v3(pk), l1 = v3(pl1), l2 = v3(pl2);
  const Vec3 kj = k - j, l1j = l1 - j, l2j = l2 - j;
  const double L = norm(kj);
  const Vec3 n1 = cross(kj, l1j), m2 = cross(kj, l2j);  // at j: t1's normal, t2's reversed
  const double N1 = norm(n1), M2 = norm(m2);
  const double A1 = 0.5 * N1, A2 = 0.5 * M2;
  if (!(L > 0) || !(2 * A1 / L > kMinRelativeHeight * L) || !(2 * A2 / L > kMinRelativeHeight * L)) return h;
  const Vec3 jk = j - k, l1k = l1 - k, l2k = l2 - k;
  const Vec3 o1 = cross(jk, l1k), n2 = cross(jk, l2k);  // at k: n2 is t2's normal
  const double N2 = norm(n2);
  h.l1 = L / (2 * A1);
  h.l2 = L / (2 * A2);
  h.j = -(dot(jk, l1k) / norm(o1) + dot(jk, l2k) / N2) / L;
  h.k = -(dot(kj, l1j) / N1 + dot(kj, l2j) / M2) / L;
  h.valid = std::isfinite(h.j) && std::isfinite(h.k) && std::isfinite(h.l1) && std::isfinite(h.l2);
  if (withAngle && h.valid) h.angle = angleBetween(n1, n2, N1, N2);
  return h;
}

double hingeDihedralAngle(const double* pj, const double* pk, const double* pl1, const double* pl2) {
  const Vec3 j = v3(pj), k = v3(pk), l1 = v3(pl1), l2 = v3(pl2);
  const Vec3 n1 = cross(k - j, l1 - j);   // t1 = (j, k, l1)
  const Vec3 n2 = cross(j - k, l2 - k);   // t2 = (k, j, l2): same orientation
  return angleBetween(n1, n2, norm(n1), norm(n2));
}

CurveCoefficients curveCoefficients(const double* pa, const double* pc, const double* pb) {
  CurveCoefficients r;
  const Vec3 a = v3(pa), c = v3(pc), b = v3(pb);
  const double La = norm(c - a), Lb = norm(b - c);
  if (!(La > 0) || !(Lb > 0)) return r;
  r.a = 1 / La;
  r.b = 1 / Lb;
  r.c = -(r.a + r.b);
  r.turnAngle = std::acos(std::clamp(dot(c - a, b - c) / (La * Lb), -1.0, 1.0));
  r.valid = true;
  return r;
}

double anisotropicWeight(double theta, double epsilon, double sigma) {
  return epsilon + std::exp(-theta * theta / (2 * sigma * sigma));
}

} // namespace awc
