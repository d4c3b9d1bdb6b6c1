// Point and cell arrays for the tests, the golden files, the fuzzer and the
// benchmarks: one array from a typed vector, and an array's values as
// doubles (to measure its errors).
#pragma once

#include "awc/DataArray.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>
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

// An array's values as doubles, whatever its type (integers exactly below
// 2^53).  Each value is read at its own type's size: an integer array read
// as 8-byte values ran past the end of its bytes (ThreadSanitizer's
// heap-use-after-free in FieldCodec.GuaranteedBoundsHoldOnEveryValueOfEveryFrame).
template <class T>
double valueAt(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return double(v);
}

inline std::vector<double> asDoubles(const awc::DataArray& a) {
  const size_t n = size_t(a.tuples) * size_t(a.components), w = size_t(awc::valueTypeSize(a.type));
  if (a.bytes.size() != n * w) throw std::logic_error("asDoubles: " + a.name + " holds the wrong number of bytes");
  std::vector<double> out(n);
  const uint8_t* p = a.bytes.data();
  for (size_t i = 0; i < n; ++i, p += w) {
    switch (a.type) {
      case awc::ValueType::Int8: out[i] = valueAt<int8_t>(p); break;
      case awc::ValueType::UInt8: out[i] = valueAt<uint8_t>(p); break;
      case awc::ValueType::Int16: out[i] = valueAt<int16_t>(p); break;
      case awc::ValueType::UInt16: out[i] = valueAt<uint16_t>(p); break;
      case awc::ValueType::Int32: out[i] = valueAt<int32_t>(p); break;
      case awc::ValueType::UInt32: out[i] = valueAt<uint32_t>(p); break;
      case awc::ValueType::Int64: out[i] = valueAt<int64_t>(p); break;
      case awc::ValueType::UInt64: out[i] = valueAt<uint64_t>(p); break;
      case awc::ValueType::Float32: out[i] = valueAt<float>(p); break;
      case awc::ValueType::Float64: out[i] = valueAt<double>(p); break;
    }
  }
  return out;
}

} // namespace awc_test
