// Encoder and Decoder end to end on generated sequences.
#include "PlaybackChecks.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"
#include "awc/Metrics.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <fstream>
#include <random>

using awc::Budget;
using awc::Decoder;
using awc::Encoder;
using awc::EncoderOptions;
using awc_test::Sequence;
using awc_test::TempDir;
using awc_test::encode;
using awc_test::errorOf;

namespace {

// RMSE over the whole sequence relative to the diagonal.
double sequenceRmse(Decoder& d, const Sequence& s, const Budget& b) {
  double se = 0;
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i, b);
    const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), s.mesh.numPoints());
    se += e.rmse * e.rmse;
  }
  return std::sqrt(se / double(d.numFrames())) / d.diagonal();
}

} // namespace

TEST(SequenceCodec, EveryRateControlModeMeetsItsTarget) {
  const Sequence s = awc_test::wavingCloth();
  TempDir dir;
  struct Mode {
    awc::RateMode mode;
    double target;
    Budget::Kind budget;
  };
  for (auto frameMode : {awc::FrameMode::IOnly, awc::FrameMode::PFrames})
    for (Mode m : {Mode{awc::RateMode::RelativeRmse, 2e-4, Budget::RelativeRmse},
                   Mode{awc::RateMode::KGError, 0.5, Budget::KGError},
                   Mode{awc::RateMode::MaxError, 5e-4, Budget::MaxError}}) {
      EncoderOptions o;
      o.rateMode = m.mode;
      o.targetError = m.target;
      o.frameMode = frameMode;
      o.keyframeInterval = 5;
      const std::string path = dir.file("target.awc");
      const auto stats = encode(s, path, o);
      Decoder d;
      d.open(path);
      ASSERT_EQ(d.numFrames(), int64_t(s.frames.size()));
      for (int64_t i = 0; i < d.numFrames(); ++i) {
        const auto fr = d.frame(i);
        EXPECT_EQ(fr.time, s.times[size_t(i)]);
        const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), s.mesh.numPoints());
        const double diag = d.diagonal();
        const double value = m.mode == awc::RateMode::RelativeRmse ? e.rmse / diag
                             : m.mode == awc::RateMode::KGError    ? e.kg
                                                                   : e.maxError / diag;
        EXPECT_LE(value, m.target) << "frame " << i;
        // The stored frame's error is what the encoder recorded.
        EXPECT_NEAR(fr.rmseBound, e.rmse / diag, 1e-6 * (1 + fr.rmseBound));
        // The reader's error-target budget gives the stored cut or less.
        const auto viaTarget = d.frame(i, {m.budget, m.target});
        EXPECT_LE(viaTarget.bytesUsed, fr.bytesUsed);
        const auto e2 = awc::frameError(s.frames[size_t(i)].data(), viaTarget.positions.data(), s.mesh.numPoints());
        const double v2 = m.mode == awc::RateMode::RelativeRmse ? e2.rmse / diag
                          : m.mode == awc::RateMode::KGError    ? e2.kg
                                                                : e2.maxError / diag;
        EXPECT_LE(v2, m.target * (1 + 1e-6)) << "frame " << i << " via the truncation table";
      }
      EXPECT_EQ(stats.frames.size(), s.frames.size());
    }
}

TEST(SequenceCodec, AnErrorTargetStoresCloseToTheLeastBytesThatMeetIt) {
  // The encoder estimates the cut from a few measurements instead of a
  // bisection: it must still land close to the least bytes.  6 % fewer
  // bytes than stored must miss the target on nearly every frame (the error
  // is not strictly monotone in the bytes, so not on every one).
  const Sequence s = awc_test::wavingCloth();
  TempDir dir;
  EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = 1e-4;
  o.frameMode = awc::FrameMode::IOnly;  // every frame on its own: no drift below the stored cut
  const std::string path = dir.file("least.awc");
  encode(s, path, o);
  Decoder d;
  d.open(path);
  int missed = 0, frames = 0;
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const double stored = d.storedBitsPerVertex(i);
    if (stored * s.mesh.numPoints() / 8 < 200) continue;  // a few bytes: 6 % is not one byte
    const auto fewer = d.frame(i, {Budget::BitsPerVertex, 0.94 * stored});
    const auto e = awc::frameError(s.frames[size_t(i)].data(), fewer.positions.data(), s.mesh.numPoints());
    missed += e.rmse / d.diagonal() > o.targetError;
    ++frames;
  }
  ASSERT_GT(frames, 10);
  EXPECT_GE(missed, frames * 9 / 10) << "only " << missed << " of " << frames << " frames miss the target with 6 % fewer bytes";
}

TEST(SequenceCodec, SmoothMotionIsPredictedToSecondOrder) {
  // A wave travelling at constant speed, sampled finely in time: each frame
  // is close to the linear extrapolation of the two before.  The second-
  // order predictor must make the P-frames clearly smaller at the same target,
  // every frame must still meet it, and random access must decode exactly
  // what playback decodes (the chain holds two frames now).
  Sequence s;
  s.mesh = awc_test::clothGrid(24, 20, true, 0.2, 0.05);
  for (int f = 0; f < 40; ++f) {
    const double t = 0.02 * f;
    std::vector<double> p = s.mesh.points;
    for (size_t i = 0; i < p.size(); i += 3) {
      const double x = s.mesh.points[i], y = s.mesh.points[i + 1];
      p[i + 2] += 0.15 * std::sin(4 * x - 6 * t) * y;
    }
    s.frames.push_back(std::move(p));
    s.times.push_back(t);
  }
  TempDir dir;
  EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = 5e-5;
  o.keyframeInterval = 40;
  o.groupSize = 0;  // the I/P chain: every frame but the first a P-frame
  auto pBytes = [](const awc::EncoderStats& st) {
    double b = 0;
    for (const auto& f : st.frames) b += f.type == 'P' ? f.geometryBytes : 0;
    return b;
  };
  const double second = pBytes(encode(s, dir.file("second.awc"), o));
  o.secondOrderPrediction = false;
  const double first = pBytes(encode(s, dir.file("first.awc"), o));
  // Measured 0.79: the coarse levels' residuals drop 2-4x, the finest
  // levels carry the coding noise either way.
  EXPECT_LT(second, 0.85 * first) << "P-frames: " << second << " vs " << first << " bytes";
  const std::vector<std::vector<double>> played = awc_test::playWithinTarget(dir.file("second.awc"), s, o.targetError);
  Decoder r;
  r.open(dir.file("second.awc"));
  for (int64_t i : {37, 5, 22, 23, 2, 39, 10})
    EXPECT_EQ(r.frame(i).positions, played[size_t(i)]) << "frame " << i;
}

TEST(SequenceCodec, AWholeRunTargetHoldsAtEveryPrefixAndCostsLessThanPerFrameTargets) {
  // RMSE over every vertex of every frame within the target, at every
  // prefix of the run that ends at an anchor (the frames are coded anchor
  // first, then the B-frames before it), and about the bytes of asking
  // every frame for it.
  const Sequence s = awc_test::wavingCloth(24, 20, 30);
  TempDir dir;
  EncoderOptions o;
  o.rateMode = awc::RateMode::SequenceRmse;
  o.targetError = 2e-4;
  o.keyframeInterval = 10;
  const auto run = encode(s, dir.file("run.awc"), o);
  o.rateMode = awc::RateMode::RelativeRmse;
  const auto perFrame = encode(s, dir.file("frame.awc"), o);
  Decoder d;
  d.open(dir.file("run.awc"));
  double squared = 0;
  int aboveTarget = 0;
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i);
    const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), s.mesh.numPoints());
    squared += e.rmse * e.rmse;
    aboveTarget += e.rmse / d.diagonal() > o.targetError;
    if (d.frameType(i) != 'B')
      EXPECT_LE(std::sqrt(squared / double(i + 1)) / d.diagonal(), o.targetError * (1 + 1e-5)) << "frames 0.." << i;
  }
  // The allocation weighs each frame's curve alone, not what its
  // dependents inherit from it: with format 12's quadratic B-frames this
  // fixture comes out 0.6 % above per-frame targets (1 % below without
  // them; DESIGN.md, "Known limits"). The bound catches an allocation
  // that goes astray.
  EXPECT_LT(double(run.fileBytes), 1.02 * double(perFrame.fileBytes)) << run.fileBytes << " against " << perFrame.fileBytes;
  // The bits really moved between frames: some frames are above the target.
  EXPECT_GT(aboveTarget, 0);
}

TEST(SequenceCodec, FixedRateUsesItsBudgetAndErrorFallsAsTheBudgetGrows) {
  const Sequence s = awc_test::wavingCloth();
  TempDir dir;
  for (auto frameMode : {awc::FrameMode::IOnly, awc::FrameMode::PFrames}) {
    EncoderOptions o;
    o.bitsPerVertex = 8;
    o.frameMode = frameMode;
    o.referenceBitsPerVertex = 0.5;  // every budget below is drift-free
    encode(s, dir.file("fixed.awc"), o);
    Decoder d;
    d.open(dir.file("fixed.awc"));
    const int64_t V = d.numPoints();
    for (int64_t i = 0; i < d.numFrames(); ++i) EXPECT_LE(d.storedBitsPerVertex(i), 8.0 + 8.0 / double(V));
    double prev = INFINITY;
    for (double bpv : {0.5, 1.0, 2.0, 4.0, 8.0}) {
      const double e = sequenceRmse(d, s, {Budget::BitsPerVertex, bpv});
      EXPECT_LE(e, prev) << bpv << " bits per vertex";
      prev = e;
    }
    EXPECT_LT(prev, 2e-4);
  }
}

TEST(SequenceCodec, EveryByteCutOfAFrameDecodes) {
  const Sequence s = awc_test::wavingCloth(12, 10, 3);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 6;
  encode(s, dir.file("cut.awc"), o);
  Decoder d;
  d.open(dir.file("cut.awc"));
  const double V = double(d.numPoints());
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const uint32_t stored = uint32_t(d.storedBitsPerVertex(i) * V / 8 + 0.5);
    for (uint32_t bytes = 0; bytes <= stored; ++bytes) {
      const auto fr = d.frame(i, {Budget::BitsPerVertex, 8.0 * bytes / V});
      ASSERT_EQ(fr.bytesUsed, bytes);
      for (double x : fr.positions) ASSERT_TRUE(std::isfinite(x)) << "frame " << i << " cut " << bytes;
    }
  }
}

// The index keeps the errors of the cuts below the stored frame rounded up
// (bfloat16): whatever cut an error target picks, the bound the reader
// reports must not be below the error it gets.
TEST(SequenceCodec, ReportedBoundsAreNeverBelowTheErrorAtEveryTruncationPoint) {
  const Sequence s = awc_test::wavingCloth();
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 8;
  o.keyframeInterval = 6;
  encode(s, dir.file("bounds.awc"), o);
  Decoder d;
  d.open(dir.file("bounds.awc"));
  int distinctCuts = 0;
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    uint32_t previous = UINT32_MAX;
    for (double target = 1e-1; target > 1e-6; target *= 0.6) {
      const auto fr = d.frame(i, {Budget::RelativeRmse, target});
      const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), d.numPoints());
      EXPECT_LE(e.rmse / d.diagonal(), fr.rmseBound * (1 + 1e-6)) << "frame " << i << " target " << target;
      EXPECT_LE(e.maxError / d.diagonal(), fr.maxErrorBound * (1 + 1e-6)) << "frame " << i << " target " << target;
      // ... and not far above it either (the index's steps of 1/16 octave,
      // at most 4.4 % high, not a loose guess).
      EXPECT_GE(e.rmse / d.diagonal(), fr.rmseBound / 1.0445) << "frame " << i << " target " << target;
      distinctCuts += fr.bytesUsed != previous;
      previous = fr.bytesUsed;
    }
  }
  EXPECT_GT(distinctCuts, 3 * d.numFrames());  // the targets really walked the tables
}

TEST(SequenceCodec, RigidMotionCostsAlmostNothingPerPFrame) {
  // A bumpy surface, so that its details cost something.
  const Sequence s = awc_test::rigidlyMoving(awc_test::clothGrid(64, 64, false, 0.3, 0.3), 8);
  TempDir dir;
  EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = 3e-5;
  const auto stats = encode(s, dir.file("rigid.awc"), o);
  // Against I-frames that code their details (format 11's I-frames take
  // M_par's, which a rigid motion leaves as they are: IntraPredictionTest).
  o.frameMode = awc::FrameMode::IOnly;
  o.parametricDetails = false;
  const auto intra = encode(s, dir.file("rigid-i.awc"), o);
  double pBytes = 0, iBytes = 0;
  for (size_t f = 1; f < stats.frames.size(); ++f) {
    pBytes += stats.frames[f].geometryBytes;
    iBytes += intra.frames[f].geometryBytes;
  }
  pBytes /= double(stats.frames.size() - 1);
  iBytes /= double(stats.frames.size() - 1);
  // Only the base mesh moves in the detail domain: a P-frame costs about its
  // base coordinates (at most 3 bytes each) plus a little for the empty
  // detail planes.
  EXPECT_LT(pBytes, 0.1 * iBytes) << "I " << iBytes << " B, mean P " << pBytes << " B";
  EXPECT_LT(pBytes, 9.0 * double(stats.baseVertices) + 0.02 * double(stats.numPoints))
      << "base vertices " << stats.baseVertices;
  // And every frame still meets the target.
  for (const auto& f : stats.frames) EXPECT_LE(f.rmse, 3e-5);
}

TEST(SequenceCodec, BudgetsAtOrAboveTheReferenceDoNotDrift) {
  const Sequence s = awc_test::wavingCloth(24, 20, 16);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 8;
  o.referenceBitsPerVertex = 2;
  o.keyframeInterval = 16;
  encode(s, dir.file("ref.awc"), o);
  Decoder d;
  d.open(dir.file("ref.awc"));
  for (double bpv : {2.0, 3.0, 8.0}) {
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const auto fr = d.frame(i, {Budget::BitsPerVertex, bpv});
      EXPECT_FALSE(fr.drift);
      const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), d.numPoints());
      // At most the error the encoder measured at the table point below the budget.
      EXPECT_LE(e.rmse / d.diagonal(), fr.rmseBound * 1.05 + 1e-12) << bpv << " bpv, frame " << i;
    }
  }
  // Below the reference budget the decoder reports drift.
  bool drifted = false;
  for (int64_t i = 0; i < d.numFrames(); ++i) drifted |= d.frame(i, {Budget::BitsPerVertex, 1.0}).drift;
  EXPECT_TRUE(drifted);
}

TEST(SequenceCodec, RandomAccessEqualsSequentialPlayback) {
  const Sequence s = awc_test::wavingCloth(20, 16, 14);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 3;
  o.keyframeInterval = 5;
  encode(s, dir.file("ra.awc"), o);
  Decoder seq, rnd;
  seq.open(dir.file("ra.awc"));
  rnd.open(dir.file("ra.awc"));
  for (const Budget& b : {Budget{}, Budget{Budget::BitsPerVertex, 1.5}}) {
    std::vector<std::vector<double>> ref;
    for (int64_t i = 0; i < seq.numFrames(); ++i) ref.push_back(seq.frame(i, b).positions);
    std::vector<int64_t> order;
    for (int64_t i = seq.numFrames() - 1; i >= 0; --i) order.push_back(i);
    std::mt19937 rng(3);
    for (int k = 0; k < 20; ++k) order.push_back(int64_t(rng() % uint32_t(seq.numFrames())));
    for (int64_t i : order) EXPECT_EQ(rnd.frame(i, b).positions, ref[size_t(i)]) << "frame " << i;
  }
}

// Skipping forward continues the chain from where it is (and decodes the
// skipped streams on all threads); the result must be what a decoder that
// starts from the keyframe gives.
TEST(SequenceCodec, SkippingForwardEqualsAFreshDecoder) {
  const Sequence s = awc_test::wavingCloth(24, 20, 26);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 6;
  o.referenceBitsPerVertex = 3;
  o.keyframeInterval = 12;
  encode(s, dir.file("skip.awc"), o);
  Decoder d;
  d.open(dir.file("skip.awc"));
  const Budget full{}, low{Budget::BitsPerVertex, 2.0};
  const std::vector<std::pair<int64_t, Budget>> calls = {
      {0, full}, {3, full}, {4, full}, {11, full}, {13, full}, {19, low}, {20, low}, {23, low}, {5, full}, {9, full}};
  for (const auto& [i, b] : calls) {
    ASSERT_LT(i, d.numFrames());
    Decoder fresh;
    fresh.open(dir.file("skip.awc"));
    const auto got = d.frame(i, b), want = fresh.frame(i, b);
    EXPECT_EQ(got.positions, want.positions) << "frame " << i;
    EXPECT_EQ(got.drift, want.drift) << "frame " << i;
  }
}

TEST(SequenceCodec, SameInputGivesTheSameBytes) {
  const Sequence s = awc_test::wavingCloth();
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 4;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  encode(s, dir.file("a.awc"), o);
  omp_set_num_threads(std::max(2, threads));
  encode(s, dir.file("b.awc"), o);
  omp_set_num_threads(threads);
  EXPECT_EQ(awc_test::fileBytes(dir.file("a.awc")), awc_test::fileBytes(dir.file("b.awc")));
}

TEST(SequenceCodec, CellsArraysAndTimesRoundTripExactly) {
  const Sequence s = awc_test::wavingCloth(10, 8, 4);
  TempDir dir;
  const int64_t V = s.mesh.numPoints(), C = s.mesh.cells.numCells();
  awc::DataArray id{"CellId", awc::Association::Cell, awc::ValueType::Int32, 1, C, {}};
  for (int32_t c = 0; c < C; ++c)
    id.bytes.insert(id.bytes.end(), reinterpret_cast<uint8_t*>(&c), reinterpret_cast<uint8_t*>(&c) + 4);
  std::vector<std::vector<awc::DataArray>> perFrame;
  awc::DataArray vel{"Velocity", awc::Association::Point, awc::ValueType::Float64, 3, V, {}};
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const auto* b = reinterpret_cast<const uint8_t*>(s.frames[f].data());
    vel.bytes.assign(b, b + 24 * V);
    // CellId only in the first frame: later frames keep its values.
    perFrame.push_back(f == 0 ? std::vector<awc::DataArray>{id, vel} : std::vector<awc::DataArray>{vel});
  }
  EncoderOptions o;
  o.arrays.mode = awc::FieldMode::Lossless;
  encode(s, dir.file("arrays.awc"), o, {awc::fieldInfoOf(id), awc::fieldInfoOf(vel)}, perFrame);
  Decoder d;
  d.open(dir.file("arrays.awc"));
  EXPECT_EQ(d.cells().offsets, s.mesh.cells.offsets);
  EXPECT_EQ(d.cells().connectivity, s.mesh.cells.connectivity);
  ASSERT_EQ(d.fields().size(), 2u);
  EXPECT_EQ(d.fields()[0].coding.mode, awc::FieldMode::Lossless);
  EXPECT_EQ(d.times(), s.times);
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i);
    ASSERT_EQ(fr.arrays.size(), 2u);
    EXPECT_TRUE(fr.arrays[0] == id);
    EXPECT_TRUE(fr.arrays[1] == perFrame[size_t(i)].back());
    EXPECT_EQ(fr.fieldReports[1].maxErrorBound, 0.0);
  }
}

TEST(SequenceCodec, BadInputToTheEncoderIsRefusedWithAClearMessage) {
  const Sequence s = awc_test::wavingCloth(8, 8, 3);
  TempDir dir;
  const std::string path = dir.file("bad.awc");
  EncoderOptions o;
  o.keyframeInterval = 0;
  EXPECT_NE(errorOf([&] { encode(s, path, o); }).find("KeyframeInterval"), std::string::npos);
  o = EncoderOptions{};
  o.transform.scaleExponent = 0;
  EXPECT_NE(errorOf([&] { encode(s, path, o); }).find("detail scale exponent must be in (0, 1], got 0"),
            std::string::npos);
  Encoder e;
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells);
  e.addFrame(1.0, s.frames[0].data());
  EXPECT_NE(errorOf([&] { e.addFrame(1.0, s.frames[1].data()); }).find("time values must increase"), std::string::npos);
  std::vector<double> nan = s.frames[1];
  nan[3 * 5 + 2] = NAN;
  const std::string m = errorOf([&] { e.addFrame(2.0, nan.data()); });
  EXPECT_NE(m.find("time step 1"), std::string::npos) << m;
  EXPECT_NE(m.find("vertex 5"), std::string::npos) << m;
  awc::DataArray wrong{"w", awc::Association::Point, awc::ValueType::Float32, 1, 3, std::vector<uint8_t>(12)};
  EXPECT_NE(errorOf([&] { e.addFrame(3.0, s.frames[1].data(), {wrong}); }).find("'w'"), std::string::npos);
  // Nothing appears at the target path until finish().
  EXPECT_FALSE(std::ifstream(path).good());
}

TEST(SequenceCodec, AbandonedEncoderLeavesNoFile) {
  const Sequence s = awc_test::wavingCloth(8, 8, 3);
  TempDir dir;
  {
    Encoder e;
    e.open(dir.file("never.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells);
    e.addFrame(0, s.frames[0].data());
  }
  EXPECT_EQ(std::system(("test -z \"$(ls -A '" + dir.path + "')\"").c_str()), 0);
}
