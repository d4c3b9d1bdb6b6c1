// ByteWriter / ByteReader: little-endian varints and fixed-width integers for
// the codec's records.  The reader is bounds-checked: running past the end
// throws an awc::Error naming the record, never reads out of bounds.
#pragma once

#include "awc/Error.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace awc {

class ByteWriter {
public:
  void u8(uint8_t v) { bytes_.push_back(v); }
  void u32(uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes_.push_back(uint8_t(v >> (8 * k)));
  }
  void varint(uint64_t v) {
    while (v >= 0x80) {
      bytes_.push_back(uint8_t(v | 0x80));
      v >>= 7;
    }
    bytes_.push_back(uint8_t(v));
  }
  std::vector<uint8_t>& bytes() { return bytes_; }

private:
  std::vector<uint8_t> bytes_;
};

class ByteReader {
public:
  ByteReader(const uint8_t* data, size_t size, std::string what)
      : p_(data), end_(data + size), what_(std::move(what)) {}

  uint8_t u8() {
    need(1);
    return *p_++;
  }
  uint32_t u32() {
    need(4);
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= uint32_t(p_[k]) << (8 * k);
    p_ += 4;
    return v;
  }
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      const uint8_t b = u8();
      v |= uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    throw Error(what_ + ": malformed variable-length integer");
  }
  // A varint that must not exceed limit (guards every count before allocation).
  uint64_t varint(uint64_t limit, const char* field) {
    const uint64_t v = varint();
    if (v > limit)
      throw Error(what_ + ": " + field + " = " + std::to_string(v) + " exceeds " + std::to_string(limit));
    return v;
  }
  size_t remaining() const { return size_t(end_ - p_); }
  const std::string& what() const { return what_; }

private:
  void need(size_t n) {
    if (size_t(end_ - p_) < n) throw Error(what_ + ": truncated");
  }
  const uint8_t* p_;
  const uint8_t* end_;
  std::string what_;
};

} // namespace awc
