#include "awc/Metrics.h"

#include <algorithm>
#include <cmath>

namespace awc {

FrameError frameError(const double* x, const double* y, int64_t V) {
  FrameError e;
  if (V <= 0) return e;
  double c[3] = {0, 0, 0};
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) c[k] += x[3 * v + k];
  for (double& ck : c) ck /= double(V);
  double se = 0, spread = 0, mx = 0;
  for (int64_t v = 0; v < V; ++v) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = x[3 * v + k] - y[3 * v + k];
      const double s = x[3 * v + k] - c[k];
      d2 += d * d;
      spread += s * s;
    }
    se += d2;
    mx = std::max(mx, d2);
  }
  e.rmse = std::sqrt(se / double(V));
  e.maxError = std::sqrt(mx);
  e.kg = spread > 0 ? 100.0 * std::sqrt(se / spread) : (se > 0 ? INFINITY : 0.0);
  return e;
}

} // namespace awc
