// Truncated, corrupted and foreign files give an awc::Error that names the
// problem; never a crash, a hang or an unbounded allocation.
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"
#include "container/AwcFile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace {

// segmented: a small tearing cloth (three segments: the second and third
// with edited cells and an inherited parametric frame), so the segment
// table and every kind of STAT are in the file.
std::vector<uint8_t> smallFile(const awc_test::TempDir& dir, bool segmented = false) {
  awc_test::ChangingSequence s;
  if (segmented) {
    s = awc_test::tearingCloth(8, 7, 2);
  } else {
    const auto q = awc_test::wavingCloth(8, 7, 3);
    s.meshes = {q.mesh};
    s.meshOf.assign(q.frames.size(), 0);
    s.frames = q.frames;
    s.times = q.times;
  }
  awc::Encoder e;
  awc::EncoderOptions o;
  o.bitsPerVertex = 3;
  const std::string path = dir.file("good.awc");
  // One array of each coding: wavelet (point), quantized (cell), lossless.
  auto fieldsFor = [](int64_t V, int64_t C) {
    return std::vector<awc::DataArray>{{"p", awc::Association::Point, awc::ValueType::Float32, 1, V, {}},
                                       {"c", awc::Association::Cell, awc::ValueType::Float64, 1, C, {}},
                                       {"n", awc::Association::Point, awc::ValueType::Int16, 1, V, {}}};
  };
  std::vector<awc::DataArray> a = fieldsFor(s.pointsAt(0), s.meshAt(0).cells.numCells());
  e.open(path, s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells, o,
         {awc::fieldInfoOf(a[0]), awc::fieldInfoOf(a[1]), awc::fieldInfoOf(a[2])});
  for (size_t f = 0; f < s.frames.size(); ++f) {
    const std::vector<double>& X = s.frames[f];
    if (f > 0 && s.meshOf[f] != s.meshOf[f - 1]) {
      e.startSegment(X.data(), s.pointsAt(f), s.meshAt(f).cells);
      a = fieldsFor(s.pointsAt(f), s.meshAt(f).cells.numCells());
    }
    const size_t nv0 = size_t(s.pointsAt(f)), nc0 = size_t(s.meshAt(f).cells.numCells());
    std::vector<float> pv(nv0);
    std::vector<double> cv(nc0);
    std::vector<int16_t> nv(nv0);
    for (size_t k = 0; k < pv.size(); ++k) pv[k] = float(X[3 * k + 2]), nv[k] = int16_t(k * f);
    for (size_t k = 0; k < cv.size(); ++k) cv[k] = std::cos(0.2 * double(k * (f + 1)));
    a[0].bytes.assign(reinterpret_cast<uint8_t*>(pv.data()), reinterpret_cast<uint8_t*>(pv.data() + pv.size()));
    a[1].bytes.assign(reinterpret_cast<uint8_t*>(cv.data()), reinterpret_cast<uint8_t*>(cv.data() + cv.size()));
    a[2].bytes.assign(reinterpret_cast<uint8_t*>(nv.data()), reinterpret_cast<uint8_t*>(nv.data() + nv.size()));
    e.addFrame(s.times[f], X.data(), a);
  }
  const awc::EncoderStats& st = e.finish();
  if (segmented && !(st.segments.size() == 3 && st.segments[2].editedCells && st.segments[2].inheritedParametricFrame))
    throw std::runtime_error("the segmented fixture no longer has edited cells and an inherited frame");
  return awc_test::fileBytes(path);
}

// Opens and decodes everything; returns the error message ("" if none).
std::string openAndDecode(const std::string& path) {
  try {
    awc::Decoder d;
    d.open(path);
    for (int64_t i = 0; i < d.numFrames(); ++i) {
      const auto fr = d.frame(i);
      for (double x : fr.positions)
        if (!std::isfinite(x)) return "NON-FINITE OUTPUT";
      if (fr.arrays.size() != 3) return "ARRAYS MISSING";
    }
  } catch (const awc::Error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(BadFile, EveryTruncationIsRefused) {
  for (const bool segmented : {false, true}) {
  awc_test::TempDir dir;
  const auto good = smallFile(dir, segmented);
  ASSERT_EQ(openAndDecode(dir.file("good.awc")), "");
  const std::string path = dir.file("cut.awc");
  for (size_t n = 0; n < good.size(); n += 1 + n / 64) {
    awc_test::writeFileBytes(path, std::vector<uint8_t>(good.begin(), good.begin() + long(n)));
    const std::string m = openAndDecode(path);
    EXPECT_NE(m, "") << "a " << n << "-byte prefix was accepted";
    EXPECT_NE(m.find(path), std::string::npos) << m;
  }
  }
}

TEST(BadFile, EveryCorruptedByteIsDetectedAndNamed) {
  for (const bool segmented : {false, true}) {
  awc_test::TempDir dir;
  const auto good = smallFile(dir, segmented);
  ASSERT_EQ(openAndDecode(dir.file("good.awc")), "") << (segmented ? "two segments" : "one segment");
  const std::string path = dir.file("flip.awc");
  for (size_t i = 0; i < good.size(); ++i) {
    if (i == 10 || i == 11) continue;  // the minor version: a newer one is readable by design
    auto bad = good;
    bad[i] ^= 0x20;
    awc_test::writeFileBytes(path, bad);
    const std::string m = openAndDecode(path);
    ASSERT_NE(m, "") << "flipping byte " << i << " went unnoticed";
    EXPECT_NE(m, "NON-FINITE OUTPUT");
    const bool named = m.find("section") != std::string::npos || m.find("not an AWC file") != std::string::npos ||
                       m.find("trailer") != std::string::npos || m.find("version") != std::string::npos ||
                       m.find("truncated") != std::string::npos || m.find("header") != std::string::npos;
    EXPECT_TRUE(named) << "byte " << i << ": " << m;
  }
  }
}

TEST(BadFile, ForeignEmptyMissingAndNewerFiles) {
  awc_test::TempDir dir;
  awc_test::writeFileBytes(dir.file("empty.awc"), {});
  EXPECT_NE(openAndDecode(dir.file("empty.awc")).find("not an AWC file"), std::string::npos);
  const std::string text = "<?xml version=\"1.0\"?><VTKFile type=\"PolyData\"></VTKFile>\n";
  awc_test::writeFileBytes(dir.file("foreign.awc"), std::vector<uint8_t>(text.begin(), text.end()));
  EXPECT_NE(openAndDecode(dir.file("foreign.awc")).find("not an AWC file"), std::string::npos);
  EXPECT_NE(openAndDecode(dir.file("missing.awc")).find("cannot open"), std::string::npos);
  auto newer = smallFile(dir);
  newer[8] = uint8_t(awc::kFormatMajor + 1);  // the next major version
  awc_test::writeFileBytes(dir.file("newer.awc"), newer);
  const std::string m = openAndDecode(dir.file("newer.awc"));
  EXPECT_NE(m.find("version " + std::to_string(awc::kFormatMajor + 1)), std::string::npos) << m;
  EXPECT_NE(m.find("newer"), std::string::npos) << m;
  // Versions 1 and 2 (earlier layouts: arrays in STAT, no array entries in
  // INDX) are refused by name, not misread.
  for (uint8_t version : {1, 2}) {
    auto older = smallFile(dir);
    older[8] = version;
    awc_test::writeFileBytes(dir.file("older.awc"), older);
    const std::string o = openAndDecode(dir.file("older.awc"));
    EXPECT_NE(o.find("version " + std::to_string(version)), std::string::npos) << o;
    EXPECT_NE(o.find("encode the series again"), std::string::npos) << o;
  }
}

// The file header has no CRC: a major version changed to another readable
// one must be refused, not select another layout (HEAD repeats it).
TEST(BadFile, AChangedMajorVersionIsRefused) {
  awc_test::TempDir dir;
  auto file = smallFile(dir);
  file[8] = 3;  // a 4.0 file labelled 3
  awc_test::writeFileBytes(dir.file("relabelled.awc"), file);
  EXPECT_NE(openAndDecode(dir.file("relabelled.awc")), "");
  std::vector<uint8_t> old = awc_test::fileBytes(std::string(AWC_GOLDEN_DIR) + "/v3.0/ip_fixed.awc");
  ASSERT_GT(old.size(), 16u);
  old[8] = 4;  // a 3.0 file labelled 4
  awc_test::writeFileBytes(dir.file("old.awc"), old);
  const std::string m = openAndDecode(dir.file("old.awc"));
  EXPECT_NE(m.find("does not match the format version 4"), std::string::npos) << m;
}

TEST(BadFile, ANewerMinorVersionIsRead) {
  awc_test::TempDir dir;
  auto file = smallFile(dir);
  file[10] = 7;  // minor version 7: sections it adds would be skipped
  awc_test::writeFileBytes(dir.file("minor.awc"), file);
  EXPECT_EQ(openAndDecode(dir.file("minor.awc")), "");
}

// The first frame is the parametric frame: one whose points coincide or lie
// on a line has no shape to build the hierarchy on, and is refused by name
// instead of coding every later frame on a meaningless one.
TEST(BadFile, ADegenerateFirstFrameIsRefused) {
  awc_test::TempDir dir;
  const auto s = awc_test::wavingCloth(8, 7, 2);
  const size_t n = s.frames[0].size();
  std::vector<double> collapsed(n), line(n);
  for (size_t k = 0; k < n; k += 3) {
    collapsed[k] = 1, collapsed[k + 1] = 2, collapsed[k + 2] = 3;
    line[k] = double(k), line[k + 1] = 2.0 * double(k), line[k + 2] = 0;
  }
  for (const auto& [frame0, expected] : {std::pair{&collapsed, "coincide"}, std::pair{&line, "no area"}}) {
    awc::Encoder e;
    try {
      e.open(dir.file("x.awc"), frame0->data(), s.mesh.numPoints(), s.mesh.cells);
      FAIL() << "a degenerate first frame was accepted";
    } catch (const awc::Error& err) {
      const std::string m = err.what();
      EXPECT_NE(m.find("first frame"), std::string::npos) << m;
      EXPECT_NE(m.find(expected), std::string::npos) << m;
    }
  }
  EXPECT_FALSE(std::ifstream(dir.file("x.awc")).good()) << "a refused encode left a file";
}

// What the encoder accepts, a reader must read back: options and values the
// file cannot store are refused at open/addFrame with the value, never
// written into a file the reader then refuses (found by the encoder fuzzer,
// testing/fuzz/corpus/encoder/).
TEST(BadFile, TheEncoderRefusesWhatTheFileCannotHold) {
  awc_test::TempDir dir;
  const auto s = awc_test::wavingCloth(6, 5, 2);
  auto refused = [&](const awc::EncoderOptions& o, const std::vector<awc::FieldInfo>& fields, const char* expected) {
    awc::Encoder e;
    try {
      e.open(dir.file("x.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, fields);
      ADD_FAILURE() << "accepted; expected an error with '" << expected << "'";
    } catch (const awc::Error& err) {
      EXPECT_NE(std::string(err.what()).find(expected), std::string::npos) << err.what();
    }
  };
  awc::EncoderOptions o;
  o.rateMode = awc::RateMode::RelativeRmse;
  o.bitsPerVertex = NAN;  // unused by the mode, stored all the same
  refused(o, {}, "nan");
  o = {};
  o.hierarchy.edgeLengthCapFactor = NAN;
  refused(o, {}, "hierarchy option");
  o = {};
  o.arrays = {awc::FieldMode::Lossless, NAN};
  refused(o, {}, "finite");
  o = {};
  o.arrays = {awc::FieldMode::RelativeMax, 2.0};
  refused(o, {}, "at most 1, got 2");
  o = {};
  o.arrays = {awc::FieldMode::AbsoluteMax, 1e300};
  refused(o, {}, "1e+300");
  awc::FieldInfo bad{"b", awc::Association(7), awc::ValueType::Float32, 1, {}};
  refused({}, {bad}, "unknown association or value type");
  bad = {"b", awc::Association::Point, awc::ValueType(42), 1, {}};
  refused({}, {bad}, "unknown association or value type");

  // Coordinates whose errors float32 cannot hold.
  awc::Encoder e;
  std::vector<double> far = s.frames[0];
  far[5] = 1e300;
  e.open(dir.file("far.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells);
  try {
    e.addFrame(0.0, far.data());
    ADD_FAILURE() << "a coordinate of 1e300 was accepted";
  } catch (const awc::Error& err) {
    EXPECT_NE(std::string(err.what()).find("1e+300"), std::string::npos) << err.what();
  }
}

// A float array whose range float32 cannot store is kept exactly instead.
TEST(BadFile, AnArrayBeyondFloat32RangeIsStoredExactly) {
  awc_test::TempDir dir;
  const auto s = awc_test::wavingCloth(6, 5, 2);
  const int64_t V = s.mesh.numPoints();
  std::vector<double> values(static_cast<size_t>(V), 0.0);
  for (size_t k = 0; k < values.size(); ++k) values[k] = (k % 2 ? 1e308 : -1e308) * double(k) / double(V);
  awc::DataArray a{"huge", awc::Association::Point, awc::ValueType::Float64, 1, V, {}};
  a.bytes.assign(reinterpret_cast<uint8_t*>(values.data()), reinterpret_cast<uint8_t*>(values.data() + values.size()));
  awc::Encoder e;
  e.open(dir.file("huge.awc"), s.frames[0].data(), V, s.mesh.cells, {}, {awc::fieldInfoOf(a)});
  for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data(), {a});
  e.finish();
  awc::Decoder d;
  d.open(dir.file("huge.awc"));
  for (int64_t i = 0; i < d.numFrames(); ++i) EXPECT_EQ(d.frame(i).arrays.at(0).bytes, a.bytes) << "frame " << i;
}

// Names come from files and users: a hostile one must not put terminal
// escapes into a message.
TEST(BadFile, NamesInMessagesShowControlCharactersEscaped) {
  awc::FieldInfo f;
  f.name = "Vel\x1b[31mocity\n";
  EXPECT_EQ(awc::describeArray(f), "point array 'Vel\\x1b[31mocity\\x0a'");
  f.name = "Température";
  EXPECT_EQ(awc::describeArray(f), "point array 'Température'");
}
