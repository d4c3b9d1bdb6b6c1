// Error measures of DESIGN 5, on one frame: positions are 3 * V doubles.
#pragma once

#include <cstdint>

namespace awc {

struct FrameError {
  double rmse = 0;     // sqrt(mean |x - y|^2), absolute
  double maxError = 0; // max |x - y|, absolute
  double kg = 0;       // 100 ||X - Y||_F / ||X - centroid(X)||_F (percent)
};

FrameError frameError(const double* original, const double* decoded, int64_t numVertices);

} // namespace awc
