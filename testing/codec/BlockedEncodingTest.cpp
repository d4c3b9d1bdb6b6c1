// A blocked file encoded as several processes do it (awc/BlockedEncoding.h):
// the file's side and the blocks' stream encoders talking only through
// messages copied as bytes, each block's stream written where another
// process would write it and carried back, give the bytes of the
// one-process Encoder; damaged or misrouted messages and a missing stream
// are refused by name, with no file left.
#include "ArrayFixtures.h"
#include "SequenceFixtures.h"

#include "awc/BlockedEncoding.h"
#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>

namespace {

using awc_test::Sequence;

awc::EncoderOptions options() {
  awc::EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.targetError = 3e-4;
  o.arrayCodings = {{"Height", awc::Association::Point, true, {awc::FieldMode::RelativeRmse, 1e-3}}};
  return o;
}

const std::vector<awc::FieldInfo> kFields = {
  {"Height", awc::Association::Point, awc::ValueType::Float32, 1, {}},
  {"Label", awc::Association::Cell, awc::ValueType::Int32, 1, {}},
  {"Speed", awc::Association::Cell, awc::ValueType::Float64, 1, {}}};

std::vector<awc::DataArray> arraysOf(const Sequence& s, size_t f) {
  std::vector<float> height;
  for (int64_t v = 0; v < s.mesh.numPoints(); ++v) height.push_back(float(s.frames[f][3 * size_t(v) + 2]));
  std::vector<int32_t> label;
  std::vector<double> speed;
  for (int64_t c = 0; c < s.mesh.cells.numCells(); ++c) {
    label.push_back(int32_t(3 * c + int64_t(f)));
    speed.push_back(std::sin(0.01 * double(c) + 0.3 * double(f)));
  }
  return {awc_test::makeArray("Height", awc::Association::Point, awc::ValueType::Float32, 1, height),
          awc_test::makeArray("Label", awc::Association::Cell, awc::ValueType::Int32, 1, label),
          awc_test::makeArray("Speed", awc::Association::Cell, awc::ValueType::Float64, 1, speed)};
}

TEST(BlockedEncoding, AcrossProcessesGivesTheOneProcessBytes) {
  const Sequence s = awc_test::wavingCloth(36, 28, 6);
  awc_test::TempDir dir;
  const int K = 3;
  awc::EncoderOptions o = options();
  o.blocks = K;
  const std::string serial = dir.file("serial.awc");
  {
    awc::Encoder e;
    e.open(serial, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, kFields);
    for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data(), arraysOf(s, f));
    e.finish();
  }

  const std::string target = dir.file("split.awc");
  awc::BlockedFileEncoder file(target, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, options(), kFields, K);
  ASSERT_EQ(file.numBlocks(), K);
  // "Other processes": the blocks opened and fed last to first, each from a
  // copy of its message, writing where that process would (another target).
  std::vector<std::unique_ptr<awc::BlockStreamEncoder>> remote(K);
  std::vector<std::string> remotePaths;
  for (int b = K - 1; b >= 0; --b) {
    const std::vector<uint8_t> opening = file.openingMessage(b);
    remotePaths.insert(remotePaths.begin(), dir.file("elsewhere.awc") + ".block" + std::to_string(b));
    remote[size_t(b)].reset(new awc::BlockStreamEncoder(remotePaths.front(), std::vector<uint8_t>(opening)));
    EXPECT_EQ(remote[size_t(b)]->block(), b);
  }
  EXPECT_THROW(file.openingMessage(0), awc::Error);  // handed out once
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const std::vector<awc::DataArray> arrays = arraysOf(s, f);
    file.addFrame(s.times[f], s.frames[f].data(), arrays);
    for (int b = K - 1; b >= 0; --b) remote[size_t(b)]->addFrame(file.frameMessage(b, s.times[f], s.frames[f].data(), arrays));
  }
  std::vector<std::vector<uint8_t>> figures(K);
  for (int b = 0; b < K; ++b) {
    figures[size_t(b)] = remote[size_t(b)]->finish();
    awc_test::writeFileBytes(file.streamPath(b), awc_test::fileBytes(remotePaths[size_t(b)]));  // carried back
  }
  EXPECT_FALSE(std::filesystem::exists(target)) << "the file appeared before finish()";
  const awc::EncoderStats& stats = file.finish(figures);
  EXPECT_EQ(awc_test::fileBytes(target), awc_test::fileBytes(serial)) << "the split encoding wrote other bytes than awc::Encoder";
  EXPECT_EQ(stats.fileBytes, std::filesystem::file_size(target));
  EXPECT_EQ(stats.frames.size(), s.frames.size());
  for (int b = 0; b < K; ++b) EXPECT_FALSE(std::filesystem::exists(file.streamPath(b))) << "stream " << b << " left behind";
  awc::Decoder d;
  d.open(target);
  EXPECT_EQ(d.numBlocks(), K);
}

// One frame, no arrays: the least a blocked file holds (the blocks'
// figures are then at their smallest, and were refused once as too short).
TEST(BlockedEncoding, OneFrameWithoutArrays) {
  const Sequence s = awc_test::wavingCloth(20, 16, 1);
  awc_test::TempDir dir;
  awc::EncoderOptions o;
  o.blocks = 2;
  awc::Encoder e;
  e.open(dir.file("one.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
  e.addFrame(s.times[0], s.frames[0].data());
  EXPECT_EQ(e.finish().frames.size(), 1u);
  awc::Decoder d;
  d.open(dir.file("one.awc"));
  EXPECT_EQ(d.numBlocks(), 2);
  EXPECT_EQ(d.frame(0).positions.size(), s.frames[0].size());
}

// Format 10 orders a block's points as its own cells' first, then its
// halo's: the cells coder's "lowest unused point" then follows the own
// cells.  With the halo points among them the blocks' cells cost 2.8x the
// whole mesh's here (3x at a million vertices), now 1.5x (1.0x there; a
// small grid's halos and seams are a larger share).
TEST(BlockedEncoding, BlocksCellsCostAboutTheWholeMeshs) {
  const Sequence s = awc_test::wavingCloth(96, 64, 1);
  awc_test::TempDir dir;
  uint64_t cellBytes[2] = {0, 0};
  for (int blocks : {1, 2}) {
    awc::EncoderOptions o;
    o.blocks = blocks;
    awc::Encoder e;
    e.open(dir.file("c.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
    e.addFrame(s.times[0], s.frames[0].data());
    const awc::EncoderStats st = e.finish();
    cellBytes[blocks - 1] = st.connectivityBytes;
    // What `awc info` reads from the file: the parts the encoder counted,
    // summed over the blocks' streams.
    awc::Decoder d;
    d.open(dir.file("c.awc"));
    const awc::SegmentInfo g = d.segment(0);
    EXPECT_EQ(g.connectivityBytes, st.connectivityBytes) << blocks;
    EXPECT_EQ(g.parametricGeometryBytes, st.parametricGeometryBytes) << blocks;
    EXPECT_EQ(g.hierarchyBytes, st.hierarchyBytes) << blocks;
    EXPECT_EQ(g.staticBytes, st.staticBytes) << blocks;
  }
  EXPECT_LT(double(cellBytes[1]), 2.0 * double(cellBytes[0]))
    << "two blocks' cells " << cellBytes[1] << " bytes, the whole mesh's " << cellBytes[0];
}

TEST(BlockedEncoding, BadMessagesAndMissingStreamsAreRefusedByName) {
  const Sequence s = awc_test::wavingCloth(20, 16, 2);
  awc_test::TempDir dir;
  const std::string target = dir.file("bad.awc");
  awc::BlockedFileEncoder file(target, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, options(), kFields, 2);
  std::vector<uint8_t> opening0 = file.openingMessage(0);
  const std::vector<uint8_t> opening1 = file.openingMessage(1);
  auto refused = [&](const std::vector<uint8_t>& m, const std::string& needle) {
    try {
      awc::BlockStreamEncoder e(dir.file("x.awc"), m);
      ADD_FAILURE() << "a damaged opening was taken (" << needle << ")";
    } catch (const awc::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused(std::vector<uint8_t>(opening0.begin(), opening0.begin() + long(opening0.size() / 2)), "spatial block message");
  std::vector<uint8_t> other = opening0;
  other[4] ^= 1;  // another format's build
  refused(other, "another build");
  refused({}, "spatial block message");

  awc::BlockStreamEncoder zero(dir.file("zero.awc"), opening0), one(dir.file("one.awc"), opening1);
  file.addFrame(s.times[0], s.frames[0].data(), arraysOf(s, 0));
  const std::vector<uint8_t> m1 = file.frameMessage(1, s.times[0], s.frames[0].data(), arraysOf(s, 0));
  try {
    zero.addFrame(m1);
    ADD_FAILURE() << "block 0 took block 1's frame";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("a frame of block 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(zero.addFrame(std::vector<uint8_t>(m1.begin(), m1.end() - 3)), awc::Error);
  zero.addFrame(file.frameMessage(0, s.times[0], s.frames[0].data(), arraysOf(s, 0)));
  one.addFrame(m1);
  const std::vector<std::vector<uint8_t>> figures = {zero.finish(), one.finish()};
  try {
    file.finish({figures[0], figures[0]});
    ADD_FAILURE() << "finish() took block 0's figures twice";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("twice"), std::string::npos) << e.what();
  }
  // Block 1's stream never arrived where the file looks for it.
  awc_test::writeFileBytes(file.streamPath(0), awc_test::fileBytes(dir.file("zero.awc")));
  try {
    file.finish(figures);
    ADD_FAILURE() << "finish() without block 1's stream";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("spatial block 1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(target)) << "a failed finish left a file";
}

} // namespace
