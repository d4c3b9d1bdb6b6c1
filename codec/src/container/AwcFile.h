// The .awc container (docs/FORMAT.md is normative): a 16-byte file header
// (magic, major and minor version), then sections -- tag, length, payload,
// CRC-32 of the payload -- and a 16-byte trailer pointing at the frame index.
//
//   header | HEAD | STAT | FRAM ... FRAM | [STAT | FRAM ... FRAM]... | INDX | trailer
//
// HEAD: counts and frame-0 bounds of the first segment, every encoder
// option (the predictor's too) and the field table.  STAT: a segment's
// static part (cells, quad diagonals, the coded parametric frame and
// hierarchy record); format 5 starts a new segment, with its own STAT and
// an I-frame, wherever the mesh changes.  FRAM: one frame's geometry
// stream, then each array's entry (lossy or lossless) in field order.
// INDX: per frame time, offset, sizes, type, reference, scale, truncation
// table, CRCs of the parts and the checksum of the decoded coefficients, so
// a reader needs header and index only to know the whole sequence.  A
// reader skips sections it does not know (newer minor version) and refuses
// a newer major version.
#pragma once

#include "sequence/FieldCoder.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TransformOptions.h"

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace awc {

// 2: compact INDX (varints, bfloat16 bounds).  3: a field table in HEAD,
// every array coded per frame (lossy or lossless) with its own entry, size
// and CRC in INDX, and a CRC of the geometry stream; no arrays in STAT.
// 4: the predictor's options (TransformOptions) in HEAD; checksums of the
// decoded coefficients per frame and of the parametric frame in INDX.
// 5: segments -- a segment table in INDX (first frame, counts, bounds,
// diagonal, STAT offset and checksum of each), one STAT per segment.
// 6: a compact frame index (flags, predicted time and offset, power-of-two
// coefficient scales, truncation cuts as a series from an anchor, errors
// as steps above the stored frame's), about 39-46 instead of 105 bytes per
// frame of geometry.
// 7: hierarchical groups of B-frames (PredictionStructure.h): the group
// size in HEAD, a B-frame flag in each frame's entry.
// 8: spatial blocks -- a container of format 7 streams, one per block, with
// the block table and the seams (blocks/BlockTable.h); a series of one block
// stayed a format 7 stream.
// 9: cells predicted from the edges earlier cells left open (FORMAT.md
// section 4.1); in INDX, a flag for a time exactly as predicted and the
// truncation points as one-byte differences (IndexErrors.h); a file of
// spatial blocks is a format 9 file with the header
// flag kHeaderFlagBlocks, holding format 9 streams, instead of a version of
// its own.
// Format 10: a block's points are in its stream's order, its own cells'
// points first and then the points only its halo uses (BlockTable.h); the
// streams are format 9's.
// Format 11: I- and P-frames may predict detail levels from M_par's own
// details (their parametric masks in INDX, ReferenceStore.h); everything
// else is format 10's.
// Format 12: B-frame parts on the quadratic through a third reference.
// Format 13: the detail scales' exponent in HEAD.
// Format 14: the parametric frame coded in its rings' tangent planes with
// fitted weights, the hierarchy record range-coded (STAT only).
// docs/FORMAT.md is the normative description; the reader also accepts 3,
// 4 (one segment, described by HEAD), 5, 6, 7, 8, 9 and 10.
constexpr uint16_t kFormatMajor = 14;
constexpr uint16_t kFormatMinor = 0;
constexpr uint16_t kBlockedFormat8 = 8;  // blocks of format 7 streams
constexpr uint8_t kHeaderFlagBlocks = 1; // file header byte 12, format 9 on
constexpr uint16_t kOldestReadableMajor = 3;

// What every version's file starts with, and the tag ending its trailer
// (a stream's and a blocked file's alike).
inline constexpr uint8_t kFileMagic[8] = {0x89, 'A', 'W', 'C', '\r', '\n', 0x1a, '\n'};
inline constexpr char kTrailerMagic[4] = {'A', 'W', 'C', 'E'};

// The first n bytes of the regular file at path into out; false where path
// is not a regular file (a FIFO's open() would block), cannot be opened or
// is shorter.
bool readFileStart(const std::string& path, uint8_t* out, size_t n);

// What format 3 files decode with: their HEAD does not store the
// predictor's options, so these are constants of that version.
inline TransformOptions format3TransformOptions(PredictorWeights weights) {
  TransformOptions t;
  t.weights = weights;
  t.epsilonW = 0.1;
  t.sigmaW = 0.3;
  t.maxStencilMass = 8.0;
  t.normalization = TransformOptions::Normalization::LocalArea;
  t.scaleExponent = 0.5;
  return t;
}

class ByteReader;
class ByteWriter;

struct SequenceHeader {
  uint16_t major = kFormatMajor;  // the file's format version (what it stores)
  // Of the first segment (format 5: repeated in the segment table).
  uint64_t numPoints = 0, numCells = 0;
  EncoderOptions options;
  double boundsMin[3] = {0, 0, 0}, boundsMax[3] = {0, 0, 0};
  double diagonal = 0;
  uint32_t numBlocks = 1;
  std::vector<FieldInfo> fields;  // the arrays every frame carries, with their coding
};

struct TruncationPoint {
  uint32_t bytes = 0;
  float rmse = 0;      // absolute, drift-free reference
  float maxError = 0;  // absolute
};

// One stretch of frames on one mesh: its own static part, parametric frame
// and hierarchy; its first frame is an I-frame.  Format 3 and 4 files have
// one, described by HEAD.
struct SegmentRecord {
  int64_t firstFrame = 0;
  uint64_t numPoints = 0, numCells = 0;
  double boundsMin[3] = {0, 0, 0}, boundsMax[3] = {0, 0, 0};  // of its first frame
  double diagonal = 0;                 // the unit of its relative errors
  uint64_t staticOffset = 0;           // of its STAT section in the file
  uint32_t staticChecksum = 0;         // valueChecksum of its dequantized parametric frame
};

// B: format 7, predicted from two references (PredictionStructure.h).
enum class FrameType : uint8_t { I = 0, P = 1, B = 2 };
// 'I', 'P' or 'B': how the API and the tools name a frame's type.
inline char frameTypeLetter(FrameType t) { return t == FrameType::I ? 'I' : t == FrameType::P ? 'P' : 'B'; }

struct FrameRecord {
  double time = 0;
  uint64_t offset = 0;       // of the FRAM section in the file
  uint64_t payloadSize = 0;  // geometry stream + arrays
  uint32_t geometryBytes = 0;
  FrameType type = FrameType::I;
  int64_t reference = -1;    // the frame a P-frame refers to (B: the earlier of its two)
  // Format 6: the parts of a P-frame predicted to second order
  // (ReferenceChain.h: bit 0 base, bit 1 + l detail level l); 0 otherwise.
  uint32_t predictorMask = 0;
  // Format 11: the detail levels of an I- or P-frame predicted from M_par's
  // own details (ReferenceStore.h: bit 1 + l for level l < 30, bit 31 for
  // the finer ones; bit 0 never); 0 otherwise.
  uint32_t parametricMask = 0;
  double maxAbs = 0;         // the bit-plane coder's scale (format 6: a power of two, or 0)
  float spread = 0;          // RMS distance of the frame's vertices to their centroid (for KG error;
                             // format 6: bfloat16, rounded down, so KG bounds stay bounds)
  uint32_t referenceBytes = 0;  // cut that gives the next frame's reference
  std::vector<TruncationPoint> table;  // ascending bytes; last = geometryBytes
  // Format 6: the cuts of table below geometryBytes (other than the
  // reference cut's own entry) are the series tableAnchor,
  // nextTruncationCut(tableAnchor), ... from its tableFirst-th member on.
  uint32_t tableAnchor = 0;
  uint32_t tableFirst = 1;
  uint32_t geometryCrc = 0;            // CRC-32 of the geometry stream
  // valueChecksum of the coefficients the whole stored stream decodes to
  // (format 4; checked whenever a frame is decoded at its stored size).
  uint32_t coefficientChecksum = 0;
  // One entry per field of the header; their bytes follow the geometry
  // stream in the FRAM payload, in field order.
  std::vector<FieldEntry> fields;
  uint64_t fieldOffset(size_t f) const {
    uint64_t at = geometryBytes;
    for (size_t k = 0; k < f; ++k) at += fields[k].size;
    return at;
  }
};

std::vector<uint8_t> encodeHeader(const SequenceHeader& h);
// One entry of HEAD's field table (§3); the block messages carry arrays'
// descriptions the same way.  decodeFieldInfo names the k-th entry of
// r's section in its messages.
void encodeFieldInfo(ByteWriter& w, const FieldInfo& f);
FieldInfo decodeFieldInfo(ByteReader& r, size_t k);
// major: the file's format version (3 or 4).
SequenceHeader decodeHeader(const uint8_t* data, size_t size, uint16_t major);
// The index of the current format: the segment table, then the frames.
std::vector<uint8_t> encodeIndex(const std::vector<FrameRecord>& frames, const std::vector<SegmentRecord>& segments);
// Reads an index of format h.major.  For 3 and 4 `segments` receives the
// one segment HEAD describes (staticOffset left 0 for the caller to fill).
std::vector<FrameRecord> decodeIndex(const uint8_t* data, size_t size, uint64_t fileSize, const SequenceHeader& h,
                                     std::vector<SegmentRecord>& segments);

// Streaming, atomic writer: sections go to a temporary file beside the target
// (NAME.tmp.PID), which replaces the target only in finish().  Destroyed
// unfinished, it removes the temporary file; the target is never
// half-written.  Temporaries of killed writers (no such process) are removed
// when the next writer opens; a symlink is written through, and an existing
// target keeps its permission bits.
class AwcFileWriter {
public:
  // headerFlags: file header byte 12 (kHeaderFlagBlocks for a blocked file).
  explicit AwcFileWriter(const std::string& path, uint8_t headerFlags = 0);
  ~AwcFileWriter();
  AwcFileWriter(const AwcFileWriter&) = delete;
  AwcFileWriter& operator=(const AwcFileWriter&) = delete;
  // Returns the offset of the section in the file.
  uint64_t writeSection(const char tag[4], const std::vector<uint8_t>& payload);
  // Bytes outside any section (a blocked file's embedded streams and seam
  // records, which carry their own checksums); returns their offset.
  uint64_t writeRaw(const uint8_t* p, size_t n);
  // The index section (INDX; BLKS in a blocked file), the trailer pointing
  // at it, then the file moves into place.
  void finish(const std::vector<uint8_t>& indexPayload, const char indexTag[4] = "INDX");
  uint64_t bytesWritten() const { return offset_; }

private:
  void write(const uint8_t* p, size_t n);
  std::string path_, target_, temp_;  // target_: path_ with symlinks followed
  FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  bool keepMode_ = false;  // the target exists: the new file takes its mode
  unsigned mode_ = 0;
};

class AwcFileReader {
public:
  explicit AwcFileReader(const std::string& path);
  // A stream embedded in a larger file (format 8's spatial blocks): its
  // bytes are [offset, offset + length) of `path`, every offset inside it
  // relative to its start; messages call it `name`.
  AwcFileReader(const std::string& path, uint64_t offset, uint64_t length, const std::string& name);
  ~AwcFileReader();
  AwcFileReader(const AwcFileReader&) = delete;
  AwcFileReader& operator=(const AwcFileReader&) = delete;

  const SequenceHeader& header() const { return header_; }
  const std::vector<FrameRecord>& frames() const { return frames_; }
  uint16_t majorVersion() const { return header_.major; }
  uint16_t minorVersion() const { return minor_; }
  // Format 4 and later: the index holds checksums of decoded values.
  bool hasValueChecksums() const { return header_.major >= 4; }
  const std::vector<SegmentRecord>& segments() const { return segments_; }
  // The segment frame i belongs to.
  size_t segmentOf(size_t frame) const;
  uint64_t fileSize() const { return size_; }
  uint64_t indexBytes() const { return indexBytes_; }  // the INDX payload
  // Segment s's static part (STAT payload), read and checked against its CRC.
  void readStaticPart(size_t segment, std::vector<uint8_t>& payload);
  // A frame's payload, checked against its CRC.
  void readFrame(size_t i, std::vector<uint8_t>& payload);
  // Part of a frame's payload (the geometry stream or one field's bytes),
  // checked against the CRC the index holds for it; `what` names the part.
  void readFramePart(size_t i, uint64_t offset, uint64_t size, uint32_t crc, std::vector<uint8_t>& out,
                     const std::string& what);
  // Checks frame i's section header and its CRC against the CRCs the index
  // holds for its parts (reads 16 bytes, not the payload).
  void checkFrameSection(size_t i);
  const std::string& path() const { return path_; }

private:
  void openChecked();
  int seek(uint64_t offset);  // within the stream
  // n bytes at offset (within the stream) through a read-ahead window:
  // playback reads each frame's section header, parts and CRC in turn,
  // and through stdio every one cost a seek (6 system calls a frame).
  // False where the stream has fewer bytes.
  bool readAt(uint64_t offset, void* out, size_t n);
  // Reads the section at offset; tag must match.  Returns the payload.
  void readSection(uint64_t offset, const char tag[4], std::vector<uint8_t>& payload, uint64_t* next = nullptr);
  std::string path_;
  FILE* file_ = nullptr;
  uint64_t base_ = 0, length_ = UINT64_MAX;  // the stream's range in the file
  uint64_t size_ = 0, indexBytes_ = 0;
  std::vector<uint8_t> window_;  // bytes [windowStart_, windowStart_ + window_.size()) of the stream
  uint64_t windowStart_ = 0;
  uint16_t minor_ = 0;
  SequenceHeader header_;
  std::vector<FrameRecord> frames_;
  std::vector<SegmentRecord> segments_;
};

} // namespace awc
