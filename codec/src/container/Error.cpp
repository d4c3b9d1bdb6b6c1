#include "awc/Error.h"

#include <charconv>
#include <cmath>

namespace awc {

std::string formatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char text[32];
  const auto r = std::to_chars(text, text + sizeof text, value);
  return std::string(text, r.ptr);
}

std::string describeStep(int64_t index, double time) {
  return "time step " + std::to_string(index) + " (t = " + formatNumber(time) + ")";
}

} // namespace awc
