// Vec3: the small value type the construction-stage geometry is written in.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>
#include <cstdint>

namespace awc {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3 operator*(double s, const Vec3& a) { return a * s; }
inline Vec3 operator/(const Vec3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm2(const Vec3& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(norm2(a)); }
inline Vec3 load3(const double* p, int64_t i) { return {p[3 * i], p[3 * i + 1], p[3 * i + 2]}; }
// Area of triangle (a, b, c) of a flat xyz array.
inline double triangleArea(const double* p, int64_t a, int64_t b, int64_t c) {
  const Vec3 pa = load3(p, a);
  return 0.5 * norm(cross(load3(p, b) - pa, load3(p, c) - pa));
}
// Length of the bounding-box diagonal of n points of a flat xyz array, the
// k-th at index(k).
template <class Index>
double boundingBoxDiagonalOf(const double* p, int64_t n, Index index) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int64_t j = 0; j < n; ++j) {
    const int64_t i = 3 * int64_t(index(j));
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[i + k]);
      hi[k] = std::max(hi[k], p[i + k]);
    }
  }
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return std::sqrt(s);
}
// ... of numPoints xyz points.
inline double boundingBoxDiagonal(const double* p, int64_t numPoints) {
  return boundingBoxDiagonalOf(p, numPoints, [](int64_t j) { return j; });
}
// ... of the points ids of p (a spatial block's).
inline double boundingBoxDiagonal(const double* p, const std::vector<int64_t>& ids) {
  return boundingBoxDiagonalOf(p, int64_t(ids.size()), [&](int64_t j) { return ids[size_t(j)]; });
}
inline void store3(double* p, int64_t i, const Vec3& v) {
  p[3 * i] = v.x, p[3 * i + 1] = v.y, p[3 * i + 2] = v.z;
}

} // namespace awc
