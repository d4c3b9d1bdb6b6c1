#include "entropy/RangeCoder.h"

#include <gtest/gtest.h>

#include <random>

using awc::AdaptiveModel;
using awc::BinaryModel;
using awc::RangeDecoder;
using awc::RangeEncoder;

namespace {

// A mixed sequence: multi-symbol (skewed), binary, and bypass bits.
struct Op {
  int kind, value, bits;
};

std::vector<Op> randomOps(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::vector<Op> ops;
  std::geometric_distribution<int> geo(0.4);
  for (int i = 0; i < count; ++i) {
    const int k = int(rng() % 3);
    if (k == 0) ops.push_back({0, std::min(geo(rng), 31), 0});
    else if (k == 1) ops.push_back({1, int(rng() % 10 == 0), 0});
    else {
      const int bits = 1 + int(rng() % 24);
      ops.push_back({2, int(rng() & ((1u << bits) - 1)), bits});
    }
  }
  return ops;
}

std::vector<uint8_t> encodeOps(const std::vector<Op>& ops) {
  RangeEncoder e;
  AdaptiveModel m(32);
  BinaryModel b;
  for (const Op& op : ops) {
    if (op.kind == 0) e.encode(m, op.value);
    else if (op.kind == 1) e.encodeBit(b, op.value);
    else e.encodeBypass(uint32_t(op.value), op.bits);
  }
  e.finish();
  return e.bytes();
}

// Decodes as many ops as the prefix allows; returns how many matched.
size_t decodeOps(const std::vector<Op>& ops, const uint8_t* data, size_t size) {
  RangeDecoder d(data, size);
  AdaptiveModel m(32);
  BinaryModel b;
  size_t ok = 0;
  for (const Op& op : ops) {
    int v = 0;
    uint32_t u = 0;
    bool got;
    if (op.kind == 0) got = d.decode(m, v);
    else if (op.kind == 1) got = d.decodeBit(b, v);
    else {
      got = d.decodeBypass(op.bits, u);
      v = int(u);
    }
    if (!got) break;
    EXPECT_EQ(v, op.value) << "op " << ok << " of a " << size << "-byte prefix";
    if (v != op.value) break;
    ++ok;
  }
  return ok;
}

} // namespace

TEST(RangeCoder, RoundTripsMixedSequences) {
  for (unsigned seed = 1; seed <= 30; ++seed) {
    const auto ops = randomOps(seed, 1 + int(seed * 97 % 3000));
    const auto bytes = encodeOps(ops);
    EXPECT_EQ(decodeOps(ops, bytes.data(), bytes.size()), ops.size()) << "seed " << seed;
  }
}

TEST(RangeCoder, EveryPrefixDecodesOnlyCorrectSymbols) {
  const auto ops = randomOps(77, 600);
  const auto bytes = encodeOps(ops);
  size_t prev = 0;
  for (size_t cut = 0; cut <= bytes.size(); ++cut) {
    const size_t ok = decodeOps(ops, bytes.data(), cut);  // asserts every decoded value
    EXPECT_GE(ok, prev);  // more bytes never decode less
    prev = ok;
  }
  EXPECT_EQ(prev, ops.size());
}

TEST(RangeCoder, BypassBitsCostOneBitEach) {
  RangeEncoder e;
  std::mt19937 rng(5);
  for (int i = 0; i < 8000; ++i) e.encodeBypass(rng() & 1u, 1);
  e.finish();
  EXPECT_NEAR(double(e.bytes().size()), 1000.0, 8.0);
}

TEST(RangeCoder, SkewedSymbolsCompressBelowTheirRawSize) {
  RangeEncoder e;
  AdaptiveModel m(8);
  std::mt19937 rng(9);
  for (int i = 0; i < 10000; ++i) e.encode(m, rng() % 20 == 0 ? int(rng() % 8) : 0);
  e.finish();
  // Entropy is about 0.45 bits per symbol; 3 bits raw.
  EXPECT_LT(double(e.bytes().size()) * 8 / 10000, 0.6);
}

TEST(RangeCoder, ExhaustiveSmallAlphabetSequences) {
  // Every sequence of length 8 over a 3-symbol alphabet round-trips.
  for (int code = 0; code < 6561; ++code) {
    std::vector<int> seq;
    for (int k = 0, c = code; k < 8; ++k, c /= 3) seq.push_back(c % 3);
    RangeEncoder e;
    AdaptiveModel m(3);
    for (int s : seq) e.encode(m, s);
    e.finish();
    RangeDecoder d(e.bytes().data(), e.bytes().size());
    AdaptiveModel m2(3);
    for (int s : seq) {
      int v = -1;
      ASSERT_TRUE(d.decode(m2, v));
      ASSERT_EQ(v, s) << "sequence " << code;
    }
  }
}
