// The checksum of decoded values that format 4 stores in the index: 64-bit
// FNV-1a over the IEEE-754 bits of each double, folded to 32 bits
// (docs/FORMAT.md, "Checksums").  It pins what the bit-plane decoder and the
// parametric-frame decoder return, which are exact functions of the bytes
// (integer magnitudes times a power-of-two step), so it is the same on every
// IEEE platform; a payload altered together with its CRCs is caught here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace awc {

inline uint32_t valueChecksum(const double* v, size_t n) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; ++i) {
    uint64_t b;
    std::memcpy(&b, v + i, 8);
    h = (h ^ b) * 0x100000001b3ull;
  }
  return uint32_t(h ^ (h >> 32));
}

} // namespace awc
