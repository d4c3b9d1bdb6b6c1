// B-frames on the quadratic through a third reference (format 12): the far
// end of the interval bisection halved, on the frame's way from its
// keyframe.  Where motion accelerates (a falling, bending cloth), the
// interpolation between two references misses the curvature the quadratic
// follows; the third reference costs a jump no extra stream.
#include "PlaybackChecks.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "sequence/PredictionStructure.h"

#include <gtest/gtest.h>

#include <cmath>

using awc::Decoder;
using awc::EncoderOptions;
using awc::FrameType;
using awc::PredictionStructure;
using awc_test::Sequence;
using awc_test::TempDir;

namespace {

// A cloth falling under gravity while it bends ever faster: every
// coordinate quadratic in time, sampled at uneven steps.
Sequence acceleratingCloth(int frames) {
  Sequence s;
  s.mesh = awc_test::clothGrid(24, 20, true, 0.2, 0.05);
  double t = 0;
  for (int f = 0; f < frames; ++f) {
    std::vector<double> p = s.mesh.points;
    for (size_t i = 0; i < p.size(); i += 3)
      p[i + 2] += -4.9 * t * t + 3.0 * t * t * std::sin(3 * p[i]) * p[i + 1] + 0.4 * t * p[i];
    s.frames.push_back(std::move(p));
    s.times.push_back(t);
    t += 0.02 + 0.004 * (f % 3);
  }
  return s;
}

EncoderOptions groupsAtRmse(double target) {
  EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = target;
  o.keyframeInterval = 32;
  o.groupSize = 8;
  return o;
}

int quadraticParts(uint32_t mask) {
  int n = 0;
  for (int p = 0; p < 16; ++p) n += ((mask >> (2 * p)) & 3u) == 3u;
  return n;
}

} // namespace

TEST(QuadraticBFrames, TakenWhereTheMotionAcceleratesAndSmallerThanTheInterpolation) {
  const Sequence s = acceleratingCloth(41);
  TempDir dir;
  EncoderOptions o = groupsAtRmse(2e-5);
  const awc::EncoderStats with = awc_test::encode(s, dir.file("q.awc"), o);
  o.quadraticInterpolation = false;
  const awc::EncoderStats without = awc_test::encode(s, dir.file("l.awc"), o);
  const PredictionStructure ps(o, 0, int64_t(s.frames.size()));
  int quadraticFrames = 0;
  for (size_t i = 0; i < with.frames.size(); ++i) {
    if (with.frames[i].type != 'B') continue;  // a P-frame's mask is one bit per part
    EXPECT_EQ(quadraticParts(without.frames[i].predictorMask), 0) << "frame " << i << " without the quadratic";
    if (quadraticParts(with.frames[i].predictorMask) == 0) continue;
    ++quadraticFrames;
    EXPECT_GE(ps.role(int64_t(i)).ref2, 0) << "frame " << i << " on a third reference it does not have";
  }
  // The middle of the first group has no third reference.
  // Measured: 33 B-frames on the quadratic, 13,309 bytes against 18,329.
  EXPECT_GE(quadraticFrames, 20);
  EXPECT_LT(double(with.fileBytes), 0.85 * double(without.fileBytes))
      << with.fileBytes << " bytes with the quadratic, " << without.fileBytes << " without";
}

TEST(QuadraticBFrames, AJumpDecodesNoMoreStreamsAndEqualsPlayback) {
  const Sequence s = acceleratingCloth(41);
  TempDir dir;
  const EncoderOptions o = groupsAtRmse(2e-5);
  awc_test::encode(s, dir.file("q.awc"), o);
  const std::vector<std::vector<double>> played = awc_test::playWithinTarget(dir.file("q.awc"), s, o.targetError);
  const PredictionStructure ps(o, 0, int64_t(s.frames.size()));
  for (int64_t i = 0; i < int64_t(played.size()); ++i) {
    Decoder d;  // from nothing: the frame's way from its keyframe
    d.open(dir.file("q.awc"));
    const awc::DecodedFrame f = d.frame(i);
    EXPECT_EQ(f.positions, played[size_t(i)]) << "frame " << i;
    int64_t anchors = 0;
    for (int64_t j = i / 32 * 32; j <= std::min<int64_t>(i / 8 * 8 + 8, int64_t(played.size()) - 1); ++j)
      anchors += ps.isAnchor(j);
    EXPECT_LE(f.streamsDecoded, anchors + 3) << "frame " << i;  // + log2(8) B-frames
  }
  // Backward on one decoder (the third references leave and come back).
  Decoder b;
  b.open(dir.file("q.awc"));
  for (int64_t i = int64_t(played.size()) - 1; i >= 0; --i)
    EXPECT_EQ(b.frame(i).positions, played[size_t(i)]) << "frame " << i;
}
