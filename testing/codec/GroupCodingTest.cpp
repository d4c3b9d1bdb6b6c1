// Hierarchical groups of B-frames (format 7): the prediction structure
// itself, and what it buys end to end -- bounded random access, the same
// frames in any order, fewer bytes on smooth motion, interpolation at the
// frames' own times.
#include "PlaybackChecks.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Metrics.h"
#include "sequence/PredictionStructure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using awc::Decoder;
using awc::EncoderOptions;
using awc::FrameRole;
using awc::FrameType;
using awc::PredictionStructure;
using awc_test::Sequence;
using awc_test::encode;
using awc_test::playWithinTarget;
using awc_test::TempDir;

namespace {

// Every frame at relative RMSE `target`, groups of `group` (0: the chain).
EncoderOptions rmseTarget(double target, int32_t keyframeInterval, int32_t group) {
  EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = target;
  o.keyframeInterval = keyframeInterval;
  o.groupSize = group;
  return o;
}

int ceilLog2(int64_t g) {
  int d = 0;
  while ((int64_t(1) << d) < g) ++d;
  return d;
}

// The encoder's coding order: each anchor, then the frames between it and
// the anchor before it by bisection.
std::vector<int64_t> codingOrder(const PredictionStructure& ps, int64_t first, int64_t end) {
  std::vector<int64_t> order;
  for (int64_t i = first; i < end; ++i) {
    if (!ps.isAnchor(i)) continue;
    order.push_back(i);
    if (i > first) PredictionStructure::bisectionOrder(ps.anchorAtOrBefore(i - 1), i, order);
  }
  return order;
}

// A smooth wave: what simulations write between two output steps.
Sequence smoothWave(int frames, const std::vector<double>& times = {}) {
  Sequence s;
  s.mesh = awc_test::clothGrid(24, 20, true, 0.2, 0.05);
  for (int f = 0; f < frames; ++f) {
    const double t = times.empty() ? 0.02 * f : times[size_t(f)];
    std::vector<double> p = s.mesh.points;
    for (size_t i = 0; i < p.size(); i += 3) p[i + 2] += 0.15 * std::sin(4 * p[i] - 6 * t) * p[i + 1];
    s.frames.push_back(std::move(p));
    s.times.push_back(t);
  }
  return s;
}

} // namespace

TEST(PredictionStructure, EveryFrameIsCodedOnceAfterItsReferences) {
  for (int32_t g : {2, 3, 4, 8, 16}) {
    for (int32_t k : {1, 5, 8, 32}) {
      for (int64_t n : {1, 2, 7, 9, 33, 45}) {
        EncoderOptions o;
        o.groupSize = g, o.keyframeInterval = k;
        const int64_t first = 3, end = first + n;
        const PredictionStructure ps(o, first, end);
        const std::vector<int64_t> order = codingOrder(ps, first, end);
        SCOPED_TRACE("G " + std::to_string(g) + ", K " + std::to_string(k) + ", " + std::to_string(n) + " frames");
        std::vector<int64_t> sorted = order;
        std::sort(sorted.begin(), sorted.end());
        ASSERT_EQ(sorted.size(), size_t(n));
        for (int64_t i = 0; i < n; ++i) ASSERT_EQ(sorted[size_t(i)], first + i) << "coded twice or never";
        std::vector<int64_t> position(size_t(end), -1);
        for (size_t p = 0; p < order.size(); ++p) position[size_t(order[p])] = int64_t(p);
        std::vector<bool> referredTo(size_t(end), false);
        for (int64_t i = first; i < end; ++i) {
          const FrameRole r = ps.role(i);
          const int64_t sinceKey = (i - first) % k;
          EXPECT_EQ(r.type == FrameType::I, sinceKey == 0) << "frame " << i;
          EXPECT_EQ(r.type != FrameType::B, ps.isAnchor(i)) << "frame " << i;
          if (r.type == FrameType::I) continue;
          ASSERT_GE(r.ref0, first);
          EXPECT_LT(position[size_t(r.ref0)], position[size_t(i)]) << "frame " << i << " before its reference";
          referredTo[size_t(r.ref0)] = true;
          if (r.type == FrameType::P) {
            EXPECT_EQ(r.ref0, ps.anchorAtOrBefore(i - 1)) << "a P anchor refers to the anchor before it";
            EXPECT_TRUE(ps.isAnchor(r.ref0));
            continue;
          }
          EXPECT_LT(r.ref0, i);
          EXPECT_GT(r.ref1, i);
          EXPECT_LT(r.ref1, end);
          EXPECT_LT(position[size_t(r.ref1)], position[size_t(i)]) << "frame " << i << " before its reference";
          referredTo[size_t(r.ref1)] = true;
          EXPECT_LE(r.level, ceilLog2(g)) << "frame " << i;
          // No keyframe lies inside the span it interpolates over.
          for (int64_t j = r.ref0 + 1; j < r.ref1; ++j) EXPECT_NE((j - first) % k, 0) << "frame " << i;
          // Format 12's third reference: outside the span, on the frame's
          // way from its keyframe (a reference of a reference), absent
          // only for the middle of a group that starts at a keyframe.
          EXPECT_EQ(r.ref2 < 0, r.level == 1 && (r.ref0 - first) % k == 0) << "frame " << i;
          if (r.ref2 >= 0) {
            EXPECT_TRUE(r.ref2 < r.ref0 || r.ref2 > r.ref1) << "frame " << i;
            std::vector<int64_t> way{r.ref0, r.ref1};
            for (size_t w = 0; w < way.size(); ++w) {
              const FrameRole up = ps.role(way[w]);
              for (int64_t j : {up.ref0, up.ref1, up.ref2})
                if (j >= 0 && std::find(way.begin(), way.end(), j) == way.end()) way.push_back(j);
            }
            EXPECT_NE(std::find(way.begin(), way.end(), r.ref2), way.end()) << "frame " << i << "'s third reference";
          }
        }
        for (int64_t i = first; i < end; ++i)
          if (ps.role(i).type == FrameType::B) EXPECT_EQ(ps.role(i).isReference, referredTo[size_t(i)]) << "frame " << i;
      }
    }
  }
}

namespace {

// The random-access tests' files: smooth motion at RMSE 1e-4, keyframes
// every 32, as groups of 8 (g.awc) and as the chain (c.awc).
void encodeGroupsAndChain(const Sequence& s, const TempDir& dir) {
  EncoderOptions o = rmseTarget(1e-4, 32, 8);
  encode(s, dir.file("g.awc"), o);
  o.groupSize = 0;
  encode(s, dir.file("c.awc"), o);
}

// Frames 0 .. n-1 in a shuffled order (the same for a seed).
std::vector<int64_t> shuffledFrames(int64_t n, unsigned seed) {
  std::vector<int64_t> order(static_cast<size_t>(n));
  for (size_t i = 0; i < order.size(); ++i) order[i] = int64_t(i);
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  return order;
}

} // namespace

TEST(GroupCoding, RandomAccessDecodesFewStreamsAndEqualsPlayback) {
  const Sequence s = smoothWave(45);
  TempDir dir;
  encodeGroupsAndChain(s, dir);
  Decoder play;
  play.open(dir.file("g.awc"));
  std::vector<std::vector<double>> played;
  for (int64_t i = 0; i < play.numFrames(); ++i) played.push_back(play.frame(i).positions);
  const PredictionStructure ps(play.options(), 0, play.numFrames());
  // A fresh decoder per step: what a jump costs from nothing.
  int64_t worstGroups = 0, worstChain = 0;
  for (int64_t i = 0; i < play.numFrames(); ++i) {
    Decoder d, c;
    d.open(dir.file("g.awc"));
    c.open(dir.file("c.awc"));
    const awc::DecodedFrame f = d.frame(i);
    EXPECT_EQ(f.positions, played[size_t(i)]) << "frame " << i;
    // The anchors since the keyframe (and the next one), then the bisection.
    int64_t anchors = 0;
    for (int64_t j = i / 32 * 32; j <= std::min<int64_t>(i / 8 * 8 + 8, play.numFrames() - 1); ++j) anchors += ps.isAnchor(j);
    EXPECT_LE(f.streamsDecoded, anchors + ceilLog2(8)) << "frame " << i;
    worstGroups = std::max(worstGroups, f.streamsDecoded);
    worstChain = std::max(worstChain, c.frame(i).streamsDecoded);
  }
  EXPECT_EQ(worstChain, 32) << "a chain replays every frame since its keyframe";
  EXPECT_LE(worstGroups, 8);
  // Shuffled on one decoder: the same frames.
  Decoder r;
  r.open(dir.file("g.awc"));
  for (int64_t i : shuffledFrames(play.numFrames(), 7)) EXPECT_EQ(r.frame(i).positions, played[size_t(i)]) << "frame " << i;
  // Backward, frame by frame (scrubbing the slider to the left).
  Decoder b;
  b.open(dir.file("g.awc"));
  for (int64_t i = b.numFrames() - 1; i >= 0; --i) EXPECT_EQ(b.frame(i).positions, played[size_t(i)]) << "frame " << i;
}

// Scrubbing: steps revisited in a shuffled order decode their own stream
// only once their references are kept (Decoder::setReferenceMemory), with
// the values of playback; with no reference memory beyond playback's, a
// revisit replays its chain or group again, to the same values.
TEST(GroupCoding, KeptReferencesMakeARevisitDecodeOneStream) {
  const Sequence s = smoothWave(45);
  TempDir dir;
  encodeGroupsAndChain(s, dir);
  for (const char* name : {"g.awc", "c.awc"}) {
    const std::vector<std::vector<double>> played = playWithinTarget(dir.file(name), s, 1e-4);
    const std::vector<int64_t> order = shuffledFrames(int64_t(played.size()), 11);
    for (const uint64_t memory : {Decoder::kDefaultReferenceMemory, uint64_t(0)}) {
      Decoder d;
      d.setReferenceMemory(memory);
      d.open(dir.file(name));
      EXPECT_EQ(d.referenceMemory(), memory);
      int64_t firstPass = 0, secondPass = 0, worst = 0;
      for (int pass = 0; pass < 2; ++pass)
        for (int64_t i : order) {
          const awc::DecodedFrame f = d.frame(i);
          EXPECT_EQ(f.positions, played[size_t(i)]) << name << " frame " << i << " pass " << pass;
          (pass == 0 ? firstPass : secondPass) += f.streamsDecoded;
          if (pass == 1) worst = std::max(worst, f.streamsDecoded);
        }
      if (memory > 0) {
        EXPECT_EQ(worst, 1) << name << ": a revisited step replayed its references";
        EXPECT_LT(secondPass, firstPass) << name;
      } else {
        EXPECT_GT(worst, 2) << name << ": without reference memory a jump replays";
      }
    }
  }
}

TEST(GroupCoding, BFramesCostLessThanAChainOnSmoothMotion) {
  const Sequence s = smoothWave(33);
  TempDir dir;
  EncoderOptions o = rmseTarget(5e-5, 32, 8);
  const awc::EncoderStats groups = encode(s, dir.file("g.awc"), o);
  o.groupSize = 0;
  const awc::EncoderStats chain = encode(s, dir.file("c.awc"), o);
  double bBytes = 0, pBytes = 0;
  int bFrames = 0, pFrames = 0;
  for (const auto& f : groups.frames) {
    if (f.type == 'B') bBytes += f.geometryBytes, ++bFrames;
    EXPECT_LE(f.rmse, o.targetError * (1 + 1e-6));
  }
  for (const auto& f : chain.frames)
    if (f.type == 'P') pBytes += f.geometryBytes, ++pFrames;
  ASSERT_EQ(bFrames, 28);  // 32 frames after the keyframe, anchors every 8
  // Interpolated from both sides, a B-frame's residual is the motion's
  // curvature, not its velocity: measured 0.40 of a chain's P-frame here.
  EXPECT_LT(bBytes / bFrames, 0.7 * pBytes / pFrames);
  EXPECT_LT(groups.fileBytes, chain.fileBytes);
}

TEST(GroupCoding, BFramesInterpolateAtTheirOwnTimes) {
  // Motion linear in time, sampled unevenly: interpolating at the time
  // values predicts every B-frame up to its references' coding noise.  The
  // same frames labelled with even times (what interpolating by frame
  // position would assume) leave the uneven motion in every residual
  // (measured 2282 against 5112 bytes).
  std::vector<double> t, even;
  std::mt19937 g(3);
  double at = 0;
  for (int f = 0; f < 17; ++f) {
    t.push_back(at += 0.005 + 0.05 * std::uniform_real_distribution<double>()(g));
    even.push_back(0.03 * (f + 1));
  }
  Sequence s;
  s.mesh = awc_test::clothGrid(20, 16, true, 0.2, 0.05);
  for (int f = 0; f < 17; ++f) {
    std::vector<double> p = s.mesh.points;
    for (size_t i = 0; i < p.size(); i += 3) p[i + 2] += 2.0 * t[size_t(f)] * std::sin(3 * p[i]) * p[i + 1];
    s.frames.push_back(std::move(p));
    s.times.push_back(t[size_t(f)]);
  }
  TempDir dir;
  const EncoderOptions o = rmseTarget(2e-5, 16, 16);
  auto bBytes = [](const awc::EncoderStats& st) {
    double b = 0;
    for (const auto& f : st.frames) b += f.type == 'B' ? f.geometryBytes : 0;
    return b;
  };
  const double timed = bBytes(encode(s, dir.file("t.awc"), o));
  Sequence relabelled = s;
  relabelled.times = even;
  const double positional = bBytes(encode(relabelled, dir.file("e.awc"), o));
  EXPECT_LT(timed, 0.7 * positional) << "B-frames at their times " << timed << " bytes, at even times " << positional;
  Decoder d;
  d.open(dir.file("t.awc"));
  ASSERT_EQ(d.frameType(8), 'B');
  playWithinTarget(dir.file("t.awc"), s, o.targetError);
}

TEST(GroupCoding, BFramesTakeOneReferenceWhereTheMotionIsNotSmooth) {
  // At rest up to frame 4, then moving (linearly in time): frame 4, the
  // middle of the group 0..8, lies on the rest, where interpolating towards
  // frame 8 would predict half its motion.  It takes frame 0 alone on most
  // parts (its mask says so), and every frame still decodes within the
  // target, in any order.
  Sequence s;
  s.mesh = awc_test::clothGrid(20, 16, true, 0.2, 0.05);
  for (int f = 0; f < 9; ++f) {
    std::vector<double> p = s.mesh.points;
    const double t = f <= 4 ? 0.0 : 0.05 * (f - 4);
    for (size_t i = 0; i < p.size(); i += 3) p[i + 2] += 0.3 * t * std::sin(3 * p[i]) * p[i + 1];
    s.frames.push_back(std::move(p));
    s.times.push_back(0.02 * f);
  }
  TempDir dir;
  const EncoderOptions o = rmseTarget(2e-5, 32, 8);
  const awc::EncoderStats st = encode(s, dir.file("step.awc"), o);
  ASSERT_EQ(st.frames[4].type, 'B');
  int earlier = 0, parts = 0;
  for (int p = 0; p < 16; ++p) {
    const uint32_t code = (st.frames[4].predictorMask >> (2 * p)) & 3u;
    earlier += code == 1;
    parts += code != 0;
  }
  EXPECT_GE(earlier, 3) << "mask " << st.frames[4].predictorMask;
  EXPECT_EQ(earlier, parts) << "frame 4 never needs the later reference alone";
  const std::vector<std::vector<double>> played = playWithinTarget(dir.file("step.awc"), s, o.targetError);
  Decoder r;
  r.open(dir.file("step.awc"));
  for (int64_t i : {3, 7, 1, 8, 2, 0, 6}) EXPECT_EQ(r.frame(i).positions, played[size_t(i)]) << "frame " << i;
}
