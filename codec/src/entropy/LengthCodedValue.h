// A non-negative integer as its bit length (a symbol of an adaptive model,
// which learns the values' scale) and the bits below its leading one, raw:
// what the cell coders' explicit indices and the parametric frame's
// residuals share.
#pragma once

#include "entropy/RangeCoder.h"

#include <algorithm>
#include <cstdint>

namespace awc {

inline int bitLength(uint64_t x) { return x ? 64 - __builtin_clzll(x) : 0; }

// The model must have more symbols than bitLength(x).
inline void putValue(RangeEncoder& e, AdaptiveModel& m, uint64_t x) {
  const int len = bitLength(x);
  e.encode(m, len);
  for (int done = len - 1; done > 0;) {
    const int chunk = std::min(done, 24);
    e.encodeBypass(uint32_t((x >> (done - chunk)) & ((1u << chunk) - 1)), chunk);
    done -= chunk;
  }
}

// false where the stream ends first.
inline bool getValue(RangeDecoder& d, AdaptiveModel& m, uint64_t& x) {
  int len = 0;
  if (!d.decode(m, len)) return false;
  x = len ? 1 : 0;
  for (int done = len - 1; done > 0;) {
    const int chunk = std::min(done, 24);
    uint32_t bits = 0;
    if (!d.decodeBypass(chunk, bits)) return false;
    x = (x << chunk) | bits;
    done -= chunk;
  }
  return true;
}

} // namespace awc
