#include "entropy/IntegerCoder.h"
#include "container/FormatConstants.h"

#include "awc/Error.h"
#include "entropy/RangeCoder.h"

#include <array>

namespace awc {
namespace {

constexpr int kMaxLength = format::kIntegerMaxLength;  // |v| < 2^62
constexpr int kClasses = format::kIntegerClasses;

struct Models {
  std::array<BinaryModel, kClasses> zero, sign;
  std::array<std::array<BinaryModel, kMaxLength + 1>, kClasses> length;
  std::array<std::array<BinaryModel, kMaxLength + 1>, kClasses> second;  // the bit after the leading one
};

int lengthOf(uint64_t m) { return 64 - __builtin_clzll(m); }  // m > 0
int classOf(uint64_t m) { return m == 0 ? 0 : (m < 4 ? 1 : 2); }

} // namespace

std::vector<uint8_t> encodeIntegers(const int64_t* v, size_t n) {
  Models md;
  RangeEncoder e;
  int cls = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint64_t m = v[i] < 0 ? uint64_t(-(v[i] + 1)) + 1 : uint64_t(v[i]);
    if (m >> kMaxLength) throw Error("integer coder: value out of range");
    e.encodeBit(md.zero[size_t(cls)], m != 0);
    if (m != 0) {
      e.encodeBit(md.sign[size_t(cls)], v[i] < 0);
      const int len = lengthOf(m);
      for (int k = 1; k < len; ++k) e.encodeBit(md.length[size_t(cls)][size_t(k)], 1);
      if (len < kMaxLength) e.encodeBit(md.length[size_t(cls)][size_t(len)], 0);
      if (len >= 2) e.encodeBit(md.second[size_t(cls)][size_t(len)], int((m >> (len - 2)) & 1));
      for (int b = len - 3; b >= 0; --b) e.encodeBypassBit(uint32_t((m >> b) & 1));
    }
    cls = classOf(m);
  }
  e.finish();
  return e.bytes();
}

void decodeIntegers(const uint8_t* data, size_t size, size_t n, int64_t* v, const std::string& what) {
  Models md;
  RangeDecoder d(data, size);
  int cls = 0;
  auto fail = [&]() { throw Error(what + ": quantized values end early (file corrupted)"); };
  for (size_t i = 0; i < n; ++i) {
    int nz = 0;
    if (!d.decodeBit(md.zero[size_t(cls)], nz)) fail();
    uint64_t m = 0;
    bool negative = false;
    if (nz) {
      int s = 0;
      if (!d.decodeBit(md.sign[size_t(cls)], s)) fail();
      negative = s != 0;
      int len = 1;
      for (;;) {
        if (len >= kMaxLength) break;
        int more = 0;
        if (!d.decodeBit(md.length[size_t(cls)][size_t(len)], more)) fail();
        if (!more) break;
        ++len;
      }
      m = 1;
      if (len >= 2) {
        int b = 0;
        if (!d.decodeBit(md.second[size_t(cls)][size_t(len)], b)) fail();
        m = (m << 1) | uint64_t(b);
      }
      for (int b = len - 3; b >= 0; --b) {
        uint32_t bit = 0;
        if (!d.decodeBypassBit(bit)) fail();
        m = (m << 1) | bit;
      }
    }
    v[i] = negative ? -int64_t(m - 1) - 1 : int64_t(m);
    cls = classOf(m);
  }
}

} // namespace awc
