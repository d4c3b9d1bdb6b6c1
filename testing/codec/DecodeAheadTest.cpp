// Streams decoded ahead (Decoder::Impl::ahead): while it synthesizes frame
// i, the decoder decodes on a worker the streams playback needs next (up to
// three on small meshes), and the caller decodes a queued one itself rather
// than wait.  They are used only when a later call asks for that frame at
// that budget.  Whatever the order of calls, every frame must be exactly
// what a decoder that decodes nothing ahead gives: a fresh decoder asked for
// that one frame.
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "parallel/WorkPool.h"

#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <vector>

using awc::Budget;
using awc::Decoder;
using awc::EncoderOptions;
using awc_test::Sequence;
using awc_test::TempDir;

namespace {

void encode(const Sequence& s, const std::string& path, const EncoderOptions& o) {
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
  for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
  e.finish();
}

// Playback at two budgets with a change mid-way, a jump back into a chain,
// a repeated frame, playback backwards, a random walk, playback to the end.
std::vector<std::pair<int64_t, Budget>> callsFor(int64_t F) {
  const Budget full{}, low{Budget::BitsPerVertex, 2.0}, rmse{Budget::RelativeRmse, 1e-3};
  std::vector<std::pair<int64_t, Budget>> calls;
  for (int64_t i = 0; i < F; ++i) calls.push_back({i, i < F / 2 ? full : low});
  for (int64_t i : {int64_t(2), int64_t(3), int64_t(3), int64_t(4), int64_t(5)}) calls.push_back({i, full});
  for (int64_t i = 9; i < 14; ++i) calls.push_back({i, rmse});
  for (int64_t i = F - 1; i > F - 6; --i) calls.push_back({i, full});
  std::mt19937 rng(11);
  for (int k = 0; k < 12; ++k) calls.push_back({int64_t(rng() % uint32_t(F)), k % 3 ? full : low});
  for (int64_t i = F / 3; i < F; ++i) calls.push_back({i, full});
  return calls;
}

void expectEveryCallAsAlone(const std::string& path) {
  Decoder d;
  d.open(path);
  const int64_t F = d.numFrames();
  ASSERT_GE(F, 16);
  size_t k = 0;
  for (const auto& [i, b] : callsFor(F)) {
    Decoder alone;
    alone.open(path);
    const awc::DecodedFrame got = d.frame(i, b), want = alone.frame(i, b);
    EXPECT_EQ(got.positions, want.positions) << "call " << k << ": frame " << i;
    EXPECT_EQ(got.drift, want.drift) << "call " << k << ": frame " << i;
    ++k;
  }
}

class DecodeAhead : public ::testing::Test {
protected:
  void SetUp() override {
    if (awc::WorkPool::shared().threads() < 2)
      GTEST_SKIP() << "one codec thread (AWC_NUM_THREADS or one CPU): nothing is decoded ahead";
  }
};

} // namespace

TEST_F(DecodeAhead, TheChainGivesWhatAFreshDecoderGives) {
  const Sequence s = awc_test::wavingCloth(24, 20, 30);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 6;
  o.referenceBitsPerVertex = 3;  // references read below the full budget: their chain cut
  o.keyframeInterval = 10;
  o.groupSize = 0;
  encode(s, dir.file("chain.awc"), o);
  expectEveryCallAsAlone(dir.file("chain.awc"));
}

TEST_F(DecodeAhead, GroupsGiveWhatAFreshDecoderGives) {
  // Groups of 8: playback needs a group's anchor and middle frames before
  // its first B-frame, and later frames come from what is kept.
  const Sequence s = awc_test::wavingCloth(24, 20, 30);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 5;
  o.keyframeInterval = 16;
  o.groupSize = 8;
  encode(s, dir.file("groups.awc"), o);
  expectEveryCallAsAlone(dir.file("groups.awc"));
}

TEST_F(DecodeAhead, WithoutKeptReferencesEveryFrameIsStillRight) {
  // Nothing kept between calls: every stream playback needs is its whole
  // chain again, and the plan's assumption that references stay is wrong.
  const Sequence s = awc_test::wavingCloth(24, 20, 24);
  TempDir dir;
  EncoderOptions o;
  o.bitsPerVertex = 4;
  o.keyframeInterval = 12;
  o.groupSize = 4;
  encode(s, dir.file("nokeep.awc"), o);
  Decoder d, alone;
  d.open(dir.file("nokeep.awc"));
  d.setReferenceMemory(0);
  for (const auto& [i, b] : callsFor(d.numFrames())) {
    alone.open(dir.file("nokeep.awc"));
    EXPECT_EQ(d.frame(i, b).positions, alone.frame(i, b).positions) << "frame " << i;
  }
}
