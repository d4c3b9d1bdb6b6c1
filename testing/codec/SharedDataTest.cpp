// The transform on the two shared reference sequences (skipped with a message
// when ../shared/data is absent, as in a user's fresh clone).
#include "PvdSeries.h"

#include "awc/ProgressiveHierarchy.h"
#include "awc/WaveletTransform.h"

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
