// ByteWriter / ByteReader: little-endian varints and fixed-width integers for
// the codec's records.  The reader is bounds-checked: running past the end
// throws an awc::Error naming the record, never reads out of bounds.
#pragma once

#include "awc/Error.h"

#include <cmath>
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
  void u16(uint16_t v) {
    bytes_.push_back(uint8_t(v));
    bytes_.push_back(uint8_t(v >> 8));
  }
  void u64(uint64_t v) {
    for (int k = 0; k < 8; ++k) bytes_.push_back(uint8_t(v >> (8 * k)));
  }
  void f64(double v) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    u64(u);
  }
  void f32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void svarint(int64_t v) { varint((uint64_t(v) << 1) ^ uint64_t(v >> 63)); }
  void raw(const uint8_t* p, size_t n) { bytes_.insert(bytes_.end(), p, p + n); }
  void string(const std::string& s) {
    varint(s.size());
    raw(reinterpret_cast<const uint8_t*>(s.data()), s.size());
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
  uint16_t u16() {
    need(2);
    const uint16_t v = uint16_t(p_[0] | (p_[1] << 8));
    p_ += 2;
    return v;
  }
  uint64_t u64() {
    need(8);
    uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= uint64_t(p_[k]) << (8 * k);
    p_ += 8;
    return v;
  }
  double f64() {
    const uint64_t u = u64();
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  float f32() {
    const uint32_t u = u32();
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  // A finite double (header fields that must be numbers).
  double finite(const char* field) {
    const double v = f64();
    if (!std::isfinite(v)) throw Error(what_ + ": " + field + " is not a finite number");
    return v;
  }
  int64_t svarint() {
    const uint64_t u = varint();
    return int64_t(u >> 1) ^ -int64_t(u & 1);
  }
  const uint8_t* raw(size_t n) {
    need(n);
    const uint8_t* p = p_;
    p_ += n;
    return p;
  }
  std::string string(size_t limit = 4096) {
    const size_t n = size_t(varint(limit, "string length"));
    const uint8_t* p = raw(n);
    return std::string(reinterpret_cast<const char*>(p), n);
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

// A vector of plain values as it is in memory: a varint count, then the raw
// bytes.  For the messages between processes of one build (a mesh piece,
// a block's frame), not for files: the layout is the machine's.  The count
// is checked against what is left before anything is allocated by it.
template <class T>
void writeRawVector(ByteWriter& w, const std::vector<T>& v) {
  w.varint(v.size());
  w.raw(reinterpret_cast<const uint8_t*>(v.data()), v.size() * sizeof(T));
}

template <class T>
std::vector<T> readRawVector(ByteReader& r, const char* field) {
  std::vector<T> v(size_t(r.varint(r.remaining() / sizeof(T), field)));
  std::memcpy(v.data(), r.raw(v.size() * sizeof(T)), v.size() * sizeof(T));
  return v;
}

} // namespace awc
