#include "sequence/RateControl.h"

#include <cmath>
#include <cstdint>

namespace awc {

size_t budgetBytes(double bitsPerValue, uint64_t count) {
  const double bytes = std::floor(bitsPerValue * double(count) / 8.0);
  if (!(bytes > 0)) return 0;
  return bytes >= double(SIZE_MAX) ? SIZE_MAX : size_t(bytes);
}

double kgPercent(double rmse, double spread) {
  if (spread > 0) return 100.0 * rmse / spread;
  return rmse == 0 ? 0.0 : INFINITY;
}

bool meetsTarget(RateMode mode, double target, double rmse, double maxError, double spread, double diagonal) {
  switch (mode) {
  case RateMode::RelativeRmse: return rmse <= target * diagonal;
  case RateMode::KGError: return kgPercent(rmse, spread) <= target;
  case RateMode::MaxError: return maxError <= target * diagonal;
  case RateMode::FixedBitsPerVertex:
  case RateMode::SequenceRmse: return true;  // no per-frame target
  }
  return true;
}

double targetRatio(RateMode mode, double target, double rmse, double maxError, double spread, double diagonal) {
  switch (mode) {
  case RateMode::RelativeRmse: return rmse / (target * diagonal);
  case RateMode::KGError: return kgPercent(rmse, spread) / target;
  case RateMode::MaxError: return maxError / (target * diagonal);
  case RateMode::FixedBitsPerVertex:
  case RateMode::SequenceRmse: return 0;  // no per-frame target (the encoder measures a whole-run one itself)
  }
  return 0;
}

} // namespace awc
