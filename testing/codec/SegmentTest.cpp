// Files whose mesh changes: one segment per stretch of frames on one mesh,
// each with its own static part, decoded across transparently.
#include "ArrayFixtures.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"
#include "awc/Metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <utility>

using awc::Association;
using awc::Budget;
using awc::DataArray;
using awc::Decoder;
using awc::Encoder;
using awc::EncoderOptions;
using awc::ValueType;
using awc_test::ChangingSequence;
using awc_test::TempDir;
using awc_test::errorOf;
using awc_test::makeArray;

namespace {

// Per frame: a float point array (a height), an integer point flag and a
// float cell array, all sized to the frame's mesh.
std::vector<std::vector<DataArray>> arraysOf(const ChangingSequence& s) {
  std::vector<std::vector<DataArray>> out;
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const size_t V = size_t(s.pointsAt(f)), C = size_t(s.meshAt(f).cells.numCells());
    std::vector<float> height(V), area(C);
    std::vector<int32_t> id(V);
    for (size_t v = 0; v < V; ++v) {
      height[v] = float(s.frames[f][3 * v + 2]);
      id[v] = int32_t(v * 7 % 13) + int32_t(f);
    }
    for (size_t c = 0; c < C; ++c) area[c] = float(std::sin(0.1 * double(c + f)));
    out.push_back({makeArray("Height", Association::Point, ValueType::Float32, 1, height),
                   makeArray("Id", Association::Point, ValueType::Int32, 1, id),
                   makeArray("Area", Association::Cell, ValueType::Float32, 1, area)});
  }
  return out;
}

awc::EncoderStats encode(const ChangingSequence& s, const std::string& path, const EncoderOptions& o,
                         bool withArrays = false) {
  const auto arrays = withArrays ? arraysOf(s) : std::vector<std::vector<DataArray>>{};
  std::vector<awc::FieldInfo> fields;
  if (withArrays)
    for (const DataArray& a : arrays[0]) fields.push_back(awc::fieldInfoOf(a));
  Encoder e;
  e.open(path, s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells, o, fields);
  for (size_t f = 0; f < s.frames.size(); ++f) {
    if (f > 0 && s.meshOf[f] != s.meshOf[f - 1]) e.startSegment(s.frames[f].data(), s.pointsAt(f), s.meshAt(f).cells);
    e.addFrame(s.times[f], s.frames[f].data(), withArrays ? arrays[f] : std::vector<DataArray>{});
  }
  return e.finish();
}

EncoderOptions pFrames(double bpv) {
  EncoderOptions o;
  o.bitsPerVertex = bpv;
  o.keyframeInterval = 4;  // I-frames inside segments too
  return o;
}

} // namespace

TEST(Segment, EachFrameComesBackOnItsOwnMeshWithinTheReportedError) {
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  const awc::EncoderStats st = encode(s, dir.file("x.awc"), pFrames(10));
  ASSERT_EQ(st.segments.size(), 3u);
  EXPECT_EQ(st.segments[1].firstFrame, 5);
  EXPECT_EQ(st.segments[2].numPoints, s.meshes[2].numPoints());
  uint64_t staticSum = 0;
  for (const auto& g : st.segments) staticSum += g.staticBytes;
  EXPECT_EQ(st.staticBytes, staticSum);

  Decoder d;
  d.open(dir.file("x.awc"));
  ASSERT_EQ(d.numFrames(), int64_t(s.frames.size()));
  ASSERT_EQ(d.numSegments(), 3);
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const int64_t i = int64_t(f);
    const awc_test::PolyMesh& mesh = s.meshAt(f);
    EXPECT_EQ(d.segmentOf(i), s.meshOf[f]);
    ASSERT_EQ(d.numPoints(i), mesh.numPoints()) << "frame " << f;
    EXPECT_EQ(d.numCells(i), mesh.cells.numCells());
    // The cells exactly as given, in the user's order.
    EXPECT_EQ(d.cells(i).offsets, mesh.cells.offsets) << "frame " << f;
    EXPECT_EQ(d.cells(i).connectivity, mesh.cells.connectivity) << "frame " << f;
    if (f == 5 || f == 10) EXPECT_EQ(d.frameType(i), 'I') << "a segment starts with an I-frame";
    const awc::DecodedFrame fr = d.frame(i, Budget{});
    EXPECT_EQ(fr.segment, s.meshOf[f]);
    ASSERT_EQ(fr.positions.size(), 3 * size_t(mesh.numPoints()));
    const awc::FrameError e = awc::frameError(s.frames[f].data(), fr.positions.data(), mesh.numPoints());
    // The bounds are relative to the file's first frame's diagonal in every
    // segment; they hold (stored rounded up) and the stored frame is close.
    EXPECT_LE(e.rmse / d.diagonal(), fr.rmseBound * (1 + 1e-6)) << "frame " << f;
    EXPECT_LE(e.maxError / d.diagonal(), fr.maxErrorBound * (1 + 1e-6)) << "frame " << f;
    EXPECT_LT(e.rmse / d.diagonal(), 2e-3) << "frame " << f;
    EXPECT_FALSE(fr.drift);
  }
  const awc::SegmentInfo g1 = d.segment(1);
  EXPECT_EQ(g1.firstFrame, 5);
  EXPECT_EQ(g1.numFrames, 5);
  EXPECT_EQ(g1.staticBytes, st.segments[1].staticBytes);
}

// Each segment's start-up reports its progress: from 0 to 1 in order, once
// per segment loaded, on the thread that asked only, and the frames are
// what a decoder without reports gives.
TEST(Segment, EachSegmentsStartUpReportsItsProgressInOrder) {
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  encode(s, dir.file("x.awc"), pFrames(6), true);
  Decoder plain;
  plain.open(dir.file("x.awc"));
  std::vector<std::pair<double, std::string>> reports;
  Decoder d;
  d.setProgressReport([&](double f, const char* stage) { reports.emplace_back(f, stage); });
  d.open(dir.file("x.awc"));
  int64_t segments = 0;
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const size_t before = reports.size();
    EXPECT_EQ(d.frame(i).positions, plain.frame(i).positions) << "frame " << i;
    const bool starts = i == 0 || s.meshOf[size_t(i)] != s.meshOf[size_t(i) - 1];
    segments += starts;
    if (!starts) {
      EXPECT_EQ(reports.size(), before) << "frame " << i << " reported a start-up it did not have";
      continue;
    }
    ASSERT_GE(reports.size(), before + 4) << "frame " << i << ": too few stages";
    EXPECT_EQ(reports[before].first, 0.0) << "frame " << i;
    EXPECT_EQ(reports.back().first, 1.0) << "frame " << i;
    for (size_t k = before + 1; k < reports.size(); ++k) {
      EXPECT_GE(reports[k].first, reports[k - 1].first) << reports[k].second;
      EXPECT_FALSE(reports[k].second.empty());
    }
  }
  EXPECT_GE(segments, 3);
  // Set on another thread: the decoder's thread gets none (a GUI's
  // callback must not run on a worker).
  reports.clear();
  Decoder other;
  std::thread([&] { other.setProgressReport([&](double f, const char* stage) { reports.emplace_back(f, stage); }); })
    .join();
  other.open(dir.file("x.awc"));
  other.frame(0);
  EXPECT_TRUE(reports.empty());
}

TEST(Segment, RandomAccessAcrossSegmentsEqualsPlayback) {
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  encode(s, dir.file("x.awc"), pFrames(6), true);
  for (const Budget b : {Budget{}, Budget{Budget::BitsPerVertex, 3.0}, Budget{Budget::RelativeRmse, 2e-3}}) {
    Decoder play;
    play.open(dir.file("x.awc"));
    std::vector<awc::DecodedFrame> ref;
    for (int64_t i = 0; i < play.numFrames(); ++i) ref.push_back(play.frame(i, b));
    // Back and forth across both mesh changes, and far jumps.
    std::vector<int64_t> order = {13, 4, 5, 9, 10, 4, 6, 12, 0, 11, 5, 3};
    std::mt19937 rng(5);
    for (int k = 0; k < 20; ++k) order.push_back(int64_t(rng() % 14));
    Decoder jump;
    jump.open(dir.file("x.awc"));
    for (int64_t i : order) {
      const awc::DecodedFrame fr = jump.frame(i, b);
      ASSERT_EQ(fr.positions, ref[size_t(i)].positions) << "frame " << i << " budget " << int(b.kind);
      ASSERT_EQ(fr.arrays.size(), ref[size_t(i)].arrays.size());
      for (size_t k = 0; k < fr.arrays.size(); ++k) EXPECT_EQ(fr.arrays[k].bytes, ref[size_t(i)].arrays[k].bytes);
      EXPECT_EQ(fr.drift, ref[size_t(i)].drift);
    }
  }
}

TEST(Segment, ArraysFollowTheirSegmentsMeshWithinTheirBounds) {
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  const auto arrays = arraysOf(s);
  encode(s, dir.file("x.awc"), pFrames(8), true);
  Decoder d;
  d.open(dir.file("x.awc"));
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const awc::DecodedFrame fr = d.frame(i);
    ASSERT_EQ(fr.arrays.size(), 3u);
    const auto& given = arrays[size_t(i)];
    EXPECT_EQ(fr.arrays[0].tuples, d.numPoints(i));
    EXPECT_EQ(fr.arrays[2].tuples, d.numCells(i));
    EXPECT_EQ(fr.arrays[1].bytes, given[1].bytes) << "integer arrays are exact, frame " << i;
    for (size_t k : {size_t(0), size_t(2)}) {
      const auto a = awc_test::asDoubles(given[k]), b = awc_test::asDoubles(fr.arrays[k]);
      ASSERT_EQ(a.size(), b.size());
      double worst = 0;
      for (size_t j = 0; j < a.size(); ++j) worst = std::max(worst, std::fabs(a[j] - b[j]));
      EXPECT_LE(worst, fr.fieldReports[k].maxErrorBound * (1 + 1e-6) + 1e-12) << given[k].name << " frame " << i;
    }
  }
}

TEST(Segment, ErrorTargetsKeepTheFirstFramesDiagonalAcrossSegments) {
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = 5e-4;
  encode(s, dir.file("x.awc"), o);
  Decoder d;
  d.open(dir.file("x.awc"));
  EXPECT_NE(d.diagonal(0), d.diagonal(5)) << "the fixture's segments must differ in size for this test";
  EXPECT_EQ(d.diagonal(), d.diagonal(0));
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const awc::DecodedFrame fr = d.frame(i);
    const auto e = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), d.numPoints(i));
    // One unit for the whole run: a target means the same after a change.
    EXPECT_LE(e.rmse / d.diagonal(), 5e-4 * (1 + 1e-6)) << "frame " << i;
    // A segment's first frame is M_par rounded (format 11: its details
    // predict it), so a few bytes put it below any coarser target.
    if (fr.bitsPerVertex > 0.5)
      EXPECT_GT(e.rmse / d.diagonal(), 5e-4 * 0.3) << "frame " << i << ": far below the target (a wrong unit?) at "
                                                   << fr.bitsPerVertex << " bits per vertex";
  }
}

TEST(Segment, ASegmentCostsItsStaticPartAndAnIFrame) {
  // The same frames as one mesh would be (all on the finest mesh) and with
  // segments: the difference is what the docs say a segment costs.
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  const awc::EncoderStats st = encode(s, dir.file("x.awc"), pFrames(6));
  EXPECT_GT(st.segments[1].staticBytes, 0u);
  EXPECT_EQ(st.frames[5].type, 'I');
  EXPECT_EQ(st.frames[10].type, 'I');
  // Keyframes count from each segment's start: frames 5 + 4 and 10 + 4 (past the end).
  EXPECT_EQ(st.frames[9].type, 'I');
  EXPECT_NE(st.frames[8].type, 'I');
  EXPECT_NE(st.frames[11].type, 'I');
}

TEST(Segment, BadSegmentsGiveNamedErrors) {
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  {
    Encoder e;
    e.open(dir.file("a.awc"), s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells);
    const std::string m = errorOf([&] { e.startSegment(s.frames[5].data(), s.pointsAt(5), s.meshAt(5).cells); });
    EXPECT_NE(m.find("has no frame yet"), std::string::npos) << m;
    e.addFrame(0, s.frames[0].data());
    // A broken mesh for the new segment is named as that segment's.
    awc::PolygonCells bad = s.meshAt(5).cells;
    bad.connectivity[3] = 1 << 30;
    const std::string m2 = errorOf([&] { e.startSegment(s.frames[5].data(), s.pointsAt(5), bad); });
    EXPECT_NE(m2.find("segment 1 (from time step 1)"), std::string::npos) << m2;
    // Coincident points for the new segment's parametric frame.
    std::vector<double> flat(3 * size_t(s.pointsAt(5)), 1.0);
    const std::string m3 = errorOf([&] { e.startSegment(flat.data(), s.pointsAt(5), s.meshAt(5).cells); });
    EXPECT_NE(m3.find("segment 1 (from time step 1): all"), std::string::npos) << m3;
    EXPECT_NE(m3.find("coincide"), std::string::npos) << m3;
  }
  {
    // Every declared array must be in a segment's first frame (its counts
    // changed, nothing can be kept).
    const auto arrays = arraysOf(s);
    std::vector<awc::FieldInfo> fields;
    for (const DataArray& a : arrays[0]) fields.push_back(awc::fieldInfoOf(a));
    Encoder e;
    e.open(dir.file("b.awc"), s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells, {}, fields);
    e.addFrame(0, s.frames[0].data(), arrays[0]);
    e.startSegment(s.frames[5].data(), s.pointsAt(5), s.meshAt(5).cells);
    const std::string m = errorOf([&] { e.addFrame(1, s.frames[5].data(), {arrays[5][0]}); });
    EXPECT_NE(m.find("missing from the first frame of a segment"), std::string::npos) << m;
    // An array sized for the old mesh is refused with its count.
    const std::string m2 = errorOf([&] { e.addFrame(1, s.frames[5].data(), arrays[0]); });
    EXPECT_FALSE(m2.empty());
  }
}

TEST(Segment, SameInputGivesTheSameBytes) {
  TempDir dir;
  const ChangingSequence s = awc_test::changingMesh();
  encode(s, dir.file("a.awc"), pFrames(5), true);
  encode(s, dir.file("b.awc"), pFrames(5), true);
  std::ifstream a(dir.file("a.awc"), std::ios::binary), b(dir.file("b.awc"), std::ios::binary);
  const std::string x((std::istreambuf_iterator<char>(a)), {}), y((std::istreambuf_iterator<char>(b)), {});
  EXPECT_FALSE(x.empty());
  EXPECT_EQ(x, y);
}

TEST(Segment, ATearIsCodedOnThePreviousParametricFrame) {
  // A slit that grows: the new segments keep the old vertices and add
  // twins, so they take the previous segment's parametric frame and store
  // no coded geometry; a remeshed or grown surface codes its own.
  TempDir dir;
  const ChangingSequence tear = awc_test::tearingCloth();
  const awc::EncoderStats st = encode(tear, dir.file("tear.awc"), pFrames(8), true);
  ASSERT_EQ(st.segments.size(), 3u);
  EXPECT_FALSE(st.segments[0].inheritedParametricFrame);
  EXPECT_TRUE(st.segments[1].inheritedParametricFrame);
  EXPECT_TRUE(st.segments[2].inheritedParametricFrame);
  // The frame costs the twins' coordinates; the cells the few that changed.
  const int64_t twins = st.segments[2].numPoints - st.segments[1].numPoints;
  EXPECT_LE(st.segments[2].parametricGeometryBytes, uint64_t(12 * twins + 4));
  EXPECT_TRUE(st.segments[1].editedCells);
  EXPECT_TRUE(st.segments[2].editedCells);
  // The edit: the cells the longer slit changed (their indices and the
  // cells, a few bytes each), not the whole mesh again.
  int64_t changed = 0;
  const awc::PolygonCells& before = tear.meshes[1].cells;
  const awc::PolygonCells& after = tear.meshes[2].cells;
  for (int64_t c = 0; c < after.numCells(); ++c)
    changed += c >= before.numCells() ||
               !std::equal(after.connectivity.begin() + after.offsets[size_t(c)],
                           after.connectivity.begin() + after.offsets[size_t(c) + 1],
                           before.connectivity.begin() + before.offsets[size_t(c)]);
  EXPECT_LT(st.segments[2].connectivityBytes, uint64_t(8 * changed + 16));
  EXPECT_LT(st.segments[2].connectivityBytes, st.segments[0].connectivityBytes / 2);
  EXPECT_LT(st.segments[2].staticBytes, st.segments[0].staticBytes / 2)
      << "an edited, inherited segment costs little more than its hierarchy";

  // Decoded on its own mesh within the bounds; random access (which
  // rebuilds the inherited frames from the file) equals playback.
  Decoder play;
  play.open(dir.file("tear.awc"));
  // The parts of each static part as the file gives them (`awc info`):
  // those the encoder counted, coded and edited cells, coded and inherited
  // frames alike, within the section.
  for (size_t k = 0; k < st.segments.size(); ++k) {
    const awc::SegmentInfo g = play.segment(int64_t(k));
    EXPECT_EQ(g.connectivityBytes, st.segments[k].connectivityBytes) << k;
    EXPECT_EQ(g.parametricGeometryBytes, st.segments[k].parametricGeometryBytes) << k;
    EXPECT_EQ(g.hierarchyBytes, st.segments[k].hierarchyBytes) << k;
    EXPECT_LT(g.connectivityBytes + g.parametricGeometryBytes + g.hierarchyBytes, g.staticBytes) << k;
  }
  std::vector<awc::DecodedFrame> ref;
  for (int64_t i = 0; i < play.numFrames(); ++i) {
    ref.push_back(play.frame(i));
    const auto& mesh = tear.meshAt(size_t(i));
    ASSERT_EQ(play.cells(i).connectivity, mesh.cells.connectivity);
    const auto e = awc::frameError(tear.frames[size_t(i)].data(), ref.back().positions.data(), mesh.numPoints());
    EXPECT_LE(e.maxError / play.diagonal(), ref.back().maxErrorBound * (1 + 1e-6)) << "frame " << i;
    EXPECT_LT(e.rmse / play.diagonal(), 2e-3) << "frame " << i;
  }
  for (int64_t i : {11, 9, 8, 5, 4, 11, 0, 7}) {
    Decoder jump;  // a fresh decoder each time: no segment held
    jump.open(dir.file("tear.awc"));
    EXPECT_EQ(jump.frame(i).positions, ref[size_t(i)].positions) << "frame " << i;
  }

  const ChangingSequence other = awc_test::changingMesh();
  const awc::EncoderStats so = encode(other, dir.file("other.awc"), pFrames(8));
  EXPECT_FALSE(so.segments[1].inheritedParametricFrame) << "a new body has no old surface to inherit";
  EXPECT_FALSE(so.segments[2].inheritedParametricFrame) << "a remeshed surface is not a continuation";
}

// The reader keeps its own copy of the cells and releases the decoder's
// (Decoder::releaseCells): every frame must decode as before, a segment
// whose cells are an edit of the released ones must load, and cells()
// must give the segment's cells again, in playback and in random access.
TEST(Segment, ReleasedCellsDecodeAgainAndFramesDoNotChange) {
  TempDir dir;
  for (const ChangingSequence& s : {awc_test::changingMesh(), awc_test::tearingCloth()}) {
    const std::string path = dir.file("released.awc");
    encode(s, path, pFrames(6), true);
    Decoder ref;
    ref.open(path);
    std::vector<awc::DecodedFrame> frames;
    std::vector<awc::PolygonCells> cells;
    for (int64_t i = 0; i < ref.numFrames(); ++i) {
      frames.push_back(ref.frame(i));
      cells.push_back(ref.cells(i));
    }
    std::vector<int64_t> order;
    for (int64_t i = 0; i < ref.numFrames(); ++i) order.push_back(i);
    std::mt19937 rng(11);
    for (int k = 0; k < 24; ++k) order.push_back(int64_t(rng() % uint32_t(ref.numFrames())));
    Decoder d;
    d.open(path);
    for (size_t k = 0; k < order.size(); ++k) {
      const int64_t i = order[k];
      if (k % 3 == 0) {
        const awc::PolygonCells& c = d.cells(i);
        ASSERT_EQ(c.offsets, cells[size_t(i)].offsets) << "frame " << i;
        ASSERT_EQ(c.connectivity, cells[size_t(i)].connectivity) << "frame " << i;
      }
      d.releaseCells();
      const awc::DecodedFrame f = d.frame(i);
      ASSERT_EQ(f.positions, frames[size_t(i)].positions) << "frame " << i;
      ASSERT_EQ(f.arrays.size(), frames[size_t(i)].arrays.size());
      for (size_t a = 0; a < f.arrays.size(); ++a) EXPECT_EQ(f.arrays[a].bytes, frames[size_t(i)].arrays[a].bytes);
      d.releaseCells();
      EXPECT_EQ(d.cells(i).connectivity, cells[size_t(i)].connectivity) << "frame " << i;
    }
  }
}
