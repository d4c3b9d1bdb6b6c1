// RangeEncoder / RangeDecoder: the codec's adaptive arithmetic coder (a
// carry-propagating range coder in the style of LZMA's), with adaptive
// multi-symbol and binary models, and "bypass" bits that cost exactly one bit
// each -- the raw stream for signs and refinement bits, interleaved in the
// same bytes so that one frame is a single embedded stream.
//
// Truncation: the decoder may be given any prefix of a stream.  A symbol is
// decoded only while the decoder's 32-bit window holds real bytes; since the
// symbol thresholds are integers in that window, every symbol it returns is
// the one that was encoded.  Once it would need a byte past the end,
// exhausted() turns true and nothing more is decoded.
#pragma once

#include <cstddef>
#include "container/FormatConstants.h"
#include <cstdint>
#include <vector>

namespace awc {

// Adaptive frequency model over symbols 0 .. size-1 (size <= 64).
class AdaptiveModel {
public:
  explicit AdaptiveModel(int size = 2, int increment = format::kModelIncrement, int limit = format::kModelLimit);
  int size() const { return int(freq_.size()); }
  void update(int symbol);
  uint32_t total() const { return total_; }
  uint32_t freq(int s) const { return freq_[size_t(s)]; }
  uint32_t cumulative(int s) const;  // sum of freq below s
  int find(uint32_t target, uint32_t& cumBelow) const;

private:
  std::vector<uint16_t> freq_;
  uint32_t total_ = 0;
  int increment_, limit_;
};

// Adaptive probability of a binary event, 12-bit, shift-5 update.
struct BinaryModel {
  uint16_t p0 = format::kProbabilityOne / 2;  // probability of 0, out of 4096
};

class RangeEncoder {
public:
  void encode(AdaptiveModel& m, int symbol);
  void encodeBit(BinaryModel& m, int bit) {
    const uint32_t bound = (range_ >> format::kProbabilityBits) * m.p0;
    if (!bit) {
      range_ = bound;
      m.p0 = uint16_t(m.p0 + ((format::kProbabilityOne - m.p0) >> format::kAdaptShift));
    } else {
      low_ += bound;
      range_ -= bound;
      m.p0 = uint16_t(m.p0 - (m.p0 >> format::kAdaptShift));
    }
    normalize();
  }
  void encodeBypass(uint32_t value, int bits);  // bits <= 24, most significant first
  void encodeBypassBit(uint32_t bit) {
    range_ >>= 1;
    if (bit) low_ += range_;
    normalize();
  }
  // Ends the stream; bytes() is then complete.
  void finish();
  const std::vector<uint8_t>& bytes() const { return out_; }
  // Bytes a decoder needs to decode every symbol encoded so far.
  size_t bytesNeeded() const { return out_.size() + cacheSize_ + 4; }

private:
  void shiftLow();
  void normalize() {
    while (range_ < format::kRangeTop) {
      range_ <<= 8;
      shiftLow();
    }
  }

  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cacheSize_ = 1;
  std::vector<uint8_t> out_;
};

class RangeDecoder {
public:
  // Inline, so that a caller's decoder does not escape into a call and can
  // live in registers through its loops (the bit-plane passes).
  RangeDecoder(const uint8_t* data, size_t size) : data_(data), size_(size) {
    // The encoder's first byte is always the initial (zero) cache byte.
    if (size_ < 5) {
      exhausted_ = true;
      pos_ = size_;
      return;
    }
    pos_ = 1;
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | data_[pos_++];
  }
  // Each returns false (and decodes nothing) once the stream is exhausted.
  bool decode(AdaptiveModel& m, int& symbol);
  bool decodeBit(BinaryModel& m, int& bit) {
    if (exhausted_) return false;
    // Branch-free: significance bits are close to even odds inside active
    // blocks, where a branch on the bit mispredicts half the time.
    const uint32_t bound = (range_ >> format::kProbabilityBits) * m.p0;
    const uint32_t b = code_ >= bound;
    const uint32_t mask = 0u - b;
    code_ -= bound & mask;
    range_ = (bound & ~mask) | ((range_ - bound) & mask);
    // The adaptation too: p - p/32 after a 1, p + (1 - p)/32 after a 0.
    const uint32_t p = m.p0;
    const uint32_t up = (format::kProbabilityOne - p) >> format::kAdaptShift, down = p >> format::kAdaptShift;
    m.p0 = uint16_t(p + (up & ~mask) - (down & mask));
    bit = int(b);
    normalize();
    return true;
  }
  bool decodeBypass(int bits, uint32_t& value);
  bool decodeBypassBit(uint32_t& bit) {
    if (exhausted_) return false;
    range_ >>= 1;
    // Branch-free: refinement bits are random.
    const uint32_t b = code_ >= range_;
    code_ -= range_ & (0u - b);
    bit = b;
    normalize();
    return true;
  }
  bool exhausted() const { return exhausted_; }
  // Bytes consumed so far (including the decoder's look-ahead window).
  size_t position() const { return pos_; }

private:
  void normalize() {
    while (range_ < format::kRangeTop) {
      if (pos_ >= size_) {
        exhausted_ = true;
        return;
      }
      code_ = (code_ << 8) | data_[pos_++];
      range_ <<= 8;
    }
  }
  const uint8_t* data_;
  size_t size_, pos_ = 0;
  uint32_t code_ = 0, range_ = 0xFFFFFFFFu;
  bool exhausted_ = false;
};

} // namespace awc
