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

// Cotangent of the angle at a in triangle (a, b, c).
double cotAt(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = b - a, w = c - a;
  return dot(u, w) / norm(cross(u, w));
}

} // namespace

HingeCoefficients hingeCoefficients(const double* pj, const double* pk, const double* pl1, const double* pl2) {
  HingeCoefficients h;
  const Vec3 j = v3(pj), k = v3(pk), l1 = v3(pl1), l2 = v3(pl2);
  const double L = norm(k - j);
  const double A1 = 0.5 * norm(cross(k - j, l1 - j));
  const double A2 = 0.5 * norm(cross(k - j, l2 - j));
  if (!(L > 0) || !(2 * A1 / L > kMinRelativeHeight * L) || !(2 * A2 / L > kMinRelativeHeight * L)) return h;
  h.l1 = L / (2 * A1);
  h.l2 = L / (2 * A2);
  h.j = -(cotAt(k, j, l1) + cotAt(k, j, l2)) / L;
  h.k = -(cotAt(j, k, l1) + cotAt(j, k, l2)) / L;
  h.valid = std::isfinite(h.j) && std::isfinite(h.k) && std::isfinite(h.l1) && std::isfinite(h.l2);
  return h;
}

double hingeDihedralAngle(const double* pj, const double* pk, const double* pl1, const double* pl2) {
  const Vec3 j = v3(pj), k = v3(pk), l1 = v3(pl1), l2 = v3(pl2);
  const Vec3 n1 = cross(k - j, l1 - j);   // t1 = (j, k, l1)
  const Vec3 n2 = cross(j - k, l2 - k);   // t2 = (k, j, l2): same orientation
  const double d = norm(n1) * norm(n2);
  if (!(d > 0)) return 0;
  return std::acos(std::clamp(dot(n1, n2) / d, -1.0, 1.0));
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
