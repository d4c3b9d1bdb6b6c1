#include "entropy/RangeCoder.h"

#include "awc/Error.h"

namespace awc {

AdaptiveModel::AdaptiveModel(int size, int increment, int limit)
    : freq_(size_t(size), 1), total_(uint32_t(size)), increment_(increment), limit_(limit) {
  if (size < 2 || size > 64) throw Error("AdaptiveModel: alphabet size must be 2..64");
}

void AdaptiveModel::update(int s) {
  freq_[size_t(s)] = uint16_t(freq_[size_t(s)] + increment_);
  total_ += uint32_t(increment_);
  if (total_ > uint32_t(limit_)) {
    // Halve, keeping every symbol codable: recent statistics weigh more.
    total_ = 0;
    for (auto& f : freq_) {
      f = uint16_t((f + 1) >> 1);
      total_ += f;
    }
  }
}

uint32_t AdaptiveModel::cumulative(int s) const {
  uint32_t c = 0;
  for (int i = 0; i < s; ++i) c += freq_[size_t(i)];
  return c;
}

int AdaptiveModel::find(uint32_t target, uint32_t& cumBelow) const {
  uint32_t c = 0;
  for (int i = 0; i + 1 < size(); ++i) {
    if (target < c + freq_[size_t(i)]) {
      cumBelow = c;
      return i;
    }
    c += freq_[size_t(i)];
  }
  cumBelow = c;
  return size() - 1;
}

void RangeEncoder::shiftLow() {
  // A byte leaves only once no carry can reach it; runs of 0xFF wait in
  // cacheSize_ until the carry is known.
  if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const uint8_t carry = uint8_t(low_ >> 32);
    uint8_t temp = cache_;
    do {
      out_.push_back(uint8_t(temp + carry));
      temp = 0xFF;
    } while (--cacheSize_ != 0);
    cache_ = uint8_t(low_ >> 24);
  }
  ++cacheSize_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::encode(AdaptiveModel& m, int s) {
  const uint32_t r = range_ / m.total();
  low_ += uint64_t(r) * m.cumulative(s);
  range_ = r * m.freq(s);
  m.update(s);
  normalize();
}

void RangeEncoder::encodeBypass(uint32_t value, int bits) {
  for (int i = bits - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((value >> i) & 1u) low_ += range_;
    normalize();
  }
}

void RangeEncoder::finish() {
  for (int i = 0; i < 5; ++i) shiftLow();
}

bool RangeDecoder::decode(AdaptiveModel& m, int& s) {
  if (exhausted_) return false;
  const uint32_t r = range_ / m.total();
  uint32_t v = code_ / r;
  if (v >= m.total()) v = m.total() - 1;
  uint32_t cum = 0;
  s = m.find(v, cum);
  code_ -= r * cum;
  range_ = r * m.freq(s);
  m.update(s);
  normalize();
  return true;
}

bool RangeDecoder::decodeBypass(int bits, uint32_t& value) {
  value = 0;
  for (int i = 0; i < bits; ++i) {
    if (exhausted_) return false;
    range_ >>= 1;
    uint32_t b = 0;
    if (code_ >= range_) {
      code_ -= range_;
      b = 1;
    }
    value = (value << 1) | b;
    normalize();
  }
  return true;
}

} // namespace awc
