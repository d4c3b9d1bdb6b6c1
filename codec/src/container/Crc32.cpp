#include "container/Crc32.h"

#include <array>

namespace awc {
namespace {

std::array<uint32_t, 256> makeTable() {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

// Polynomials over GF(2) modulo the CRC polynomial, reflected: bit 31 is x^0.
uint32_t multiplyModP(uint32_t a, uint32_t b) {
  uint32_t m = 1u << 31, p = 0;
  for (;;) {
    if (a & m) {
      p ^= b;
      if ((a & (m - 1)) == 0) break;
    }
    m >>= 1;
    b = (b & 1) ? (b >> 1) ^ 0xEDB88320u : b >> 1;
  }
  return p;
}

// x^(8 n) mod P: appending n zero bytes.
uint32_t shiftBytes(uint64_t n) {
  uint32_t power = 1u << 23;  // x^8
  uint32_t p = 1u << 31;      // x^0
  for (; n; n >>= 1) {
    if (n & 1) p = multiplyModP(power, p);
    power = multiplyModP(power, power);
  }
  return p;
}

} // namespace

uint32_t crc32Combine(uint32_t crcA, uint32_t crcB, uint64_t lengthB) {
  return multiplyModP(shiftBytes(lengthB), crcA) ^ crcB;
}

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
  static const std::array<uint32_t, 256> table = makeTable();
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

} // namespace awc
