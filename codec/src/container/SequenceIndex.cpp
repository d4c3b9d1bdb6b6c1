// HEAD and INDX payloads: the header (counts, options, field table) and the
// frame index (per frame time, offsets, sizes, truncation table, CRCs,
// checksums, array entries), written and read with every check a reader
// makes before it allocates (docs/FORMAT.md sections 3 and 6).
#include "container/AwcFile.h"

#include "container/ByteStream.h"
#include "container/FormatConstants.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace awc {

std::vector<uint8_t> encodeHeader(const SequenceHeader& h) {
  ByteWriter w;
  const EncoderOptions& o = h.options;
  // Format 4: the major version again, under HEAD's CRC (the file header
  // has none): a version byte changed in the file header is refused
  // instead of selecting another layout.
  w.u16(kFormatMajor);
  w.u64(h.numPoints);
  w.u64(h.numCells);
  w.u8(uint8_t(o.rateMode));
  w.f64(o.bitsPerVertex);
  w.f64(o.targetError);
  w.u8(uint8_t(o.frameMode));
  w.u32(uint32_t(o.keyframeInterval));
  w.f64(o.referenceBitsPerVertex);
  w.u8(uint8_t(o.transform.weights));
  w.f64(o.transform.epsilonW);
  w.f64(o.transform.sigmaW);
  w.f64(o.transform.maxStencilMass);
  w.u8(uint8_t(o.transform.normalization));
  w.u32(uint32_t(o.parametricBits));
  w.u8(uint8_t(o.contexts));
  w.u32(uint32_t(o.truncationPoints));
  w.u32(uint32_t(o.hierarchy.baseVerticesPerComponent));
  w.f64(o.hierarchy.edgeLengthCapFactor);
  w.f64(o.hierarchy.maxNormalTurn);
  w.f64(o.hierarchy.minTriangleQuality);
  w.f64(o.hierarchy.boundaryCornerAngle);
  for (int k = 0; k < 3; ++k) w.f64(h.boundsMin[k]);
  for (int k = 0; k < 3; ++k) w.f64(h.boundsMax[k]);
  w.f64(h.diagonal);
  w.u32(h.numBlocks);
  w.varint(h.fields.size());
  for (const FieldInfo& f : h.fields) {
    w.string(f.name);
    w.u8(uint8_t(f.association));
    w.u8(uint8_t(f.type));
    w.varint(uint64_t(f.components));
    w.u8(uint8_t(f.coding.mode));
    w.f64(f.coding.target);
  }
  return std::move(w.bytes());
}

SequenceHeader decodeHeader(const uint8_t* data, size_t size, uint16_t major) {
  // Fields a newer minor version appends after these are ignored.
  ByteReader r(data, size, "section HEAD");
  SequenceHeader h;
  h.major = major;
  EncoderOptions& o = h.options;
  if (major >= 4) {
    const uint16_t inHead = r.u16();
    if (inHead != major)
      throw Error("section HEAD does not match the format version " + std::to_string(major) +
                  " of the file header (file corrupted)");
  }
  h.numPoints = r.u64();
  h.numCells = r.u64();
  if (h.numPoints == 0 || h.numPoints > (1ull << 30) || h.numCells > (1ull << 32))
    throw Error("section HEAD: implausible point or cell count");
  const uint8_t rate = r.u8();
  if (rate > 3) throw Error("section HEAD: unknown rate mode");
  o.rateMode = RateMode(rate);
  o.bitsPerVertex = r.finite("bits per vertex");
  o.targetError = r.finite("target error");
  const uint8_t mode = r.u8();
  if (mode > 1) throw Error("section HEAD: unknown frame mode");
  o.frameMode = FrameMode(mode);
  const uint32_t keyframeInterval = r.u32();
  if (keyframeInterval < 1 || keyframeInterval > uint32_t(INT32_MAX))
    throw Error("section HEAD: keyframe interval " + std::to_string(keyframeInterval) + " out of range");
  o.keyframeInterval = int32_t(keyframeInterval);
  o.referenceBitsPerVertex = r.finite("reference bits per vertex");
  const uint8_t weights = r.u8();
  if (weights > 1) throw Error("section HEAD: unknown predictor weights");
  if (major < 4) {
    o.transform = format3TransformOptions(PredictorWeights(weights));
  } else {
    o.transform.weights = PredictorWeights(weights);
    o.transform.epsilonW = r.finite("predictor epsilon");
    o.transform.sigmaW = r.finite("predictor sigma");
    o.transform.maxStencilMass = r.finite("stencil mass cap");
    const uint8_t norm = r.u8();
    if (!(o.transform.epsilonW > 0) || !(o.transform.sigmaW > 0) || !(o.transform.maxStencilMass >= 1))
      throw Error("section HEAD: predictor options out of range (epsilon " + std::to_string(o.transform.epsilonW) +
                  ", sigma " + std::to_string(o.transform.sigmaW) + ", stencil mass cap " +
                  std::to_string(o.transform.maxStencilMass) + ")");
    if (norm > 2) throw Error("section HEAD: unknown detail normalization " + std::to_string(norm));
    o.transform.normalization = TransformOptions::Normalization(norm);
  }
  o.parametricBits = int32_t(r.u32());
  if (o.parametricBits < 8 || o.parametricBits > 30) throw Error("section HEAD: parametric bits out of range");
  const uint8_t ctx = r.u8();
  if (ctx > 2) throw Error("section HEAD: unknown context model");
  o.contexts = ContextModel(ctx);
  const uint32_t truncationPoints = r.u32();
  if (truncationPoints < 1 || truncationPoints > 64)
    throw Error("section HEAD: " + std::to_string(truncationPoints) + " truncation points (1..64)");
  o.truncationPoints = int32_t(truncationPoints);
  o.hierarchy.baseVerticesPerComponent = int32_t(r.u32());
  o.hierarchy.edgeLengthCapFactor = r.finite("hierarchy option");
  o.hierarchy.maxNormalTurn = r.finite("hierarchy option");
  o.hierarchy.minTriangleQuality = r.finite("hierarchy option");
  o.hierarchy.boundaryCornerAngle = r.finite("hierarchy option");
  for (int k = 0; k < 3; ++k) h.boundsMin[k] = r.finite("bounds");
  for (int k = 0; k < 3; ++k) h.boundsMax[k] = r.finite("bounds");
  h.diagonal = r.finite("diagonal");
  if (!(h.diagonal > 0)) throw Error("section HEAD: diagonal " + formatNumber(h.diagonal) + " is not positive");
  h.numBlocks = r.u32();
  if (h.numBlocks != 1)
    throw Error("section HEAD: " + std::to_string(h.numBlocks) +
                " spatial blocks; this reader decodes files with one block");
  const size_t numFields = size_t(r.varint(4096, "array count"));
  for (size_t k = 0; k < numFields; ++k) {
    FieldInfo f;
    f.name = r.string();
    const std::string where = "section HEAD: array " + std::to_string(k) + " (" + quoteName(f.name) + ")";
    const uint8_t assoc = r.u8(), type = r.u8();
    if (assoc > 1 || type > uint8_t(ValueType::Float64)) throw Error(where + ": unknown association or type");
    f.association = Association(assoc);
    f.type = ValueType(type);
    f.components = int32_t(r.varint(1024, "array components"));
    if (f.components < 1 || f.name.empty()) throw Error(where + ": no name or no components");
    const uint8_t mode = r.u8();
    if (mode > uint8_t(FieldMode::BitsPerValue)) throw Error(where + ": unknown coding mode");
    f.coding.mode = FieldMode(mode);
    f.coding.target = r.finite("array target");
    for (const FieldInfo& g : h.fields)
      if (g.name == f.name && g.association == f.association) throw Error(where + ": listed twice");
    h.fields.push_back(std::move(f));
  }
  return h;
}

namespace {

// Truncation-point errors are bounds the reader promises, so the points
// below the stored frame are kept rounded *up* to bfloat16 (the upper half
// of the float32, 0.8 % relative step): a stored bound is never below the
// measured error, and such a point costs 6 instead of 12 bytes.  The last
// point (the whole stored frame, what an error-target encoder aimed at)
// keeps its float32 errors.
uint16_t boundUp(float x) {
  uint32_t b;
  std::memcpy(&b, &x, 4);
  if (x > 0 && (b & 0xffffu) != 0 && (b >> 16) < 0x7f7fu) b += 0x10000u;
  return uint16_t(b >> 16);
}

float fromBound(uint16_t h) {
  const uint32_t b = uint32_t(h) << 16;
  float x;
  std::memcpy(&x, &b, 4);
  return x;
}

// The one segment of a format 3 or 4 file: what HEAD says.
SegmentRecord headSegment(const SequenceHeader& h) {
  SegmentRecord s;
  s.numPoints = h.numPoints;
  s.numCells = h.numCells;
  for (int k = 0; k < 3; ++k) s.boundsMin[k] = h.boundsMin[k], s.boundsMax[k] = h.boundsMax[k];
  s.diagonal = h.diagonal;
  return s;
}

std::vector<SegmentRecord> decodeSegmentTable(ByteReader& r, size_t numFrames, uint64_t fileSize,
                                              const SequenceHeader& h) {
  // An entry takes at least 64 bytes; a segment holds at least one frame.
  const size_t count = size_t(r.varint(std::min<uint64_t>(numFrames, std::max<size_t>(1, r.remaining() / 64)), "segment count"));
  if (count == 0) throw Error("section INDX: no segments");
  std::vector<SegmentRecord> segments(count);
  int64_t first = 0;
  for (size_t k = 0; k < count; ++k) {
    SegmentRecord& s = segments[k];
    const std::string where = "section INDX: segment " + std::to_string(k);
    const uint64_t step = r.varint(numFrames, "segment start");
    if ((k == 0) != (step == 0) || uint64_t(first) + step >= numFrames)
      throw Error(where + ": first frame " + std::to_string(uint64_t(first) + step) +
                  (k == 0 ? " (the first segment starts at frame 0)" : " out of order or past the last frame"));
    first += int64_t(step);
    s.firstFrame = first;
    s.numPoints = r.varint(uint64_t(1) << 30, "segment point count");
    s.numCells = r.varint(uint64_t(1) << 32, "segment cell count");
    if (s.numPoints == 0) throw Error(where + ": no points");
    for (int c = 0; c < 3; ++c) s.boundsMin[c] = r.finite("segment bounds");
    for (int c = 0; c < 3; ++c) s.boundsMax[c] = r.finite("segment bounds");
    s.diagonal = r.finite("segment diagonal");
    if (!(s.diagonal > 0)) throw Error(where + ": diagonal " + formatNumber(s.diagonal) + " is not positive");
    s.staticOffset = r.varint(fileSize, "STAT offset");
    s.staticChecksum = r.u32();
  }
  // HEAD describes the first segment too (it is the whole file for a
  // reader of the counts alone): the two must agree.
  const SegmentRecord& s0 = segments[0];
  bool same = s0.numPoints == h.numPoints && s0.numCells == h.numCells && s0.diagonal == h.diagonal;
  for (int c = 0; c < 3; ++c) same = same && s0.boundsMin[c] == h.boundsMin[c] && s0.boundsMax[c] == h.boundsMax[c];
  if (!same) throw Error("section INDX: segment 0 does not match HEAD (file corrupted)");
  return segments;
}

} // namespace

std::vector<uint8_t> encodeIndex(const std::vector<FrameRecord>& frames, const std::vector<SegmentRecord>& segments) {
  // Sizes and offsets as varints (offsets relative to the previous frame's),
  // truncation cuts as ascending deltas: the index is read whole at open,
  // and on small meshes its bytes are a visible share of the file.
  ByteWriter w;
  w.varint(frames.size());
  // The segment table (format 5): a reader knows every segment's counts and
  // where its static part is without reading any STAT.
  w.varint(segments.size());
  int64_t previousFirst = 0;
  for (const SegmentRecord& s : segments) {
    w.varint(uint64_t(s.firstFrame - previousFirst));
    previousFirst = s.firstFrame;
    w.varint(s.numPoints);
    w.varint(s.numCells);
    for (int k = 0; k < 3; ++k) w.f64(s.boundsMin[k]);
    for (int k = 0; k < 3; ++k) w.f64(s.boundsMax[k]);
    w.f64(s.diagonal);
    w.varint(s.staticOffset);
    w.u32(s.staticChecksum);
  }
  uint64_t previousOffset = 0;
  for (const FrameRecord& f : frames) {
    w.f64(f.time);
    w.varint(f.offset - previousOffset);
    previousOffset = f.offset;
    w.varint(f.payloadSize);
    w.varint(f.geometryBytes);
    w.u8(uint8_t(f.type));
    w.varint(uint64_t(f.reference + 1));
    w.f64(f.maxAbs);
    w.f32(f.spread);
    w.varint(f.referenceBytes);
    w.varint(f.table.size());
    uint32_t previousCut = 0;
    for (const TruncationPoint& t : f.table) {
      w.varint(t.bytes - previousCut);
      previousCut = t.bytes;
      if (&t == &f.table.back()) {  // the stored frame's own errors: exact
        w.f32(t.rmse);
        w.f32(t.maxError);
      } else {
        w.u16(boundUp(t.rmse));
        w.u16(boundUp(t.maxError));
      }
    }
    w.u32(f.geometryCrc);
    w.u32(f.coefficientChecksum);
    for (const FieldEntry& e : f.fields) {
      w.u8(uint8_t(e.kind));
      if (e.kind == FieldEntry::Unchanged) continue;
      w.varint(e.size);
      w.u32(e.crc);
      if (!e.lossy()) continue;
      w.f64(e.scale);
      if (e.hierarchical()) w.varint(e.maxQ);
      if (e.kind == FieldEntry::HierarchicalPredicted) w.u8(e.weight);
      w.f32(e.range);
      w.f32(e.bound);  // already rounded up by the encoder
      w.u16(boundUp(e.maxError));
      w.u16(boundUp(e.rmse));
    }
  }
  return std::move(w.bytes());
}

std::vector<FrameRecord> decodeIndex(const uint8_t* data, size_t size, uint64_t fileSize, const SequenceHeader& h,
                                     std::vector<SegmentRecord>& segments) {
  ByteReader r(data, size, "section INDX");
  // Each entry takes at least 27 bytes, which bounds the count.
  const size_t n = size_t(r.varint(size / 27 + 1, "frame count"));
  std::vector<FrameRecord> frames(n);
  const bool checksums = h.major >= 4;
  segments = h.major >= 5 ? decodeSegmentTable(r, n, fileSize, h) : std::vector<SegmentRecord>{headSegment(h)};
  if (h.major == 4) segments[0].staticChecksum = r.u32();
  // segmentStart[i]: frame i is the first of a segment (an I-frame whose
  // arrays refer to nothing earlier).
  std::vector<bool> segmentStart(n, false);
  for (const SegmentRecord& s : segments)
    if (size_t(s.firstFrame) < n) segmentStart[size_t(s.firstFrame)] = true;
  uint64_t previousOffset = 0;
  for (size_t i = 0; i < n; ++i) {
    FrameRecord& f = frames[i];
    const std::string where = "section INDX: frame " + std::to_string(i);
    f.time = r.finite("time value");
    const uint64_t delta = r.varint(fileSize, "frame offset");
    if (delta > fileSize - previousOffset) throw Error(where + ": points outside the file");
    f.offset = previousOffset + delta;
    previousOffset = f.offset;
    f.payloadSize = r.varint(fileSize - f.offset, "frame size");
    f.geometryBytes = uint32_t(r.varint(std::min<uint64_t>(f.payloadSize, UINT32_MAX), "geometry size"));
    const uint8_t type = r.u8();
    if (type > 1) throw Error(where + ": unknown frame type");
    f.type = FrameType(type);
    f.reference = int64_t(r.varint(i, "reference")) - 1;
    if ((f.type == FrameType::P) != (f.reference >= 0) || (f.reference >= 0 && size_t(f.reference) != i - 1))
      throw Error(where + ": inconsistent reference");
    if (segmentStart[i] && f.type != FrameType::I) throw Error(where + ": a segment starts with a P-frame");
    f.maxAbs = r.finite("coefficient scale");
    if (f.maxAbs < 0) throw Error(where + ": negative coefficient scale");
    f.spread = r.f32();
    if (!std::isfinite(f.spread) || f.spread < 0) throw Error(where + ": bad frame spread");
    f.referenceBytes = uint32_t(r.varint(f.geometryBytes, "reference cut"));
    // Ascending cuts, the last one the whole stored stream: the encoder
    // writes exactly that, and the budget search relies on it.
    const size_t t = size_t(r.varint(65, "truncation table size"));
    if (t == 0) throw Error(where + ": empty truncation table");
    f.table.resize(t);
    uint32_t cut = 0;
    for (auto& p : f.table) {
      const uint64_t step = r.varint(f.geometryBytes - cut, "truncation cut");
      if (step == 0 && &p != &f.table.front()) throw Error(where + ": truncation cuts not ascending");
      cut += uint32_t(step);
      p.bytes = cut;
      const bool last = &p == &f.table.back();
      p.rmse = last ? r.f32() : fromBound(r.u16());
      p.maxError = last ? r.f32() : fromBound(r.u16());
      if (!std::isfinite(p.rmse) || !std::isfinite(p.maxError) || p.rmse < 0 || p.maxError < 0)
        throw Error(where + ": bad truncation table");
    }
    if (f.table.back().bytes != f.geometryBytes) throw Error(where + ": truncation table does not end at the stored size");
    f.geometryCrc = r.u32();
    if (checksums) f.coefficientChecksum = r.u32();
    uint64_t fieldBytes = 0;
    f.fields.resize(h.fields.size());
    for (size_t k = 0; k < h.fields.size(); ++k) {
      FieldEntry& e = f.fields[k];
      const FieldInfo& info = h.fields[k];
      const std::string at = where + ", array " + quoteName(info.name);
      const uint8_t kind = r.u8();
      if (kind > FieldEntry::HierarchicalPredicted) throw Error(at + ": unknown entry kind");
      e.kind = FieldEntry::Kind(kind);
      if (segmentStart[i] && (e.kind == FieldEntry::Unchanged || e.predicted()))
        throw Error(at + ": the first frame of a segment refers to an earlier one");
      if (e.lossy() && (!isFloatingPoint(info.type) || e.pointKind() != (info.association == Association::Point)))
        throw Error(at + ": entry kind does not fit the array");
      if (e.lossy() && info.coding.mode == FieldMode::Lossless) throw Error(at + ": lossy entry for a lossless array");
      if (e.kind == FieldEntry::Unchanged) continue;
      e.size = uint32_t(r.varint(std::min<uint64_t>(f.payloadSize, UINT32_MAX), "array size"));
      fieldBytes += e.size;
      e.crc = r.u32();
      if (!e.lossy()) continue;
      e.scale = r.finite("array scale");
      if (e.hierarchical()) e.maxQ = r.varint(uint64_t(1) << 52, "array quantizer range");
      if (e.kind == FieldEntry::HierarchicalPredicted) {
        e.weight = r.u8();
        if (e.weight > format::kTemporalWeightOne) throw Error(at + ": bad temporal weight");
      }
      e.range = r.f32();
      e.bound = r.f32();
      e.maxError = fromBound(r.u16());
      e.rmse = fromBound(r.u16());
      for (float v : {e.range, e.bound, e.maxError, e.rmse})
        if (!std::isfinite(v) || v < 0) throw Error(at + ": bad error bound");
      if (e.scale < 0 || (!e.wavelet() && !(e.scale > 0))) throw Error(at + ": bad scale");
    }
    if (uint64_t(f.geometryBytes) + fieldBytes != f.payloadSize)
      throw Error(where + ": array sizes do not add up to the frame's size");
    if (i > 0 && !(f.time > frames[i - 1].time)) throw Error(where + ": time values not increasing");
  }
  if (r.remaining() != 0) throw Error("section INDX: trailing bytes");
  // Each STAT lies before its segment's first frame and after the previous
  // segment's last one (the writer streams them in that order).
  for (size_t k = 1; k < segments.size(); ++k) {
    const SegmentRecord& s = segments[k];
    const FrameRecord& first = frames[size_t(s.firstFrame)];
    const FrameRecord& last = frames[size_t(s.firstFrame) - 1];
    if (!(s.staticOffset > last.offset + last.payloadSize && s.staticOffset < first.offset))
      throw Error("section INDX: segment " + std::to_string(k) + ": its STAT offset " + std::to_string(s.staticOffset) +
                  " does not lie between its frames and the previous segment's");
  }
  return frames;
}

} // namespace awc
