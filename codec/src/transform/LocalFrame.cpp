#include "transform/LocalFrame.h"

namespace awc {

void ringMasks(size_t ringSize, bool boundary, std::vector<double>& alpha, std::vector<double>& beta) {
  const size_t K = ringSize;
  alpha.assign(K, 0.0);
  beta.assign(K, 0.0);
  if (K == 0) return;
  const double pi = 3.14159265358979323846;
  if (!boundary) {
    for (size_t k = 0; k < K; ++k) {
      alpha[k] = std::cos(2 * pi * double(k) / double(K));
      beta[k] = std::sin(2 * pi * double(k) / double(K));
    }
    return;
  }
  // Open ring p_0 .. p_{K-1}, counter-clockwise around v: p_0 -> p_{K-1} runs
  // along the boundary, the interior ring vertices lie on the surface side.
  alpha[0] = -1;
  alpha[K - 1] += 1;
  if (K < 3) return;  // no interior ring vertex: the fallback frame applies
  double sum = 0;
  for (size_t k = 1; k + 1 < K; ++k) {
    const double s = std::sin(pi * double(k) / double(K - 1));
    beta[k] = -s;  // t2 = -(across), so that t1 x t2 follows the normals
    sum += s;
  }
  beta[0] += 0.5 * sum;
  beta[K - 1] += 0.5 * sum;
}

} // namespace awc

namespace awc {

bool localFrameFallback(const int32_t* ring, int32_t n, const double* X, double tiny, double e[3][3]) {
  auto crossInto = [](const double* a, const double* b, double* r) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
  };
  auto n2 = [](const double* a) { return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]; };
  // First ring vertex relative to the centroid, and the ring polygon's area
  // vector as the normal.
  double c[3] = {0, 0, 0}, t1[3], nn[3] = {0, 0, 0};
  for (int32_t k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) c[d] += X[3 * size_t(ring[k]) + d] / n;
  const double* p0 = X + 3 * size_t(ring[0]);
  for (int d = 0; d < 3; ++d) t1[d] = p0[d] - c[d];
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
  const double inv1 = 1.0 / std::sqrt(n2(t1));
  const double invn = 1.0 / std::sqrt(lnn);
  for (int d = 0; d < 3; ++d) {
    e[0][d] = t1[d] * inv1;
    e[2][d] = nn[d] * invn;
  }
  crossInto(e[2], e[0], e[1]);
  return false;
}

} // namespace awc
