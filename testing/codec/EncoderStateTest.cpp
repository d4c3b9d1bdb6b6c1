// What the encoder is left as after an error.  A call refused for its input
// (a time that does not increase, an undeclared or misshapen array, a
// non-finite point) leaves the encoder as it was: the frames given after it
// write the bytes of a run that never had the refused one, with one block
// and with spatial blocks.  A frame that fails while it is coded (a target
// the coefficients cannot reach) leaves the encoder refusing every later
// call, naming the failure, and no file or temporary behind.
#include "ArrayFixtures.h"
#include "SequenceFixtures.h"

#include "awc/Encoder.h"
#include "awc/Error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace {

using awc_test::Sequence;
using awc_test::errorOf;

const std::vector<awc::FieldInfo> kFields = {
  {"Height", awc::Association::Point, awc::ValueType::Float32, 1, {}},
  {"Label", awc::Association::Cell, awc::ValueType::Int32, 1, {}}};

std::vector<awc::DataArray> arraysOf(const Sequence& s, size_t f) {
  std::vector<float> height;
  for (int64_t v = 0; v < s.mesh.numPoints(); ++v) height.push_back(float(s.frames[f][3 * size_t(v) + 2]));
  std::vector<int32_t> label;
  for (int64_t c = 0; c < s.mesh.cells.numCells(); ++c) label.push_back(int32_t(5 * c + int64_t(f)));
  return {awc_test::makeArray("Height", awc::Association::Point, awc::ValueType::Float32, 1, height),
          awc_test::makeArray("Label", awc::Association::Cell, awc::ValueType::Int32, 1, label)};
}

awc::EncoderOptions optionsFor(int blocks, bool target) {
  awc::EncoderOptions o;
  o.blocks = blocks;
  if (target) {  // groups of B-frames: frames wait for their anchor
    o.rateMode = awc::RateMode::RelativeRmse;
    o.targetError = 2e-4;
  }
  return o;
}

// Every kind of input addFrame refuses, given as frame `f` of s.
void offerBadFrames(awc::Encoder& e, const Sequence& s, size_t f) {
  const double t = s.times[f];
  const double before = f > 0 ? s.times[f - 1] : t;
  const std::vector<awc::DataArray> good = arraysOf(s, f);
  std::vector<std::string> why;
  if (f > 0) why.push_back(errorOf([&] { e.addFrame(before, s.frames[f].data(), good); }));
  why.push_back(errorOf([&] { e.addFrame(std::nan(""), s.frames[f].data(), good); }));
  std::vector<double> nan = s.frames[f];
  nan[3 * 7 + 1] = std::nan("");
  why.push_back(errorOf([&] { e.addFrame(t, nan.data(), good); }));
  std::vector<awc::DataArray> undeclared = good;
  undeclared.push_back(awc_test::makeArray("Nope", awc::Association::Point, awc::ValueType::Float32, 1,
                                           std::vector<float>(size_t(s.mesh.numPoints()), 1.0f)));
  why.push_back(errorOf([&] { e.addFrame(t, s.frames[f].data(), undeclared); }));
  std::vector<awc::DataArray> twice = good;
  twice.push_back(good[0]);
  why.push_back(errorOf([&] { e.addFrame(t, s.frames[f].data(), twice); }));
  std::vector<awc::DataArray> retyped = good;
  retyped[0] = awc_test::makeArray("Height", awc::Association::Point, awc::ValueType::Float64, 1,
                                   std::vector<double>(size_t(s.mesh.numPoints()), 1.0));
  why.push_back(errorOf([&] { e.addFrame(t, s.frames[f].data(), retyped); }));
  std::vector<awc::DataArray> shortOne = good;
  shortOne[1].tuples -= 1;
  shortOne[1].bytes.resize(shortOne[1].bytes.size() - 4);
  why.push_back(errorOf([&] { e.addFrame(t, s.frames[f].data(), shortOne); }));
  if (f == 0) why.push_back(errorOf([&] { e.addFrame(t, s.frames[f].data(), {good[0]}); }));
  for (const std::string& w : why) {
    EXPECT_NE(w.find("time step " + std::to_string(f)), std::string::npos) << w;
    EXPECT_EQ(w.find("earlier"), std::string::npos) << w;
  }
}

} // namespace

TEST(EncoderState, RefusedFramesLeaveTheEncoderAsItWas) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(16, 12, 5);
  for (const int blocks : {1, 3})
    for (const bool target : {false, true}) {
      SCOPED_TRACE(std::to_string(blocks) + " blocks, " + (target ? "RMSE target" : "fixed rate"));
      const awc::EncoderOptions o = optionsFor(blocks, target);
      const std::string clean = dir.file("clean.awc"), offered = dir.file("offered.awc");
      {
        awc::Encoder e;
        e.open(clean, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, kFields);
        for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data(), arraysOf(s, f));
        e.finish();
      }
      {
        awc::Encoder e;
        e.open(offered, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, kFields);
        for (size_t f = 0; f < s.frames.size(); ++f) {
          if (f == 0 || f == 2 || f == 4) offerBadFrames(e, s, f);
          e.addFrame(s.times[f], s.frames[f].data(), arraysOf(s, f));
        }
        e.finish();
      }
      const std::vector<uint8_t> a = awc_test::fileBytes(clean), b = awc_test::fileBytes(offered);
      ASSERT_FALSE(a.empty());
      EXPECT_TRUE(a == b) << a.size() << " against " << b.size() << " bytes";
    }
}

TEST(EncoderState, AFrameThatFailsWhileCodedStopsTheEncoderAndLeavesNoFile) {
  const Sequence s = awc_test::wavingCloth(16, 12, 12);
  for (const int blocks : {1, 3}) {
    SCOPED_TRACE(std::to_string(blocks) + " blocks");
    awc_test::TempDir dir;
    awc::EncoderOptions o;
    o.blocks = blocks;
    o.rateMode = awc::RateMode::RelativeRmse;
    o.targetError = 1e-13;  // below what 31-bit coefficients reach
    awc::Encoder e;
    e.open(dir.file("x.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, kFields);
    std::string failure;
    size_t f = 0;
    for (; f < s.frames.size() && failure.empty(); ++f)
      failure = errorOf([&] { e.addFrame(s.times[f], s.frames[f].data(), arraysOf(s, f)); });
    ASSERT_NE(failure.find("31-bit"), std::string::npos) << failure;
    const std::string step = "time step " + std::to_string(f - 1);
    EXPECT_NE(failure.find(step), std::string::npos) << failure;
    // Nothing more is taken: a later frame, a new segment, finish.
    const size_t next = std::min(f, s.frames.size() - 1);
    for (const std::string& later :
         {errorOf([&] { e.addFrame(s.times[next] + 1, s.frames[next].data(), arraysOf(s, next)); }),
          errorOf([&] { e.startSegment(s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells); }),
          errorOf([&] { e.finish(); })}) {
      EXPECT_NE(later.find("after an earlier error"), std::string::npos) << later;
      EXPECT_NE(later.find(step), std::string::npos) << later;
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir.path)) << "a file or temporary was left in " << dir.path;
  }
}

// A new segment's mesh refused (a cell naming a point that does not exist,
// points that coincide) leaves the run whole: the segment before it is
// closed, so a frame is refused until startSegment() takes a mesh, and the
// file is then the one written without the refused meshes.
TEST(EncoderState, ARefusedSegmentMeshKeepsTheRunWhole) {
  awc_test::TempDir dir;
  const awc_test::ChangingSequence s = awc_test::changingMesh();
  auto run = [&](const std::string& path, bool offerBad) {
    awc::Encoder e;
    e.open(path, s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells);
    for (size_t f = 0; f < s.frames.size(); ++f) {
      if (f > 0 && s.meshOf[f] != s.meshOf[f - 1]) {
        if (offerBad) {
          awc::PolygonCells bad = s.meshAt(f).cells;
          bad.connectivity[2] = s.pointsAt(f) + 5;
          EXPECT_NE(errorOf([&] { e.startSegment(s.frames[f].data(), s.pointsAt(f), bad); }).find("segment"),
                    std::string::npos);
          const std::string why = errorOf([&] { e.addFrame(s.times[f], s.frames[f].data()); });
          EXPECT_NE(why.find("call startSegment() again"), std::string::npos) << why;
          const std::vector<double> flat(3 * size_t(s.pointsAt(f)), 0.5);
          EXPECT_NE(errorOf([&] { e.startSegment(flat.data(), s.pointsAt(f), s.meshAt(f).cells); }).find("coincide"),
                    std::string::npos);
          // A parametric frame beyond what the index can store errors for
          // (the encoder fuzzer's 1e150: its file was refused on reading).
          std::vector<double> far = s.frames[f];
          far[4] = 1e150;
          EXPECT_NE(errorOf([&] { e.startSegment(far.data(), s.pointsAt(f), s.meshAt(f).cells); }).find("1e36"),
                    std::string::npos);
        }
        e.startSegment(s.frames[f].data(), s.pointsAt(f), s.meshAt(f).cells);
      }
      e.addFrame(s.times[f], s.frames[f].data());
    }
    e.finish();
    return awc_test::fileBytes(path);
  };
  const std::vector<uint8_t> clean = run(dir.file("clean.awc"), false);
  ASSERT_FALSE(clean.empty());
  EXPECT_TRUE(clean == run(dir.file("offered.awc"), true));
}

// A segment started and given no frame (its first one refused, say) cannot
// end the file: finish() refuses it by name and the encoder stays open, so
// a frame can still be added and the file finished.
TEST(EncoderState, FinishRefusesASegmentWithoutFrames) {
  awc_test::TempDir dir;
  const awc_test::ChangingSequence s = awc_test::changingMesh();
  awc::Encoder e;
  e.open(dir.file("x.awc"), s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells);
  e.addFrame(s.times[0], s.frames[0].data());
  e.startSegment(s.frames[5].data(), s.pointsAt(5), s.meshAt(5).cells);
  const std::string why = errorOf([&] { e.finish(); });
  EXPECT_NE(why.find("segment 1 (from time step 1) has no frame"), std::string::npos) << why;
  e.addFrame(s.times[5], s.frames[5].data());
  const awc::EncoderStats st = e.finish();
  EXPECT_EQ(st.frames.size(), 2u);
  EXPECT_EQ(st.segments.size(), 2u);
}

// open() refuses a parametric frame a frame would be refused for, so no
// later frame is coded against it (the encoder fuzzer opened on 1e150 and
// then added sane frames: the file's errors were infinite and its reader
// refused it).
TEST(EncoderState, OpenRefusesAParametricFrameBeyondTheStorableRange) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(12, 10, 2);
  std::vector<double> far = s.frames[0];
  far[1] = -1e150;
  awc::Encoder e;
  const std::string why = errorOf([&] { e.open(dir.file("far.awc"), far.data(), s.mesh.numPoints(), s.mesh.cells); });
  EXPECT_NE(why.find("first frame: vertex 0"), std::string::npos) << why;
  EXPECT_NE(why.find("1e36"), std::string::npos) << why;
  EXPECT_FALSE(std::filesystem::exists(dir.file("far.awc")));
}
