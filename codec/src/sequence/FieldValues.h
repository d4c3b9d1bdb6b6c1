// The value conversions the field decoder and encoder share: an array's
// bytes to doubles and back, the rounding a reader sees, the finiteness
// check.  Internal to codec/src/sequence.
#pragma once

#include "awc/DataArray.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace awc {
namespace fieldvalues {

inline void toDoubles(const uint8_t* raw, ValueType t, size_t n, double* out) {
  if (t == ValueType::Float32) {
    for (size_t i = 0; i < n; ++i) {
      float f;
      std::memcpy(&f, raw + 4 * i, 4);
      out[i] = f;
    }
  } else {
    std::memcpy(out, raw, 8 * n);
  }
}

inline void fromDoubles(const double* v, ValueType t, size_t n, uint8_t* raw) {
  if (t == ValueType::Float32) {
    for (size_t i = 0; i < n; ++i) {
      const float f = float(v[i]);
      std::memcpy(raw + 4 * i, &f, 4);
    }
  } else {
    std::memcpy(raw, v, 8 * n);
  }
}

// What a reader gets back: the value rounded to the array's type.
inline double castTo(ValueType t, double v) { return t == ValueType::Float32 ? double(float(v)) : v; }

inline bool allFinite(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

} // namespace fieldvalues
} // namespace awc
