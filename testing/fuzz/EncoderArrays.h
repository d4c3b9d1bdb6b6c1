// The encoder fuzzer's point and cell arrays (part of EncoderInput.h):
// declarations, codings, and each frame's values as given to addFrame,
// sized to the frame's mesh (a new segment's arrays to its new mesh).
// Included at the end of EncoderInput.h, whose tables and Mesh it uses.
#pragma once

#include "awc/DataArray.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace awc_fuzz {

// Array declarations (the encoder is given these) and codings.
inline awc::FieldInfo arrayInfo(const Spec& s, size_t k) {
  const ArraySpec& a = s.arrays[k];
  awc::FieldInfo f;
  const uint8_t nm = a.name % 10;
  f.name = nm < 7 ? "a" + std::to_string(k) : nm == 7 ? "a0" : nm == 8 ? "" : "a" + std::to_string(k) + " b/\xc3\xa9";
  const uint8_t as = a.assoc % 9;
  f.association = as < 4 ? awc::Association::Point
                  : as < 8 || skip("assoc") ? awc::Association::Cell
                                            : awc::Association(2 + a.assoc % 3);
  const uint8_t ty = a.type % 12;
  const awc::ValueType types[] = {awc::ValueType::Float32, awc::ValueType::Float64, awc::ValueType::Float32,
                                  awc::ValueType::Int8,    awc::ValueType::UInt8,   awc::ValueType::Int16,
                                  awc::ValueType::UInt16,  awc::ValueType::Int32,   awc::ValueType::UInt32,
                                  awc::ValueType::Int64,   awc::ValueType::UInt64};
  f.type = ty < 11 || skip("type") ? types[ty % 11] : awc::ValueType(10 + a.type % 4);
  const int32_t comps[] = {1, 3, 2, 4, 1, 9, 16, 0, 1025, -1};
  f.components = comps[a.comps % 10];
  return f;
}

inline void arrayCodings(const Spec& s, awc::EncoderOptions& o) {
  for (size_t k = 0; k < s.arrays.size(); ++k) {
    const ArraySpec& a = s.arrays[k];
    if (a.codingWhere % 4 == 0) continue;
    const awc::FieldInfo f = arrayInfo(s, k);
    awc::NamedFieldCoding n;
    n.name = f.name;
    n.anyAssociation = a.codingWhere % 4 == 1;
    n.association = a.codingWhere % 4 == 3 ? (f.association == awc::Association::Point ? awc::Association::Cell
                                                                                          : awc::Association::Point)
                                           : f.association;
    n.coding = fieldCoding(a.codingMode, a.codingTarget);
    o.arrayCodings.push_back(n);
  }
}

template <class T>
void put(std::vector<uint8_t>& b, size_t i, T v) {
  std::memcpy(b.data() + i * sizeof(T), &v, sizeof(T));
}

// Array k's values in frame f, as given to addFrame (tuples from the mesh).
inline awc::DataArray arrayValues(const Spec& s, size_t k, size_t f, const Mesh& m, const std::vector<double>& pos) {
  const ArraySpec& a = s.arrays[k];
  const awc::FieldInfo info = arrayInfo(s, k);
  awc::DataArray d;
  d.name = info.name, d.association = info.association, d.type = info.type, d.components = info.components;
  d.tuples = info.association == awc::Association::Point ? m.numPoints : m.cells.numCells();
  const int comps = std::max(1, std::min(info.components, 16));
  const size_t n = size_t(std::max<int64_t>(d.tuples, 0)) * size_t(comps);
  const int size = awc::valueTypeSize(info.type);
  d.bytes.assign(n * size_t(size), 0);
  if (size == 0) return d;  // not a type: no values
  const double mag = skip("bigvalues") ? std::min(pick(kMagnitude, a.magnitude), 1e30) : pick(kMagnitude, a.magnitude);
  for (size_t i = 0; i < n; ++i) {
    const size_t t = i / size_t(comps), c = i % size_t(comps);
    const double ph = double(a.pattern % 8 == 7 ? f / 2 : f);  // pattern 7: repeats every other frame
    double x = 0;
    switch (a.pattern % 8) {
    case 0:
    case 7: {  // smooth over the mesh (point arrays: the positions)
      const size_t v = std::min(t, size_t(std::max<int64_t>(m.numPoints - 1, 0)));
      const double* p = &pos[3 * v];
      x = std::sin(p[0] / (m.scale == 0 ? 1 : m.scale) * 3 + double(c) + 0.5 * ph) + 0.1 * ph;
      if (!std::isfinite(x)) x = double(t);
      break;
    }
    case 1: x = 3.0; break;  // constant
    case 2: x = double(t) * 0.01 + double(c) + ph; break;
    case 3: x = noiseAt(s, i + 13 * f); break;
    case 4: x = f == 0 ? 0.0 : std::cos(double(i) * 0.1 + ph); break;  // at rest first
    case 5: x = 1e6 + 1e-3 * noiseAt(s, i + f); break;                 // far from zero
    default: x = double(i % 5 == 0) * ph; break;                       // sparse
    }
    x *= mag;
    switch (info.type) {
    case awc::ValueType::Float32: put(d.bytes, i, float(x)); break;
    case awc::ValueType::Float64: put(d.bytes, i, x); break;
    default: {
      const double scaled = std::fmod(std::nearbyint(x * 7), 1e18);
      const int64_t iv = std::isfinite(scaled) ? int64_t(scaled) : 0;
      std::memcpy(d.bytes.data() + i * size_t(size), &iv, size_t(size));  // little-endian truncation
    }
    }
  }
  for (const ValueMut& mu : a.values) {
    if (s.frames.empty() || mu.frame % s.frames.size() != f || n == 0) continue;
    const size_t i = mu.index % n;
    uint8_t* p = d.bytes.data() + i * size_t(size);
    if (info.type == awc::ValueType::Float32) {
      const float vals[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(), 3.4e38f, 1e-45f, -0.0f, 1e-38f, 0.0f};
      std::memcpy(p, &vals[skip("bigvalues") && mu.value % 8 == 3 ? 7 : mu.value % 8], 4);
    } else if (info.type == awc::ValueType::Float64) {
      const double vals[] = {kNaN, kInf, -kInf, 1.7e308, 5e-324, -0.0, 1e300, 0.0};
      std::memcpy(p, &vals[skip("bigvalues") && mu.value % 8 % 3 == 0 && mu.value % 8 > 0 ? 7 : mu.value % 8], 8);
    } else {
      std::memset(p, mu.value % 2 ? 0xff : 0x00, size_t(size));
      if (mu.value % 4 >= 2) p[size - 1] ^= 0x80;  // the type's extremes
    }
  }
  return d;
}

// Frame f's arrays: the declared ones not left out (all of them where
// keepAll: a segment's first frame, unless its spec asks for the refusal),
// then at most one fault (a shape, type or name the declaration does not
// have, or a repeat).
inline std::vector<awc::DataArray> frameArrays(const Spec& s, size_t f, const Mesh& m, const std::vector<double>& pos,
                                               bool keepAll = false) {
  std::vector<awc::DataArray> out;
  for (size_t k = 0; k < s.arrays.size(); ++k)
    if (keepAll || !(s.frames[f].omit >> k & 1)) out.push_back(arrayValues(s, k, f, m, pos));
  const uint8_t fault = s.frames[f].fault;
  if (fault % 16 < 10 || out.empty()) return out;
  awc::DataArray& a = out[size_t(fault / 16) % out.size()];
  switch (fault % 16) {
  case 10: a.tuples += 1; break;  // bytes no longer match either
  case 11:
    a.type = a.type == awc::ValueType::Float32 ? awc::ValueType::Int32 : awc::ValueType::Float32;
    a.bytes.resize(size_t(std::max<int64_t>(a.tuples, 0)) * size_t(std::max(a.components, 0)) * 4);
    break;
  case 12: a.components += 1; break;
  case 13: a.name += "?"; break;
  case 14: out.push_back(out.front()); break;
  default: a.bytes.push_back(0); break;
  }
  return out;
}

} // namespace awc_fuzz
