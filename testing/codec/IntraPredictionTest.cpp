// I-frames predicted from the parametric frame's own details (format 11):
// details in local frames are what a deformation leaves of a surface's
// shape, so a shape that only moves rigidly costs an I-frame little more
// than its base; the masks say which levels, and every frame still decodes
// within its target, in any order.
#include "PlaybackChecks.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Metrics.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

using awc::Decoder;
using awc::EncoderOptions;
using awc_test::Sequence;
using awc_test::encode;
using awc_test::TempDir;
using awc_test::playWithinTarget;

namespace {

EncoderOptions rmseTarget(double target) {
  EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = target;
  return o;
}

// The same sequence and options encoded twice, into dir's "with.awc" and
// (parametricDetails off, as format 10 coded it) "without.awc".
struct WithAndWithout {
  awc::EncoderStats with, without;
};
WithAndWithout encodeWithAndWithout(const Sequence& s, const TempDir& dir, EncoderOptions o) {
  WithAndWithout r;
  r.with = encode(s, dir.file("with.awc"), o);
  o.parametricDetails = false;
  r.without = encode(s, dir.file("without.awc"), o);
  return r;
}

} // namespace

TEST(IntraPrediction, IFramesOfARigidlyMovingShapeCostLittle) {
  // A sphere (curved: its details are not zero) turning and drifting, every
  // frame an I-frame: its local frames turn with it, so M_par's details
  // are each frame's, and what is left is M_par's rounding.
  const Sequence s = awc_test::rigidlyMoving(awc_test::icosphere(3), 6);
  TempDir dir;
  EncoderOptions o = rmseTarget(1e-4);
  o.frameMode = awc::FrameMode::IOnly;
  const auto [with, without] = encodeWithAndWithout(s, dir, o);
  ASSERT_EQ(with.frames.size(), s.frames.size());
  for (size_t i = 0; i < s.frames.size(); ++i) {
    EXPECT_EQ(with.frames[i].type, 'I');
    EXPECT_NE(with.frames[i].parametricMask, 0u) << "frame " << i;
    EXPECT_EQ(with.frames[i].parametricMask & 1u, 0u) << "frame " << i << ": the base is always M_par's";
    EXPECT_EQ(without.frames[i].parametricMask, 0u) << "frame " << i;
    EXPECT_LT(4.0 * with.frames[i].geometryBytes, double(without.frames[i].geometryBytes))
      << "frame " << i << ": " << with.frames[i].geometryBytes << " bytes with M_par's details, "
      << without.frames[i].geometryBytes << " without";
  }
  const auto played = playWithinTarget(dir.file("with.awc"), s, o.targetError);
  playWithinTarget(dir.file("without.awc"), s, o.targetError);
  // The details are computed on first use: a fresh decoder that starts
  // anywhere gives the same frames.
  Decoder d;
  d.open(dir.file("with.awc"));
  for (int64_t i : {4, 1, 5, 0, 3, 2}) EXPECT_EQ(d.frame(i).positions, played[size_t(i)]) << "frame " << i;
}

TEST(IntraPrediction, KeyframesOfAChainAndOfGroupsUseTheirMasksInAnyOrder) {
  // P- and B-frames between keyframes every 4 frames: the I-frames' masks
  // sit beside the other frames' predictor masks, and random access
  // (which starts chains at those I-frames) gives playback's frames.
  const Sequence s = awc_test::rigidlyMoving(awc_test::icosphere(3), 11);
  TempDir dir;
  for (int32_t group : {0, 4}) {
    EncoderOptions o = rmseTarget(2e-4);
    o.keyframeInterval = 4;
    o.groupSize = group;
    const std::string path = dir.file("g" + std::to_string(group) + ".awc");
    const awc::EncoderStats st = encode(s, path, o);
    int masked = 0;
    for (const auto& f : st.frames) masked += f.type == 'I' && f.parametricMask != 0;
    EXPECT_EQ(masked, 3) << "group " << group << ": keyframes 0, 4 and 8";
    const auto played = playWithinTarget(path, s, o.targetError);
    Decoder d;
    d.open(path);
    for (int64_t i : {9, 2, 7, 4, 10, 0, 5, 8, 1, 6, 3})
      EXPECT_EQ(d.frame(i).positions, played[size_t(i)]) << "group " << group << ", frame " << i;
  }
}

TEST(IntraPrediction, AFlatParametricFrameKeepsZeroDetails) {
  // A flat grid has zero details: M_par's predict nothing, so no mask is
  // written and the file is the one without the prediction.
  Sequence s;
  s.mesh = awc_test::clothGrid(12, 10, true, 0.0, 0.0);
  for (int f = 0; f < 5; ++f) {
    std::vector<double> p = s.mesh.points;
    for (size_t i = 0; i < p.size(); i += 3) p[i + 2] += 0.1 * f * p[i] * p[i + 1];
    s.frames.push_back(std::move(p));
    s.times.push_back(double(f));
  }
  TempDir dir;
  EncoderOptions o = rmseTarget(1e-4);
  o.frameMode = awc::FrameMode::IOnly;
  const auto [with, without] = encodeWithAndWithout(s, dir, o);
  for (size_t i = 0; i < s.frames.size(); ++i) {
    EXPECT_EQ(with.frames[i].parametricMask, 0u) << "frame " << i;
    EXPECT_EQ(with.frames[i].geometryBytes, without.frames[i].geometryBytes) << "frame " << i;
  }
  EXPECT_EQ(with.fileBytes, without.fileBytes);
}

TEST(IntraPrediction, BoundsHoldAtEveryBudgetOfMaskedIFrames) {
  // A sphere that bulges as it turns, at a fixed rate with a reference
  // below it: every budget's error stays within the bounds the decoder
  // reports, on the I-frames (masked) and the P-frames predicted from them.
  Sequence s = awc_test::rigidlyMoving(awc_test::icosphere(3), 12);
  for (size_t f = 0; f < s.frames.size(); ++f)
    for (size_t i = 0; i < s.frames[f].size(); i += 3) s.frames[f][i] *= 1.0 + 0.04 * double(f);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 24;
  o.referenceBitsPerVertex = 6;
  o.keyframeInterval = 5;
  const awc::EncoderStats st = encode(s, dir.file("bulge.awc"), o);
  ASSERT_NE(st.frames[5].parametricMask, 0u);
  // The stored rate and the truncation series below it (cuts of 46341/2^16
  // of the one before, FORMAT.md), where the bounds are the encoder's
  // measurements; the reference budget is one of them.
  const double points = double(s.mesh.numPoints());
  std::vector<double> budgets;
  for (uint64_t cut = uint64_t(24 * points / 8); budgets.size() < 4; cut = (cut * 46341) >> 16)
    budgets.push_back((double(cut) + 0.5) * 8 / points);
  budgets.push_back(6.0);
  for (double bpv : budgets) {
    Decoder d;
    d.open(dir.file("bulge.awc"));
    awc::Budget b;
    b.kind = awc::Budget::BitsPerVertex;
    b.value = bpv;
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const awc::DecodedFrame fr = d.frame(i, b);
      ASSERT_FALSE(fr.drift) << bpv << " bpv, frame " << i;
      const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), s.mesh.numPoints());
      // The stored frame's RMSE is a float32 (rounded to nearest).
      EXPECT_LE(e.rmse / d.diagonal(), fr.rmseBound * (1 + 1e-6)) << bpv << " bpv, frame " << i;
      EXPECT_LE(e.maxError / d.diagonal(), fr.maxErrorBound * (1 + 1e-6)) << bpv << " bpv, frame " << i;
    }
  }
}

TEST(IntraPrediction, PFramesTakeMParsDetailsWhereTheirReferenceWobbled) {
  // A turning sphere whose odd frames carry bumps that the even frames do
  // not: an even P-frame's reference (the bumpy frame before it) is
  // farther from its shape than M_par, so its finer levels take M_par's
  // details (the frame's parametric mask), and the file is smaller.
  Sequence s = awc_test::rigidlyMoving(awc_test::icosphere(3), 9);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> bump(-0.02, 0.02);
  for (size_t f = 1; f < s.frames.size(); f += 2)
    for (double& x : s.frames[f]) x += bump(rng);
  TempDir dir;
  EncoderOptions o = rmseTarget(1e-4);
  o.groupSize = 0;  // the I/P chain: each frame refers to the one before
  const auto [with, without] = encodeWithAndWithout(s, dir, o);
  int evenMasked = 0;
  for (size_t f = 2; f < s.frames.size(); f += 2) {
    ASSERT_EQ(with.frames[f].type, 'P');
    evenMasked += with.frames[f].parametricMask != 0;
    EXPECT_EQ(without.frames[f].parametricMask, 0u);
  }
  EXPECT_GE(evenMasked, 3) << "of 4 even P-frames";
  EXPECT_LT(with.fileBytes, without.fileBytes);
  const auto played = playWithinTarget(dir.file("with.awc"), s, o.targetError);
  Decoder d;
  d.open(dir.file("with.awc"));
  for (int64_t i : {6, 3, 8, 1, 4, 7, 0, 2, 5}) EXPECT_EQ(d.frame(i).positions, played[size_t(i)]) << "frame " << i;
}

TEST(IntraPrediction, LevelsBeyondThirtyShareTheMasksLastBit) {
  // A mesh of more than 31 levels (a million vertices has about 100): bit
  // 31 of a mask stands for level 30 and every finer one, on both sides.
  const Sequence s = awc_test::rigidlyMoving(awc_test::clothGrid(90, 80, false, 0.2, 0.1), 3);
  TempDir dir;
  EncoderOptions o = rmseTarget(1e-4);
  o.frameMode = awc::FrameMode::IOnly;
  const auto [with, without] = encodeWithAndWithout(s, dir, o);
  ASSERT_GT(with.levels, 31) << "the fixture needs more levels than the mask has bits";
  for (size_t i = 0; i < s.frames.size(); ++i) {
    EXPECT_TRUE(with.frames[i].parametricMask & (1u << 31)) << "frame " << i << " mask " << with.frames[i].parametricMask;
    EXPECT_LT(2.0 * with.frames[i].geometryBytes, double(without.frames[i].geometryBytes)) << "frame " << i;
  }
  playWithinTarget(dir.file("with.awc"), s, o.targetError);
}
