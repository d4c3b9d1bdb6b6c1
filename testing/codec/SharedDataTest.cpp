// The transform on the two shared reference sequences (skipped with a message
// when ../shared/data is absent, as in a user's fresh clone).
#include "PvdSeries.h"

#include "awc/ProgressiveHierarchy.h"
#include "transform/WaveletTransform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

awc_testing::Series loadOrSkip(const std::string& relative, int maxFrames) {
  const std::string dir = awc_testing::sharedDataDir();
  if (dir.empty()) return {};
  return awc_testing::loadPvdSeries(dir + "/" + relative, maxFrames);
}

void roundTripEveryFrame(const awc_testing::Series& s, int stride) {
  awc::TriangleMesh m = awc::TriangleMesh::fromPolygons(s.frames[0].data(), s.numPoints, s.cells);
  awc::ProgressiveHierarchy h = awc::ProgressiveHierarchy::build(m);
  const double diag = m.boundingBoxDiagonal();
  for (auto weights : {awc::PredictorWeights::Anisotropic, awc::PredictorWeights::Isotropic}) {
    awc::TransformOptions o;
    o.weights = weights;
    awc::WaveletTransform w = awc::WaveletTransform::build(m, h, o);
    std::vector<double> base(3 * size_t(w.numBase())), det(3 * size_t(w.numDetails())), Y(s.frames[0].size());
    for (size_t f = 0; f < s.frames.size(); f += size_t(stride)) {
      w.analyze(s.frames[f].data(), base.data(), det.data());
      w.synthesize(base.data(), det.data(), Y.data());
      double err = 0;
      for (size_t i = 0; i < Y.size(); ++i) err = std::max(err, std::fabs(Y[i] - s.frames[f][i]));
      EXPECT_LT(err, 1e-9 * diag) << s.name << " frame " << f;
    }
  }
}

} // namespace

TEST(SharedData, HorseGallopRoundTripsEveryFrame) {
  auto s = loadOrSkip("horse-gallop/horse-gallop.pvd", -1);
  if (s.frames.empty()) GTEST_SKIP() << "shared data not found (set AWC_SHARED_DATA); skipping";
  EXPECT_EQ(s.numPoints, 8431);
  roundTripEveryFrame(s, 1);
}

TEST(SharedData, ChickenCrossingRoundTrips) {
  auto s = loadOrSkip("chickenCrossing/chickenCrossing.pvd", -1);
  if (s.frames.empty()) GTEST_SKIP() << "shared data not found (set AWC_SHARED_DATA); skipping";
  EXPECT_EQ(s.numPoints, 3030);
  roundTripEveryFrame(s, 7);
}

// The sequence codec on the shared data: error targets met frame by frame,
// error falling with the budget, drift-free at or above the reference.
#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Metrics.h"

#include <unistd.h>

namespace {

std::string encodeSeries(const awc_testing::Series& s, const awc::EncoderOptions& o, const std::string& tag) {
  const std::string path = "/tmp/awc-shared-" + tag + "-" + std::to_string(::getpid()) + ".awc";
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.numPoints, s.cells, o);
  for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
  e.finish();
  return path;
}

} // namespace

TEST(SharedData, HorseGallopMeetsAnRmseTargetInEveryFrame) {
  auto s = loadOrSkip("horse-gallop/horse-gallop.pvd", -1);
  if (s.frames.empty()) GTEST_SKIP() << "shared data not found (set AWC_SHARED_DATA); skipping";
  awc::EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = 2e-4;
  const std::string path = encodeSeries(s, o, "horse");
  awc::Decoder d;
  d.open(path);
  ASSERT_EQ(d.numFrames(), int64_t(s.frames.size()));
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i);
    EXPECT_EQ(fr.time, s.times[size_t(i)]);
    const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), s.numPoints);
    EXPECT_LE(e.rmse / d.diagonal(), 2e-4) << "frame " << i;
  }
  std::remove(path.c_str());
}

TEST(SharedData, ChickenCrossingErrorFallsWithTheBudgetWithoutDrift) {
  auto s = loadOrSkip("chickenCrossing/chickenCrossing.pvd", -1);
  if (s.frames.empty()) GTEST_SKIP() << "shared data not found (set AWC_SHARED_DATA); skipping";
  awc::EncoderOptions o;
  o.bitsPerVertex = 4;
  o.referenceBitsPerVertex = 0.5;
  const std::string path = encodeSeries(s, o, "chicken");
  awc::Decoder d;
  d.open(path);
  double prev = INFINITY;
  for (double bpv : {0.5, 1.0, 2.0, 4.0}) {
    double se = 0;
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const auto fr = d.frame(i, {awc::Budget::BitsPerVertex, bpv});
      ASSERT_FALSE(fr.drift);
      const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), s.numPoints);
      se += e.rmse * e.rmse;
    }
    const double rmse = std::sqrt(se / double(d.numFrames()));
    EXPECT_LT(rmse, prev) << bpv << " bits per vertex";
    prev = rmse;
  }
  std::remove(path.c_str());
}
