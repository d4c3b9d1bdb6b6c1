#include "entropy/BitplaneCoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using awc::BitplaneDecoder;
using awc::BitplaneEncoder;
using awc::BitplaneLayout;

namespace {

// Wavelet-like coefficients: a few large, many small, Laplacian-ish.
std::vector<double> coefficients(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> ex(1.0);
  std::vector<double> c(n);
  for (size_t i = 0; i < n; ++i) {
    const double scale = 1.0 / (1.0 + double(i) / 50.0);
    c[i] = (rng() & 1 ? 1 : -1) * scale * ex(rng);
  }
  c[n / 3] = 0;
  return c;
}

BitplaneLayout layout(size_t n, int contexts) {
  BitplaneLayout l;
  l.numContexts = contexts;
  for (size_t i = 0; i < n; ++i) l.context.push_back(uint8_t(i % size_t(contexts)));
  return l;
}

double rmse(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / double(a.size()));
}

} // namespace

TEST(BitplaneCoder, FullStreamReconstructsWithinHalfAQuantizationStep) {
  const auto c = coefficients(3000, 1);
  const auto l = layout(c.size(), 6);
  double maxAbs = 0;
  const auto bytes = BitplaneEncoder::encode(c.data(), l, maxAbs);
  std::vector<double> v(c.size());
  BitplaneDecoder::decode(bytes.data(), bytes.size(), maxAbs, l, v.data());
  const double unit = maxAbs / 2147483648.0;
  for (size_t i = 0; i < c.size(); ++i) ASSERT_LE(std::fabs(v[i] - c[i]), 0.5 * unit + 1e-14 * maxAbs) << i;
}

TEST(BitplaneCoder, EveryByteCutDecodesAndMoreBytesNeverHurtMuch) {
  const auto c = coefficients(400, 2);
  const auto l = layout(c.size(), 3);
  double maxAbs = 0;
  const auto bytes = BitplaneEncoder::encode(c.data(), l, maxAbs);
  std::vector<double> v(c.size());
  double prev = INFINITY;
  std::vector<size_t> cuts;
  for (size_t cut = 0; cut <= bytes.size(); ++cut) cuts.push_back(cut);
  std::vector<std::vector<double>> snaps(cuts.size());
  BitplaneDecoder::decode(bytes.data(), bytes.size(), maxAbs, l, v.data(), cuts,
                          [&](size_t k, const double* s) { snaps[k].assign(s, s + c.size()); });
  for (size_t cut = 0; cut <= bytes.size(); ++cut) {
    BitplaneDecoder::decode(bytes.data(), cut, maxAbs, l, v.data());
    for (double x : v) ASSERT_TRUE(std::isfinite(x));
    // A snapshot at a cut equals decoding the cut stream.
    ASSERT_EQ(snaps[cut], v) << "cut " << cut;
    const double e = rmse(v, c);
    // Error falls with the budget; one extra byte may land mid-refinement
    // of a few coefficients, so allow a sliver of slack, never a jump.
    EXPECT_LE(e, prev * 1.02 + 1e-12) << "cut " << cut;
    prev = std::min(prev, e);
  }
  EXPECT_LT(prev, 1e-6);
}

TEST(BitplaneCoder, EncoderBudgetCutsTheSameEmbeddedStream) {
  const auto c = coefficients(2000, 3);
  const auto l = layout(c.size(), 3);
  double maxAbs = 0, maxAbs2 = 0;
  const auto full = BitplaneEncoder::encode(c.data(), l, maxAbs);
  const auto part = BitplaneEncoder::encode(c.data(), l, maxAbs2, 700);
  ASSERT_EQ(part.size(), 700u);
  EXPECT_EQ(maxAbs, maxAbs2);
  std::vector<double> a(c.size()), b(c.size());
  BitplaneDecoder::decode(part.data(), part.size(), maxAbs, l, a.data());
  BitplaneDecoder::decode(full.data(), 700, maxAbs, l, b.data());
  // Both 700-byte streams carry (nearly) the same information.
  EXPECT_NEAR(rmse(a, c), rmse(b, c), 0.05 * rmse(b, c));
}

TEST(BitplaneCoder, AllZeroVectorNeedsNoBytes) {
  std::vector<double> c(100, 0.0), v(100, 1.0);
  const auto l = layout(c.size(), 1);
  double maxAbs = -1;
  const auto bytes = BitplaneEncoder::encode(c.data(), l, maxAbs);
  EXPECT_TRUE(bytes.empty());
  EXPECT_EQ(maxAbs, 0.0);
  BitplaneDecoder::decode(bytes.data(), bytes.size(), maxAbs, l, v.data());
  for (double x : v) EXPECT_EQ(x, 0.0);
}

TEST(BitplaneCoder, GarbageStreamsDecodeToFiniteValues) {
  std::mt19937 rng(4);
  const auto l = layout(500, 4);
  std::vector<double> v(500);
  for (int t = 0; t < 50; ++t) {
    std::vector<uint8_t> junk(size_t(rng() % 2000));
    for (auto& b : junk) b = uint8_t(rng());
    BitplaneDecoder::decode(junk.data(), junk.size(), 3.5, l, v.data());
    for (double x : v) ASSERT_TRUE(std::isfinite(x) && std::fabs(x) <= 3.5);
  }
}

// Parent/sibling contexts (ContextModel::Parent): on tree-structured
// sparsity -- a coefficient is large only where its parent is -- coding the
// significance bit under the parent's state must pay off, and the stream
// must still decode exactly, cut anywhere, with the layout it was coded with.
TEST(BitplaneCoder, ParentContextsPayOffOnTreeSparsityAndStillRoundTrip) {
  const size_t n = 6000;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<int32_t> parent(n, -1), sibling(n, -1);
  std::vector<double> c(n);
  for (size_t i = 0; i < n; ++i) {
    if (i >= 30) parent[i] = int32_t(i / 2);  // an earlier coefficient, like a coarser level
    if (i % 3 != 0) sibling[i] = int32_t(i - 1);
    const bool active = parent[i] < 0 ? true : std::fabs(c[size_t(parent[i])]) > 1e-3;
    c[i] = active && rng() % 4 != 0 ? u(rng) * std::pow(0.9, double(i) / 600.0) : 1e-6 * u(rng);
  }
  BitplaneLayout plain = layout(n, 1), tree = layout(n, 1);
  tree.parent = parent;
  tree.sibling = sibling;
  double maxAbs = 0, maxAbsTree = 0;
  const auto a = BitplaneEncoder::encode(c.data(), plain, maxAbs);
  const auto b = BitplaneEncoder::encode(c.data(), tree, maxAbsTree);
  // At equal bytes (a cut where significance bits are most of the stream)
  // the tree contexts reach a lower error.
  const size_t budget = a.size() / 10;
  std::vector<double> full(n), cut(n), plainFull(n);
  BitplaneDecoder::decode(a.data(), budget, maxAbs, plain, plainFull.data());
  BitplaneDecoder::decode(b.data(), budget, maxAbsTree, tree, full.data());
  EXPECT_LT(rmse(full, c), 0.9 * rmse(plainFull, c)) << rmse(full, c) << " vs " << rmse(plainFull, c);
  EXPECT_LT(b.size(), a.size());
  BitplaneDecoder::decode(b.data(), b.size(), maxAbsTree, tree, full.data());
  BitplaneDecoder::decode(a.data(), a.size(), maxAbs, plain, plainFull.data());
  EXPECT_EQ(full, plainFull);  // the same values, only fewer bytes
  for (size_t bytes : {size_t(0), b.size() / 7, b.size() / 2, b.size() - 1}) {
    BitplaneDecoder::decode(b.data(), bytes, maxAbsTree, tree, cut.data());
    const auto again = BitplaneEncoder::encode(c.data(), tree, maxAbsTree, bytes);
    std::vector<double> viaBudget(n);
    BitplaneDecoder::decode(again.data(), again.size(), maxAbsTree, tree, viaBudget.data());
    EXPECT_EQ(cut, viaBudget) << bytes << " bytes";
    for (double x : cut) ASSERT_TRUE(std::isfinite(x));
  }
}

// The field decoder adds a predicted entry's residual onto its reference in
// place: bit for bit what a decode into a buffer of its own and a sum give,
// at every cut and for the empty stream of an all-zero residual, signed
// zeros included (they reach the output bytes of an array).
TEST(BitplaneCoder, DecodeAddingIsTheDecodePlusTheReferenceBitForBit) {
  const auto c = coefficients(700, 5);
  const auto l = layout(c.size(), 3);
  double maxAbs = 0;
  const auto bytes = BitplaneEncoder::encode(c.data(), l, maxAbs);
  std::vector<double> reference = coefficients(c.size(), 6);
  reference[0] = -0.0;
  reference[1] = 0.0;
  auto bits = [](double x) {
    uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
  };
  for (size_t cut : {size_t(0), size_t(1), bytes.size() / 7, bytes.size() / 2, bytes.size()}) {
    std::vector<double> decoded(c.size()), added = reference;
    BitplaneDecoder::decode(bytes.data(), cut, maxAbs, l, decoded.data());
    BitplaneDecoder::decodeAdding(bytes.data(), cut, maxAbs, l, added.data());
    for (size_t i = 0; i < c.size(); ++i)
      ASSERT_EQ(bits(added[i]), bits(decoded[i] + reference[i])) << "cut " << cut << ", coefficient " << i;
  }
  std::vector<double> added = reference;
  BitplaneDecoder::decodeAdding(nullptr, 0, 0.0, l, added.data());  // an all-zero residual stores no bytes
  for (size_t i = 0; i < c.size(); ++i) ASSERT_EQ(bits(added[i]), bits(0.0 + reference[i])) << i;
}
