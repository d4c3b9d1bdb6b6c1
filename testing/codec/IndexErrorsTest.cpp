// The truncation table's error codes (format 9): every point read back is a
// bound of the error it stands for, at most one code step (4.4 %) high,
// whether it took the one-byte form or the escape, and the byte forms cost
// what they should.
#include "container/ByteStream.h"
#include "container/IndexErrors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

struct Table {
  awc::TruncationPoint stored;
  std::vector<awc::TruncationPoint> points;  // ascending cuts: errors falling
};

Table randomTable(std::mt19937& rng, size_t n, double jump) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Table t;
  t.stored.rmse = float(1e-4 * (0.5 + u(rng)));
  t.stored.maxError = float(t.stored.rmse * (2.0 + 8.0 * u(rng)));
  t.points.resize(n);
  std::normal_distribution<double> wander(0.0, 0.25);
  double rmse = t.stored.rmse, ratio = t.stored.maxError / t.stored.rmse;
  for (size_t k = n; k-- > 0;) {
    // About half an octave per point, sometimes far more (an escape); the
    // max wanders above the RMSE, as measured ones do.
    rmse *= std::exp2(0.1 + 0.6 * u(rng) + (u(rng) < 0.1 ? jump : 0.0));
    ratio = std::max(1.0, ratio * std::exp2(wander(rng)));
    t.points[k].bytes = uint32_t(100 + k);
    t.points[k].rmse = float(rmse);
    t.points[k].maxError = float(rmse * ratio);
  }
  return t;
}

} // namespace

TEST(IndexErrors, TruncationPointsReadBackAsTightBounds) {
  std::mt19937 rng(11);
  size_t bytes = 0, points = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Table t = randomTable(rng, size_t(1 + trial % 10), trial % 3 == 0 ? 6.0 : 0.0);
    if (trial % 50 == 7) t.points[0].maxError = 0;  // an exact cut
    awc::ByteWriter w;
    unsigned code = 0;
    const float storedMax = awc::putError(w, t.stored.maxError, t.stored.rmse, &code);
    std::vector<const awc::TruncationPoint*> series;
    for (const auto& p : t.points) series.push_back(&p);
    awc::putTruncationPoints(w, series, t.stored.rmse, code);
    bytes += w.bytes().size() - 1, points += t.points.size();

    awc::ByteReader r(w.bytes().data(), w.bytes().size(), "test");
    unsigned readCode = 0;
    EXPECT_EQ(awc::getError(r, t.stored.rmse, &readCode), storedMax);
    EXPECT_EQ(readCode, code);
    std::vector<awc::TruncationPoint> back(t.points.size());
    awc::getTruncationPoints(r, back, t.stored.rmse, readCode, 9);
    EXPECT_EQ(r.remaining(), 0u);
    for (size_t k = 0; k < back.size(); ++k) {
      const awc::TruncationPoint& p = t.points[k];
      EXPECT_GE(back[k].rmse, p.rmse) << trial << " " << k;
      EXPECT_LE(back[k].rmse, std::max(p.rmse, t.stored.rmse) * 1.0443f) << trial << " " << k;
      EXPECT_GE(back[k].maxError, p.maxError) << trial << " " << k;
      // The max is coded above the point's RMSE bound.
      EXPECT_LE(back[k].maxError, std::max(p.maxError, back[k].rmse) * 1.0443f) << trial << " " << k;
    }
  }
  // Format 8 spent 2 bytes a point; most points now take one.
  EXPECT_LT(double(bytes) / double(points), 1.7);
}

TEST(IndexErrors, ForgedPointCodesAreRefused) {
  const auto refusal = [](std::vector<uint8_t> bytes, unsigned storedMaxCode) {
    awc::ByteReader r(bytes.data(), bytes.size(), "test");
    std::vector<awc::TruncationPoint> back(bytes.size());
    try {
      awc::getTruncationPoints(r, back, 1e-4f, storedMaxCode, 9);
    } catch (const awc::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // A max code stepped below 0.
  EXPECT_NE(refusal({0x00}, 3).find("test: a truncation point's error code is out of range"), std::string::npos);
  // RMSE codes stepped past the largest (14 a point).
  EXPECT_NE(refusal(std::vector<uint8_t>(20, 0xE8), 40).find("out of range"), std::string::npos);
  // An escape with stray bits.
  EXPECT_NE(refusal({0xF3, 0, 0}, 40).find("bad truncation point escape"), std::string::npos);
}
