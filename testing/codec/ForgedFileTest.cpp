// Files altered *with their checksums recomputed*, and sections moved: the
// cases where a CRC alone would let a file decode wrong without an error.
// Format 4 ties each frame to its index entry (per-part CRCs) and stores
// checksums of the decoded coefficients and parametric frame; these tests
// forge files the way a buggy tool or an attacker would and expect a named
// error (docs/FORMAT.md, "What the checks detect").
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"
#include "container/AwcFile.h"
#include "container/ByteStream.h"
#include "container/Crc32.h"
#include "container/StaticPart.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

namespace {

using Bytes = std::vector<uint8_t>;

void writeAll(const std::string& path, const Bytes& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

uint64_t u64At(const Bytes& b, size_t at) {
  uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | b[at + size_t(k)];
  return v;
}

void putU32(Bytes& b, size_t at, uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + size_t(k)] = uint8_t(v >> (8 * k));
}

struct Section {
  std::string tag;
  size_t offset = 0, length = 0;  // of the section; payload at offset + 12
};

std::vector<Section> sections(const Bytes& b) {
  std::vector<Section> out;
  for (size_t at = 16; at + 16 <= b.size() - 16;) {
    Section s{std::string(reinterpret_cast<const char*>(&b[at]), 4), at, size_t(u64At(b, at + 4))};
    out.push_back(s);
    at += 16 + s.length;
  }
  return out;
}

const Section& find(const std::vector<Section>& all, const std::string& tag, size_t nth = 0) {
  for (const Section& s : all)
    if (s.tag == tag && nth-- == 0) return s;
  throw std::runtime_error("no section " + tag);
}

void fixSectionCrc(Bytes& b, const Section& s) {
  putU32(b, s.offset + 12 + s.length, awc::crc32(&b[s.offset + 12], s.length));
}

// Rewrites the index through the codec's own index coder after `edit`
// changed its frame and segment records.  INDX is the last section, so
// one of another size is written in its place with the trailer after it
// (FORMAT.md section 2.4; a frame's type decides how many masks it has).
template <class Edit>
void editIndexRecords(Bytes& b, Edit edit) {
  const auto all = sections(b);
  const Section& head = find(all, "HEAD");
  const Section index = find(all, "INDX");
  ASSERT_EQ(index.offset + 12 + index.length + 4 + 16, b.size()) << "INDX is not the last section";
  const uint16_t major = uint16_t(b[8] | (b[9] << 8));
  const awc::SequenceHeader h = awc::decodeHeader(&b[head.offset + 12], head.length, major);
  std::vector<awc::SegmentRecord> segments;
  auto frames = awc::decodeIndex(&b[index.offset + 12], index.length, b.size(), h, segments);
  edit(frames, segments);
  const Bytes payload = awc::encodeIndex(frames, segments);
  Bytes out(b.begin(), b.begin() + long(index.offset) + 4);  // up to the tag
  for (int k = 0; k < 8; ++k) out.push_back(uint8_t(uint64_t(payload.size()) >> (8 * k)));
  out.insert(out.end(), payload.begin(), payload.end());
  out.resize(out.size() + 4);
  putU32(out, out.size() - 4, awc::crc32(payload.data(), payload.size()));
  const size_t trailer = out.size();
  out.insert(out.end(), b.end() - 16, b.end());  // index offset, its CRC, AWCE: unchanged
  ASSERT_EQ(out.size(), trailer + 16);
  b = std::move(out);
}

template <class Edit>
void editIndex(Bytes& b, Edit edit) {
  editIndexRecords(b, [&](std::vector<awc::FrameRecord>& frames, std::vector<awc::SegmentRecord>&) { edit(frames); });
}

// Decodes every frame at the full stored budget; the error message or "".
std::string decodeAll(const std::string& path) {
  try {
    awc::Decoder d;
    d.open(path);
    for (int64_t i = 0; i < d.numFrames(); ++i) d.frame(i);
  } catch (const awc::Error& e) {
    return e.what();
  }
  return "";
}

std::string clothFile(const awc_test::TempDir& dir, int frames, int32_t groupSize = awc::kAutomaticGroupSize) {
  const auto s = awc_test::wavingCloth(10, 9, frames);
  awc::Encoder e;
  awc::EncoderOptions o;
  o.bitsPerVertex = 4;
  o.groupSize = groupSize;
  const std::string path = dir.file("cloth.awc");
  e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
  for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
  e.finish();
  return path;
}

} // namespace

// A byte of a frame's geometry stream changed, with the frame's CRC in the
// index and both section CRCs recomputed: the coefficient checksum names it.
TEST(ForgedFile, AlteredGeometryWithRecomputedCrcsIsDetected) {
  awc_test::TempDir dir;
  const std::string path = clothFile(dir, 4);
  const Bytes good = awc_test::fileBytes(path);
  ASSERT_EQ(decodeAll(path), "");
  for (size_t frame = 0; frame < 4; ++frame) {
    Bytes bad = good;
    const Section fram = find(sections(bad), "FRAM", frame);
    bad[fram.offset + 12 + fram.length / 2] ^= 0x10;
    fixSectionCrc(bad, fram);
    editIndex(bad, [&](std::vector<awc::FrameRecord>& f) {
      f[frame].geometryCrc = awc::crc32(&bad[fram.offset + 12], f[frame].geometryBytes);
    });
    const std::string forged = dir.file("forged.awc");
    writeAll(forged, bad);
    const std::string m = decodeAll(forged);
    EXPECT_NE(m.find("time step " + std::to_string(frame)), std::string::npos) << "frame " << frame << ": " << m;
    EXPECT_NE(m.find("decoded coefficients do not match"), std::string::npos) << m;
  }
}

// At a fixed rate every P-frame has the same size: a FRAM section copied
// over another one is still a valid section, and the index's per-part
// CRCs are what tie it to its position.
TEST(ForgedFile, AFrameSectionCopiedOverAnotherIsDetected) {
  awc_test::TempDir dir;
  const std::string path = clothFile(dir, 4);
  Bytes bad = awc_test::fileBytes(path);
  const auto all = sections(bad);
  const Section a = find(all, "FRAM", 1), b = find(all, "FRAM", 2);
  ASSERT_EQ(a.length, b.length) << "the fixture should give P-frames of equal size";
  std::memcpy(&bad[a.offset], &bad[b.offset], 16 + b.length);
  const std::string forged = dir.file("copied.awc");
  writeAll(forged, bad);
  const std::string m = decodeAll(forged);
  EXPECT_NE(m.find("time step 1"), std::string::npos) << m;
}

// The static part altered with its CRC recomputed: a named error, never a
// silently different mesh.
TEST(ForgedFile, AlteredStaticPartWithRecomputedCrcIsDetected) {
  awc_test::TempDir dir;
  const std::string path = clothFile(dir, 2);
  const Bytes good = awc_test::fileBytes(path);
  const Section stat = find(sections(good), "STAT");
  int detected = 0, tried = 0;
  for (size_t at = 0; at < stat.length; at += 1 + stat.length / 40) {
    Bytes bad = good;
    bad[stat.offset + 12 + at] ^= 0x04;
    fixSectionCrc(bad, stat);
    const std::string forged = dir.file("stat.awc");
    writeAll(forged, bad);
    const std::string m = decodeAll(forged);
    ++tried;
    if (m.empty()) continue;  // a byte that does not change what decodes (none expected)
    ++detected;
    EXPECT_NE(m.find(forged), std::string::npos) << m;
    EXPECT_NE(m.find("STAT"), std::string::npos) << "byte " << at << ": " << m;
  }
  EXPECT_EQ(detected, tried);
}

// The predictor's options travel in HEAD: a file written with other values
// decodes with them (a decoder using its defaults would misdecode it).
TEST(ForgedFile, PredictorOptionsAreStoredAndUsed) {
  awc_test::TempDir dir;
  const auto s = awc_test::wavingCloth(12, 10, 3);
  awc::EncoderOptions o;
  o.rateMode = awc::RateMode::MaxError;
  o.targetError = 1e-3;
  o.transform.epsilonW = 0.4;
  o.transform.sigmaW = 0.7;
  o.transform.maxStencilMass = 3.0;
  o.transform.normalization = awc::TransformOptions::Normalization::GlobalArea;
  o.transform.scaleExponent = 0.6;
  for (const bool custom : {false, true}) {
    const std::string path = dir.file(custom ? "custom.awc" : "default.awc");
    awc::Encoder e;
    e.open(path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, custom ? o : awc::EncoderOptions{});
    for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
    e.finish();
  }
  EXPECT_NE(awc_test::fileBytes(dir.file("custom.awc")), awc_test::fileBytes(dir.file("default.awc")));
  awc::Decoder d;
  d.open(dir.file("custom.awc"));
  EXPECT_EQ(d.options().transform.epsilonW, 0.4);
  EXPECT_EQ(d.options().transform.sigmaW, 0.7);
  EXPECT_EQ(d.options().transform.maxStencilMass, 3.0);
  EXPECT_EQ(d.options().transform.normalization, awc::TransformOptions::Normalization::GlobalArea);
  EXPECT_EQ(d.options().transform.scaleExponent, 0.6);
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const auto fr = d.frame(i);
    double worst = 0;
    for (size_t k = 0; k < fr.positions.size(); k += 3) {
      double e2 = 0;
      for (int a = 0; a < 3; ++a) e2 += std::pow(fr.positions[k + size_t(a)] - s.frames[size_t(i)][k + size_t(a)], 2);
      worst = std::max(worst, std::sqrt(e2));
    }
    EXPECT_LE(worst, 1e-3 * d.diagonal() * (1 + 1e-9)) << "frame " << i;
  }
}

TEST(ForgedFile, PredictorOptionsOutOfRangeAreRefusedWithTheValue) {
  awc_test::TempDir dir;
  const auto s = awc_test::wavingCloth(6, 5, 1);
  awc::EncoderOptions o;
  o.transform.sigmaW = -1;
  awc::Encoder e;
  try {
    e.open(dir.file("x.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
    FAIL() << "accepted sigma -1";
  } catch (const awc::Error& err) {
    EXPECT_NE(std::string(err.what()).find("sigma -1"), std::string::npos) << err.what();
  }
}

namespace {

// The changing-mesh fixture (three segments) at 4 bits per vertex.
std::string segmentedFile(const awc_test::TempDir& dir) {
  const awc_test::ChangingSequence s = awc_test::changingMesh();
  awc::Encoder e;
  awc::EncoderOptions o;
  o.bitsPerVertex = 4;
  const std::string path = dir.file("segments.awc");
  e.open(path, s.frames[0].data(), s.pointsAt(0), s.meshAt(0).cells, o);
  for (size_t f = 0; f < s.frames.size(); ++f) {
    if (f > 0 && s.meshOf[f] != s.meshOf[f - 1]) e.startSegment(s.frames[f].data(), s.pointsAt(f), s.meshAt(f).cells);
    e.addFrame(s.times[f], s.frames[f].data());
  }
  e.finish();
  return path;
}

} // namespace

// The segment table forged with the index CRC recomputed: each change is a
// named error, never a frame decoded on the wrong mesh.
TEST(ForgedFile, ForgedSegmentTablesAreRefused) {
  awc_test::TempDir dir;
  const std::string path = segmentedFile(dir);
  const Bytes good = awc_test::fileBytes(path);
  ASSERT_EQ(decodeAll(path), "");
  const std::string forged = dir.file("forged.awc");
  using Frames = std::vector<awc::FrameRecord>;
  using Segments = std::vector<awc::SegmentRecord>;
  auto forge = [&](auto edit) {
    Bytes bad = good;
    editIndexRecords(bad, edit);
    writeAll(forged, bad);
    return decodeAll(forged);
  };
  // A point count one off (the varint keeps its length).
  std::string m = forge([](Frames&, Segments& s) { s[1].numPoints += 1; });
  EXPECT_NE(m.find("segment 1"), std::string::npos) << m;
  // Segment 0 must be what HEAD says.
  m = forge([](Frames&, Segments& s) { s[0].diagonal *= 1.5; });
  EXPECT_NE(m.find("segment 0 does not match HEAD"), std::string::npos) << m;
  // Segment 2 pointed at segment 1's static part.
  m = forge([](Frames&, Segments& s) { s[2].staticOffset = s[1].staticOffset; });
  EXPECT_NE(m.find("STAT offset"), std::string::npos) << m;
  // Segment 2 moved to start a frame later: its frame 10 would be decoded
  // on segment 1's mesh.
  m = forge([](Frames&, Segments& s) { s[2].firstFrame += 1; });
  EXPECT_NE(m.find("a segment starts with a P- or B-frame"), std::string::npos) << m;
  // The parametric frame's checksum of segment 2.
  m = forge([](Frames&, Segments& s) { s[2].staticChecksum ^= 1; });
  EXPECT_NE(m.find("section STAT of segment 2: the decoded parametric frame does not match"), std::string::npos) << m;
  // A segment that starts with a P-frame would decode on another mesh's reference.
  m = forge([](Frames& f, Segments&) {
    f[5].type = awc::FrameType::P;
    f[5].reference = 4;
  });
  EXPECT_NE(m.find("a segment starts with a P- or B-frame"), std::string::npos) << m;
}

// Format 13: HEAD's last field, the detail scale exponent, changes every
// scale of the transform; one out of (0, 1] or not a number is refused by
// name, and the stored one is what the decoder builds its transform with.
TEST(ForgedFile, DetailScaleExponentsOutOfRangeAreRefused) {
  awc_test::TempDir dir;
  const std::string path = clothFile(dir, 12, 8);
  const Bytes original = awc_test::fileBytes(path);
  {
    awc::Decoder d;
    d.open(path);
    EXPECT_EQ(d.options().transform.scaleExponent, awc::TransformOptions{}.scaleExponent);
  }
  for (const double e : {0.0, -0.5, 1.5, std::nan("")}) {
    Bytes forged = original;
    const Section head = find(sections(forged), "HEAD");
    const size_t at = head.offset + 12 + head.length - 8;
    double stored;
    std::memcpy(&stored, forged.data() + at, 8);
    ASSERT_EQ(stored, awc::TransformOptions{}.scaleExponent);
    std::memcpy(forged.data() + at, &e, 8);
    fixSectionCrc(forged, head);
    writeAll(dir.file("e.awc"), forged);
    const std::string m = decodeAll(dir.file("e.awc"));
    EXPECT_NE(m.find(std::isnan(e) ? "section HEAD: detail scale exponent is not a finite number"
                                   : "section HEAD: detail scale exponent " + awc::formatNumber(e) + " out of range"),
              std::string::npos)
        << m;
  }
}

// Format 7: which frame is predicted from which follows from HEAD's group
// size and keyframe interval; the index's frame types must agree with it,
// or a B-frame would be interpolated between the wrong frames.
TEST(ForgedFile, FrameTypesThatContradictTheGroupStructureAreRefused) {
  awc_test::TempDir dir;
  const std::string path = clothFile(dir, 12, 8);  // anchors 0 (I), 8 and 11 (P)
  const Bytes original = awc_test::fileBytes(path);
  // HEAD's group size (before the point precision and, format 13, the
  // detail scale exponent: 1 + 8 bytes) 8 -> 4, HEAD's CRC recomputed.
  Bytes forged = original;
  const Section head = find(sections(forged), "HEAD");
  const size_t at = head.offset + 12 + head.length - 11;
  ASSERT_EQ(forged[at] | (forged[at + 1] << 8), 8);
  forged[at] = 4;
  fixSectionCrc(forged, head);
  writeAll(dir.file("g.awc"), forged);
  std::string m = decodeAll(dir.file("g.awc"));
  EXPECT_NE(m.find("frame 4 is stored as a B-frame where the file's group size and keyframe interval place a P-frame"),
            std::string::npos) << m;
  // An anchor flagged as a B-frame.
  forged = original;
  editIndex(forged, [](std::vector<awc::FrameRecord>& f) {
    f[8].type = awc::FrameType::B;
    f[8].parametricMask = 0;  // a B-frame has none
  });
  writeAll(dir.file("b.awc"), forged);
  m = decodeAll(dir.file("b.awc"));
  EXPECT_NE(m.find("frame 8 is stored as a B-frame"), std::string::npos) << m;
}

// An inherited segment's STAT read with a point count it does not hold: its
// added points' coordinates are refused by what the bytes can hold, before
// they are allocated (a forged count had sized them first).
TEST(ForgedFile, AnInheritedFrameWithForgedPointsIsRefusedBeforeItsCoordinates) {
  const awc_test::PolyMesh grid = awc_test::clothGrid(20, 15, false);
  awc::StaticPart s;
  s.cells = grid.cells;
  s.source = awc::ParametricSource::Inherited;
  s.quantizer.bits = 12;
  s.quantizer.step = 1.0 / 4095;
  s.keptVertices = grid.numPoints();
  s.hierarchyRecord = {1};
  awc::StaticPartSizes sizes;
  const std::vector<uint8_t> bytes = awc::encodeStaticPart(s, sizes, nullptr);
  awc::PreviousSegment previous;
  previous.numPoints = grid.numPoints();
  previous.numCells = grid.cells.numCells();
  previous.cells = &grid.cells;
  const awc::StaticPart back = awc::decodeStaticPart(bytes.data(), bytes.size(), grid.numPoints(),
                                                     grid.cells.numCells(), awc::kFormatMajor, previous);
  EXPECT_EQ(back.keptVertices, grid.numPoints());
  EXPECT_TRUE(back.added.empty());
  // As many points as the cells' bytes allow: 3 coordinates each, none there.
  const int64_t forged = 100000;
  try {
    awc::decodeStaticPart(bytes.data(), bytes.size(), forged, grid.cells.numCells(), awc::kFormatMajor, previous);
    ADD_FAILURE() << "a forged point count was accepted";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bytes for " + std::to_string(forged - grid.numPoints()) + " added points"),
              std::string::npos)
        << e.what();
  }
}

// Format 11's I-frame masks (the levels predicted from M_par's details):
// one naming the base, or one in a file of an older version, is refused by
// name rather than decoded on a reference the writer did not use.
TEST(ForgedFile, IFrameMasksWhereTheyCannotBeAreRefused) {
  awc_test::TempDir dir;
  const std::string path = clothFile(dir, 12, 8);  // a curved first frame: its I-frame takes M_par's details
  const Bytes original = awc_test::fileBytes(path);
  Bytes forged = original;
  uint32_t mask = 0;
  editIndex(forged, [&](std::vector<awc::FrameRecord>& f) {
    mask = f[0].parametricMask;
    f[0].parametricMask |= 1u;  // the same varint length: bit 0 was clear
  });
  ASSERT_NE(mask, 0u) << "the fixture's I-frame should predict from M_par's details";
  writeAll(dir.file("base.awc"), forged);
  std::string m = decodeAll(dir.file("base.awc"));
  EXPECT_NE(m.find("frame 0: a parametric mask naming the base"), std::string::npos) << m;
  // A level the segment does not have (the cloth has fewer than 31).
  forged = original;
  editIndex(forged, [](std::vector<awc::FrameRecord>& f) { f[0].parametricMask |= 1u << 31; });
  writeAll(dir.file("level.awc"), forged);
  m = decodeAll(dir.file("level.awc"));
  EXPECT_NE(m.find("names hierarchy levels the segment does not have"), std::string::npos) << m;
  // A P-frame's levels on M_par (the high half of its mask) naming the base.
  forged = original;
  int64_t pFrame = -1;
  editIndex(forged, [&](std::vector<awc::FrameRecord>& f) {
    for (size_t i = 0; i < f.size() && pFrame < 0; ++i)
      if (f[i].type == awc::FrameType::P && f[i].parametricMask) {
        pFrame = int64_t(i);
        f[i].parametricMask |= 1u;
      }
  });
  ASSERT_GE(pFrame, 0) << "the fixture should have a P-frame on M_par's details";
  writeAll(dir.file("p.awc"), forged);
  m = decodeAll(dir.file("p.awc"));
  EXPECT_NE(m.find("frame " + std::to_string(pFrame) + ": a parametric mask naming the base"), std::string::npos) << m;
  // A format 13 file as format 10, which had no such masks (a file of 14 on
  // cannot be relabelled: its parametric frame has 14's coder).
  forged = awc_test::fileBytes(std::string(AWC_GOLDEN_DIR) + "/v13.0/b_frames.awc");
  editIndex(forged, [](std::vector<awc::FrameRecord>& f) { f[0].parametricMask |= 2u; });
  ASSERT_EQ(forged[8] | (forged[9] << 8), 13);
  forged[8] = 10;
  const Section head = find(sections(forged), "HEAD");  // HEAD repeats the version first
  ASSERT_EQ(forged[head.offset + 12] | (forged[head.offset + 13] << 8), 13);
  forged[head.offset + 12] = 10;
  fixSectionCrc(forged, head);
  writeAll(dir.file("ten.awc"), forged);
  m = decodeAll(dir.file("ten.awc"));
  EXPECT_NE(m.find("an I-frame with a predictor mask (format 10 has none)"), std::string::npos) << m;
}

// Format 12's quadratic B-frame parts (code 3, through the frame's third
// reference): in a file of an older version, or on the middle of a group
// that starts at a keyframe (no anchor before it), they are refused by name.
TEST(ForgedFile, QuadraticBFramePartsWhereTheyCannotBeAreRefused) {
  awc_test::TempDir dir;
  const std::string path = clothFile(dir, 12, 8);  // I 0, B 1-7, P 8, B 9-10, P 11
  const Bytes original = awc_test::fileBytes(path);
  Bytes forged = original;
  editIndex(forged, [](std::vector<awc::FrameRecord>& f) {
    ASSERT_EQ(f[4].type, awc::FrameType::B);
    f[4].predictorMask = (f[4].predictorMask & ~3u) | 3u;  // the base part on the quadratic
  });
  writeAll(dir.file("first.awc"), forged);
  std::string m = decodeAll(dir.file("first.awc"));
  EXPECT_NE(m.find("time step 4 (t = 0.41000000000000003): a B-frame part on the quadratic where the frame has "
                   "no third reference"),
            std::string::npos)
      << m;
  // In a format 13 file (I 0, B 1-3, P 4, B 5-7, P 8, ...), frame 6 has one
  // (frame 0, the anchor before its group), but not as format 11 (which
  // refuses the first such part, wherever it is).  A file
  // of 14 on cannot be relabelled: its parametric frame has 14's coder.
  forged = awc_test::fileBytes(std::string(AWC_GOLDEN_DIR) + "/v13.0/b_frames.awc");
  editIndex(forged, [](std::vector<awc::FrameRecord>& f) {
    ASSERT_EQ(f[6].type, awc::FrameType::B);
    f[6].predictorMask = (f[6].predictorMask & ~3u) | 3u;
  });
  writeAll(dir.file("thirteen.awc"), forged);
  EXPECT_EQ(decodeAll(dir.file("thirteen.awc")), "") << "format 13 allows the quadratic where a third reference is";
  forged[8] = 11;
  const Section head = find(sections(forged), "HEAD");
  forged[head.offset + 12] = 11;
  fixSectionCrc(forged, head);
  writeAll(dir.file("eleven.awc"), forged);
  m = decodeAll(dir.file("eleven.awc"));
  EXPECT_NE(m.find("a B-frame part on the quadratic (format 11 has none)"), std::string::npos) << m;
}
