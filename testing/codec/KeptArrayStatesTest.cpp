// The arrays' kept states (DecoderSegment::FieldChain::kept): a jump with
// arrays selected goes on from the nearest state of the chain it kept
// instead of the chain's keyframe.  Whatever the order of calls, the field
// budgets and the memory they may take, every frame's arrays must be
// exactly what a fresh decoder asked for that one frame gives.
#include "ArrayFixtures.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

using awc::Association;
using awc::Decoder;
using awc::ValueType;
using awc_test::Sequence;
using awc_test::TempDir;

namespace {

// The waving cloth with a lossy point array (its heights), a lossy cell
// array and a lossless integer one, keyframes every 16 frames.
std::string writeFile(const TempDir& dir, const Sequence& s, int32_t keyframeInterval = 16) {
  awc::EncoderOptions o;
  o.bitsPerVertex = 4;
  o.keyframeInterval = keyframeInterval;
  const std::vector<awc::FieldInfo> fields = {{"Height", Association::Point, ValueType::Float32, 1, {}},
                                              {"Area", Association::Cell, ValueType::Float64, 1, {}},
                                              {"Label", Association::Cell, ValueType::Int32, 1, {}}};
  const std::string path = dir.file("arrays.awc");
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, fields);
  for (size_t f = 0; f < s.frames.size(); ++f) {
    std::vector<float> height;
    for (int64_t v = 0; v < s.mesh.numPoints(); ++v) height.push_back(float(s.frames[f][3 * size_t(v) + 2]));
    std::vector<double> area;
    std::vector<int32_t> label;
    for (int64_t c = 0; c < s.mesh.cells.numCells(); ++c) {
      const int64_t a = s.mesh.cells.connectivity[size_t(s.mesh.cells.offsets[size_t(c)])];
      area.push_back(std::sin(0.3 * double(f) + 0.01 * double(c)) + s.frames[f][3 * size_t(a) + 2]);
      label.push_back(int32_t(3 * c + int64_t(f) / 5));
    }
    e.addFrame(s.times[f], s.frames[f].data(),
               {awc_test::makeArray("Height", Association::Point, ValueType::Float32, 1, height),
                awc_test::makeArray("Area", Association::Cell, ValueType::Float64, 1, area),
                awc_test::makeArray("Label", Association::Cell, ValueType::Int32, 1, label)});
  }
  e.finish();
  return path;
}

// Jumps into every chain, back and forth, the same frames again, a field
// budget change, playback, and a random walk.
struct Call {
  int64_t frame;
  double heightBudget;  // bits per value, 0: the stored budget
};
std::vector<Call> callsFor(int64_t F) {
  std::vector<Call> calls;
  for (int64_t i : {int64_t(13), int64_t(5), int64_t(29), int64_t(13), int64_t(14), int64_t(30), int64_t(2)})
    calls.push_back({i, 0});
  for (int64_t i : {int64_t(13), int64_t(9), int64_t(27)}) calls.push_back({i, 2.0});
  for (int64_t i = 20; i < 26; ++i) calls.push_back({i, 0});
  std::mt19937 rng(17);
  for (int k = 0; k < 24; ++k) calls.push_back({int64_t(rng() % uint32_t(F)), k % 5 == 4 ? 2.0 : 0.0});
  return calls;
}

void expectEveryCallAsAlone(const std::string& path, uint64_t referenceMemory) {
  Decoder d;
  d.open(path);
  d.setReferenceMemory(referenceMemory);
  ASSERT_GE(d.numFrames(), 32);
  size_t k = 0;
  for (const Call& c : callsFor(d.numFrames())) {
    d.setFieldBudget(0, c.heightBudget);
    Decoder alone;
    alone.open(path);
    alone.setFieldBudget(0, c.heightBudget);
    const awc::DecodedFrame got = d.frame(c.frame), want = alone.frame(c.frame);
    ASSERT_EQ(got.arrays.size(), want.arrays.size());
    for (size_t j = 0; j < got.arrays.size(); ++j) {
      EXPECT_TRUE(got.arrays[j] == want.arrays[j]) << "call " << k << ": frame " << c.frame << ", array " << j;
      EXPECT_EQ(got.fieldReports[j].drift, want.fieldReports[j].drift) << "call " << k << ": frame " << c.frame;
    }
    ++k;
  }
}

} // namespace

TEST(KeptArrayStates, JumpsGiveWhatAFreshDecoderGives) {
  const Sequence s = awc_test::wavingCloth(24, 20, 40);
  TempDir dir;
  const std::string path = writeFile(dir, s);
  expectEveryCallAsAlone(path, Decoder::kDefaultReferenceMemory);
}

// The reader sets the reference memory again before every step: the kept
// states must survive that (they did not: every jump replayed its arrays'
// chain from the keyframe through the reader).
TEST(KeptArrayStates, SurviveTheMemoryBeingSetAgain) {
  const Sequence s = awc_test::wavingCloth(24, 20, 40);
  TempDir dir;
  const std::string path = writeFile(dir, s);
  // The array entries frame 29 decodes after a jump to frame 30, with the
  // memory set again between them as `memory` says (0: not set).
  auto entriesFor29 = [&](int memory) {
    Decoder d;
    d.open(path);
    d.frame(30);  // a jump into the chains, keeping states on the way
    if (memory == 1) d.setReferenceMemory(d.referenceMemory());
    if (memory == 2) d.setReferenceMemory(d.referenceMemory() / 2);  // less room: the states go
    const int64_t before = d.fieldEntriesDecoded();
    d.frame(29);
    return d.fieldEntriesDecoded() - before;
  };
  Decoder fresh;
  fresh.open(path);
  fresh.frame(29);
  const int64_t fromStarts = fresh.fieldEntriesDecoded();
  const int64_t kept = entriesFor29(0);
  EXPECT_LT(kept, fromStarts) << "frame 29 did not go on from the states kept by the jump to 30";
  EXPECT_EQ(entriesFor29(1), kept) << "setting the same reference memory again dropped the kept states";
  EXPECT_EQ(entriesFor29(2), fromStarts) << "states kept in a room that changed";
}

TEST(KeptArrayStates, FewKeptStatesDroppedLeastRecentlyUsedGiveTheSame) {
  // Room for about two states per array: the calls keep evicting them.
  const Sequence s = awc_test::wavingCloth(24, 20, 40);
  TempDir dir;
  const std::string path = writeFile(dir, s);
  const uint64_t perState = 8 * uint64_t(s.mesh.cells.numCells()) * 3;
  expectEveryCallAsAlone(path, 3 * 2 * perState);
  expectEveryCallAsAlone(path, 0);  // none kept: every jump from the keyframe
}

// An array's chain restarts every 8 frames (kArrayChainFrames), not only
// at the keyframes: a jump into a run where nothing is decoded yet replays
// at most 8 entries of each array, where it replayed up to a keyframe
// interval's (32 here).
TEST(KeptArrayStates, AJumpReplaysAtMostEightEntriesOfAnArray) {
  const Sequence s = awc_test::wavingCloth(24, 20, 40);
  TempDir dir;
  const std::string path = writeFile(dir, s, 32);
  for (size_t k = 0; k < 3; ++k) {
    int64_t longest = 0;
    for (int64_t i = 0; i < int64_t(s.frames.size()); ++i) {
      Decoder d;
      d.setReferenceMemory(0);
      d.open(path);
      std::vector<bool> only(3, false);
      only[k] = true;
      d.setFieldSelection(only);
      d.frame(i);
      const int64_t entries = d.fieldEntriesDecoded();
      EXPECT_LE(entries, 8) << "array " << k << ", frame " << i;
      EXPECT_GE(entries, 1) << "array " << k << ", frame " << i;
      longest = std::max(longest, entries);
    }
    // The smooth point array is predicted from the frame before wherever
    // it may be: its chains run the whole 8 frames.
    if (k == 0) EXPECT_EQ(longest, 8) << "the point array's chains are shorter than 8";
  }
}

// A kept state is the array's values in its own type (and, after a
// wavelet entry, its coefficients), not a double copy of them as well: a
// float32 array's hierarchical states cost 4 bytes a value, so memory for
// three of them per array keeps three, and a jump back into a chain goes
// on from the one nearest before it.  (With a double copy in each state,
// 12 bytes a value, the same memory kept one, and this jump replayed the
// chain's 8 entries.)
TEST(KeptArrayStates, AStateCostsTheArraysOwnBytes) {
  const Sequence s = awc_test::wavingCloth(24, 20, 40);
  TempDir dir;
  const std::string path = writeFile(dir, s);
  const uint64_t oneState = 4 * uint64_t(s.mesh.numPoints());  // Height, float32
  Decoder d;
  d.open(path);
  d.setReferenceMemory(3 * 3 * oneState);  // three arrays share it
  d.setFieldSelection({true, false, false});
  d.frame(22);  // keeps the states of 16, 20 and 22
  d.frame(10);  // keeps 8 and 10 in the room of 16 and 20
  const int64_t before = d.fieldEntriesDecoded();
  d.frame(23);
  EXPECT_EQ(d.fieldEntriesDecoded() - before, 1) << "frame 23 did not go on from the kept state of frame 22";
  Decoder alone;
  alone.open(path);
  alone.setFieldSelection({true, false, false});
  EXPECT_TRUE(d.frame(23).arrays[0] == alone.frame(23).arrays[0]);
}

// A step's arrays decode side by side on the pool's threads (from a few
// thousand values, counted over the entries a jump replays) and one after
// the other below that; an array selected alone always decodes on the
// caller.  Each array's values must not depend on which: every call's
// arrays, all selected, against decoders that follow the same calls with
// one array selected each, and with no states kept.
TEST(KeptArrayStates, ArraysDecodedSideBySideGiveWhatEachGivesAlone) {
  const Sequence s = awc_test::wavingCloth(24, 20, 40);
  TempDir dir;
  const std::string path = writeFile(dir, s);
  for (uint64_t memory : {Decoder::kDefaultReferenceMemory, uint64_t(0)}) {
    Decoder all;
    all.open(path);
    all.setReferenceMemory(memory);
    std::vector<Decoder> alone(3);
    for (size_t k = 0; k < alone.size(); ++k) {
      alone[k].open(path);
      alone[k].setReferenceMemory(memory);
      std::vector<bool> only(3, false);
      only[k] = true;
      alone[k].setFieldSelection(only);
    }
    size_t n = 0;
    for (const Call& c : callsFor(all.numFrames())) {
      all.setFieldBudget(0, c.heightBudget);
      alone[0].setFieldBudget(0, c.heightBudget);
      const awc::DecodedFrame got = all.frame(c.frame);
      ASSERT_EQ(got.arrays.size(), 3u);
      for (size_t k = 0; k < alone.size(); ++k) {
        const awc::DecodedFrame want = alone[k].frame(c.frame);
        ASSERT_EQ(want.arrays.size(), 1u);
        EXPECT_TRUE(got.arrays[k] == want.arrays[0]) << "memory " << memory << ", call " << n << ": frame "
                                                     << c.frame << ", array " << k;
      }
      ++n;
    }
  }
}

// Where a state of every frame fits the arrays' memory (small arrays),
// playback keeps them too: a looped animation's second pass goes on from
// them and decodes no entry, and gives what a fresh decoder gives.  Where
// they do not all fit, playback keeps none (an LRU store smaller than the
// loop would be evicted before the loop came back) and decodes an entry
// per changed array and frame, as before.
TEST(KeptArrayStates, ALoopedPlaybackOfSmallArraysDecodesNothingAgain) {
  const Sequence s = awc_test::wavingCloth(24, 20, 40);
  TempDir dir;
  const std::string path = writeFile(dir, s);
  const int64_t F = int64_t(s.frames.size());
  for (bool roomy : {true, false}) {
    Decoder d;
    d.open(path);
    // Every state: Height 4 bytes a point, Area 8 a cell, Label 4 a cell.
    const uint64_t oneFrame = 4 * uint64_t(s.mesh.numPoints()) + 12 * uint64_t(s.mesh.cells.numCells());
    d.setReferenceMemory(roomy ? 3 * oneFrame * uint64_t(F) * 2 : oneFrame * 3);
    for (int64_t i = 0; i < F; ++i) d.frame(i);
    const int64_t afterFirst = d.fieldEntriesDecoded();
    for (int64_t i = 0; i < F; ++i) {
      const awc::DecodedFrame got = d.frame(i);
      Decoder alone;
      alone.open(path);
      const awc::DecodedFrame want = alone.frame(i);
      for (size_t j = 0; j < got.arrays.size(); ++j)
        EXPECT_TRUE(got.arrays[j] == want.arrays[j]) << (roomy ? "roomy" : "tight") << ", frame " << i << ", array " << j;
    }
    const int64_t again = d.fieldEntriesDecoded() - afterFirst;
    if (roomy)
      EXPECT_EQ(again, 0) << "a second pass in order decoded array entries again";
    else
      EXPECT_GE(again, F) << "a second pass with little memory decoded fewer entries than frames";
  }
}
