// Point and cell arrays for the tests, the golden files, the fuzzer and the
// benchmarks: one array from a typed vector, and a float array's values as
// doubles (to measure its errors).
#pragma once

#include "awc/DataArray.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace awc_test {

template <class T>
awc::DataArray makeArray(const std::string& name, awc::Association a, awc::ValueType t, int components,
                         const std::vector<T>& v) {
  awc::DataArray d{name, a, t, components, int64_t(v.size()) / components, {}};
  d.bytes.assign(reinterpret_cast<const uint8_t*>(v.data()), reinterpret_cast<const uint8_t*>(v.data() + v.size()));
  return d;
}

// Float32 or Float64 values as doubles.
inline std::vector<double> asDoubles(const awc::DataArray& a) {
  const size_t n = size_t(a.tuples) * size_t(a.components);
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    if (a.type == awc::ValueType::Float32) {
      float f;
      std::memcpy(&f, a.bytes.data() + 4 * i, 4);
      out[i] = f;
    } else {
      std::memcpy(&out[i], a.bytes.data() + 8 * i, 8);
    }
  }
  return out;
}

} // namespace awc_test
