#include "LocalFrame.h"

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
