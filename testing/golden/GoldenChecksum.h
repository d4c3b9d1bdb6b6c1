// The checksum that pins a golden file's decoded output: FNV-1a (64 bit) over
// every frame's time, positions and arrays, decoded in order at one budget,
// and the cells (of each segment, where it starts).  Exact bits: any change of a decoded value changes it.
#pragma once

#include "awc/Decoder.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace awc_golden {

struct Fnv64 {
  uint64_t h = 1469598103934665603ull;
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  template <class T> void value(T v) { add(&v, sizeof v); }
};

// "full", "bpv:2", "rmse:0.01", "max:0.02": the budget a manifest line names.
inline awc::Budget parseBudget(const std::string& s) {
  awc::Budget b;
  if (s == "full") return b;
  const size_t colon = s.find(':');
  const std::string kind = s.substr(0, colon);
  b.value = std::stod(s.substr(colon + 1));
  if (kind == "bpv") b.kind = awc::Budget::BitsPerVertex;
  else if (kind == "rmse") b.kind = awc::Budget::RelativeRmse;
  else if (kind == "max") b.kind = awc::Budget::MaxError;
  else throw std::runtime_error("unknown budget '" + s + "'");
  return b;
}

// Decodes every frame of `path` in order at `budget`; returns the checksum.
inline uint64_t decodedChecksum(const std::string& path, const awc::Budget& budget) {
  awc::Decoder d;
  d.open(path);
  Fnv64 f;
  const awc::PolygonCells& cells = d.cells();
  f.add(cells.offsets.data(), cells.offsets.size() * sizeof cells.offsets[0]);
  f.add(cells.connectivity.data(), cells.connectivity.size() * sizeof cells.connectivity[0]);
  awc::DecodedFrame out;
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    if (i > 0 && d.segmentOf(i) != d.segmentOf(i - 1)) {  // a new segment's cells (format 5)
      const awc::PolygonCells& c = d.cells(i);
      f.add(c.offsets.data(), c.offsets.size() * sizeof c.offsets[0]);
      f.add(c.connectivity.data(), c.connectivity.size() * sizeof c.connectivity[0]);
    }
    d.frame(i, budget, out);
    f.value(out.time);
    f.add(out.positions.data(), out.positions.size() * sizeof(double));
    for (const awc::DataArray& a : out.arrays) {
      f.add(a.name.data(), a.name.size());
      f.add(a.bytes.data(), a.bytes.size());
    }
  }
  return f.h;
}

inline std::string hex(uint64_t v) {
  char s[17];
  std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(v));
  return s;
}

} // namespace awc_golden
