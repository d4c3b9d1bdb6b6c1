// The INDX payload: the frame index (per frame time, offsets, sizes,
// truncation table, CRCs, checksums, array entries), written and read with
// every check a reader makes before it allocates (docs/FORMAT.md section
// 6).  The header is SequenceHeader.cpp.
#include "container/AwcFile.h"

#include "container/ByteStream.h"
#include "container/FormatConstants.h"
#include "container/IndexErrors.h"
#include "sequence/PredictionStructure.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace awc {

namespace {

constexpr int64_t kZeroScale = 4096;  // the exponent that stands for a scale of 0 (an all-zero frame)

// Frame flags (format 6).
enum : uint8_t {
  kTimeExplicit = 1,     // time as float64 (else XOR with the prediction, a varint)
  kPFrame = 2,           // P-frame on the previous frame
  kReferenceCut = 4,     // a reference cut below the stored size follows
  kOwnAnchor = 8,        // the cut series has its own anchor (else the stored size)
  kOffsetJump = 16,      // the section does not follow the previous frame's
  kSecondOrder = 32,     // a predictor mask follows (ReferenceStore.h: P second order, B single references)
  kBFrame = 64,          // format 7: a B-frame (PredictionStructure.h)
  kTimePredicted = 128,  // format 9: the time is exactly the prediction (no residual)
  kFrameFlagsKnown6 = 63,
  kFrameFlagsKnown7 = 127,
  kFrameFlagsKnown = 255,
};

// The time predicted from the two before (exact for evenly spaced steps in
// most cases; the residual is coded as the XOR of the bit patterns).
uint64_t timeBits(double t) {
  uint64_t b;
  std::memcpy(&b, &t, 8);
  return b;
}
double predictedTime(const std::vector<FrameRecord>& frames, size_t i) {
  return i >= 2 ? frames[i - 1].time + (frames[i - 1].time - frames[i - 2].time) : 0.0;
}

// The cuts of a format 6 truncation series below `stored`, ascending.
std::vector<uint32_t> seriesCuts(uint64_t anchor, uint64_t first, uint64_t count) {
  std::vector<uint32_t> cuts;
  uint64_t c = anchor;
  for (uint64_t k = 0; k < first + count; ++k, c = format::nextTruncationCut(c))
    if (k >= first) cuts.push_back(uint32_t(c));
  std::reverse(cuts.begin(), cuts.end());
  return cuts;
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
  uint64_t expectedOffset = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    // The cuts below the stored size: the series, and the reference cut's
    // own entry where it is not a member.
    const TruncationPoint& stored = f.table.back();
    const bool ownReference = f.referenceBytes < f.geometryBytes;
    const uint64_t anchor = f.tableAnchor ? f.tableAnchor : f.geometryBytes;
    std::vector<const TruncationPoint*> series;
    for (size_t k = 0; k + 1 < f.table.size(); ++k) series.push_back(&f.table[k]);
    auto isSeries = [&](const std::vector<const TruncationPoint*>& v) {
      const std::vector<uint32_t> e = seriesCuts(anchor, f.tableFirst, v.size());
      for (size_t k = 0; k < v.size(); ++k)
        if (v[k]->bytes != e[k] || e[k] == 0) return false;
      return true;
    };
    const TruncationPoint* referencePoint = nullptr;
    if (!isSeries(series)) {
      auto at = std::find_if(series.begin(), series.end(),
                             [&](const TruncationPoint* t) { return t->bytes == f.referenceBytes; });
      if (ownReference && at != series.end()) referencePoint = *at, series.erase(at);
      if (!referencePoint || !isSeries(series))
        throw Error("encoder: frame " + std::to_string(i) + ": the truncation table is not a series from its anchor");
    }
    if (fromBound(boundDown(f.spread)) != f.spread)
      throw Error("encoder: frame " + std::to_string(i) + ": spread not rounded to bfloat16");
    uint8_t flags = 0;
    const uint64_t tx = timeBits(f.time) ^ timeBits(predictedTime(frames, i));
    if (i < 2 || tx >= (uint64_t(1) << 42)) flags |= kTimeExplicit;
    else if (tx == 0) flags |= kTimePredicted;  // evenly spaced steps
    if (f.type == FrameType::P) flags |= kPFrame;
    if (f.type == FrameType::B) flags |= kBFrame;
    if (ownReference) flags |= kReferenceCut;
    if (f.tableAnchor && f.tableAnchor != f.geometryBytes) flags |= kOwnAnchor;
    if (f.offset != expectedOffset) flags |= kOffsetJump;
    if (f.predictorMask || f.parametricMask) flags |= kSecondOrder;
    w.u8(flags);
    if (flags & kTimeExplicit) w.f64(f.time);
    else if (!(flags & kTimePredicted)) w.varint(tx);
    if (flags & kOffsetJump) w.varint(f.offset - expectedOffset);
    expectedOffset = f.offset + f.payloadSize + 16;  // tag, length, payload, CRC
    w.varint(f.geometryBytes);
    // Format 11: an I-frame's mask is its parametric levels; a P-frame's
    // its second-order parts in the low 32 bits and its parametric levels
    // in the high ones (the same bytes as before where it has none).
    if (flags & kSecondOrder)
      w.varint(f.type == FrameType::I   ? uint64_t(f.parametricMask)
               : f.type == FrameType::P ? uint64_t(f.predictorMask) | uint64_t(f.parametricMask) << 32
                                        : uint64_t(f.predictorMask));
    // A power of two (or 0): its exponent.
    int e = 0;
    const double m = std::frexp(f.maxAbs, &e);  // maxAbs = 0.5 * 2^e
    if (f.maxAbs != 0 && m != 0.5) throw Error("encoder: frame " + std::to_string(i) + ": coefficient scale is not a power of two");
    w.svarint(f.maxAbs == 0 ? kZeroScale : e - 1);
    w.u16(boundDown(f.spread));
    if (ownReference) w.varint(f.referenceBytes);
    if (flags & kOwnAnchor) w.varint(f.tableAnchor);
    w.varint(f.tableFirst);
    w.varint(series.size());
    w.f32(stored.rmse);
    // Format 7: the stored frame's max error as a step above its RMSE (a
    // bound, at most 4.4 % high; float32 before).
    unsigned storedMaxCode = 0;
    putError(w, stored.maxError, stored.rmse, &storedMaxCode);
    // Each point's rmse above the stored rmse, its max above its own rmse
    // bound (format 9: the series as differences, IndexErrors.h).
    putTruncationPoints(w, series, stored.rmse, storedMaxCode);
    if (referencePoint) putError(w, referencePoint->maxError, putError(w, referencePoint->rmse, stored.rmse));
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

// A format 6 frame entry up to its arrays (FORMAT.md section 6).
void decodeFrameEntry(ByteReader& r, std::vector<FrameRecord>& frames, size_t i, uint64_t fileSize,
                      uint64_t expectedOffset, uint16_t major, const std::string& where) {
  FrameRecord& f = frames[i];
  const uint8_t flags = r.u8();
  if (flags & ~(major >= 9 ? kFrameFlagsKnown : major >= 7 ? kFrameFlagsKnown7 : kFrameFlagsKnown6))
    throw Error(where + ": unknown frame flags");
  if ((flags & kTimePredicted) && ((flags & kTimeExplicit) || i < 2))
    throw Error(where + ": a predicted time with an explicit one, or for a first frame");
  if ((flags & kPFrame) && (flags & kBFrame)) throw Error(where + ": both a P- and a B-frame");
  if (i < 2 && !(flags & kTimeExplicit)) throw Error(where + ": the time of a first frame is not predicted");
  if (flags & kTimeExplicit) {
    f.time = r.finite("time value");
  } else {
    const uint64_t x = flags & kTimePredicted ? 0 : r.varint(uint64_t(1) << 42, "time residual");
    const uint64_t b = timeBits(predictedTime(frames, i)) ^ x;
    std::memcpy(&f.time, &b, 8);
    if (!std::isfinite(f.time)) throw Error(where + ": time value is not finite");
  }
  uint64_t jump = 0;
  if (flags & kOffsetJump) jump = r.varint(fileSize, "frame offset");
  if (expectedOffset > fileSize || jump > fileSize - expectedOffset) throw Error(where + ": points outside the file");
  f.offset = expectedOffset + jump;
  f.geometryBytes = uint32_t(r.varint(std::min<uint64_t>(fileSize - f.offset, UINT32_MAX), "geometry size"));
  f.type = flags & kPFrame ? FrameType::P : flags & kBFrame ? FrameType::B : FrameType::I;
  f.reference = f.type == FrameType::P ? int64_t(i) - 1 : -1;
  if (f.type != FrameType::I && i == 0) throw Error(where + ": inconsistent reference");
  if (flags & kSecondOrder) {
    // Two frames before it on the chain: the previous one is a P-frame
    // (format 7 checks the references against the prediction structure).
    // Format 7: a B-frame's mask picks a single reference per part.
    // Format 11: an I-frame's is the levels predicted from M_par's details
    // (never the base, bit 0); a P-frame's carries them in its high 32 bits.
    if (f.type == FrameType::I && major < 11)
      throw Error(where + ": an I-frame with a predictor mask (format " + std::to_string(major) + " has none)");
    const uint64_t mask = r.varint(f.type == FrameType::P && major >= 11 ? UINT64_MAX : UINT32_MAX, "predictor mask");
    if (f.type == FrameType::I) f.parametricMask = uint32_t(mask);
    else f.predictorMask = uint32_t(mask);
    if (f.type == FrameType::P) f.parametricMask = uint32_t(mask >> 32);
    if (f.parametricMask & 1u) throw Error(where + ": a parametric mask naming the base");
    if (mask == 0 && f.type == FrameType::I) throw Error(where + ": an empty predictor mask");
    if (mask == 0 || (major < 7 && (f.type != FrameType::P || frames[i - 1].type != FrameType::P)))
      throw Error(where + ": a second-order predictor without two earlier frames on its chain");
  }
  const int64_t e = r.svarint();
  if (e == kZeroScale) f.maxAbs = 0;
  else if (e < -1074 || e > 1023) throw Error(where + ": bad coefficient scale");
  else f.maxAbs = std::ldexp(1.0, int(e));
  f.spread = fromBound(r.u16());
  if (!std::isfinite(f.spread) || f.spread < 0) throw Error(where + ": bad frame spread");
  f.referenceBytes = f.geometryBytes;
  if (flags & kReferenceCut) {
    f.referenceBytes = uint32_t(r.varint(f.geometryBytes, "reference cut"));
    if (f.referenceBytes >= f.geometryBytes) throw Error(where + ": reference cut not below the stored size");
  }
  f.tableAnchor = flags & kOwnAnchor ? uint32_t(r.varint(UINT32_MAX, "truncation anchor")) : f.geometryBytes;
  f.tableFirst = uint32_t(r.varint(64, "truncation series start"));
  const size_t count = size_t(r.varint(64, "truncation table size"));
  const std::vector<uint32_t> cuts = seriesCuts(f.tableAnchor, f.tableFirst, count);
  for (size_t k = 0; k < cuts.size(); ++k)
    if (cuts[k] == 0 || cuts[k] >= f.geometryBytes || (k > 0 && cuts[k] <= cuts[k - 1]))
      throw Error(where + ": bad truncation table");
  TruncationPoint stored;
  stored.bytes = f.geometryBytes;
  stored.rmse = r.f32();
  unsigned storedMaxCode = 0;
  stored.maxError = major >= 7 ? getError(r, stored.rmse, &storedMaxCode) : r.f32();
  auto point = [&](uint32_t bytes) {
    TruncationPoint t;
    t.bytes = bytes;
    t.rmse = getError(r, stored.rmse);
    t.maxError = getError(r, t.rmse);
    return t;
  };
  f.table.assign(cuts.size(), TruncationPoint{});
  for (size_t k = 0; k < cuts.size(); ++k) f.table[k].bytes = cuts[k];
  getTruncationPoints(r, f.table, stored.rmse, storedMaxCode, major);
  const bool ownReference = f.referenceBytes < f.geometryBytes &&
                            std::find(cuts.begin(), cuts.end(), f.referenceBytes) == cuts.end();
  if (ownReference) {
    const TruncationPoint t = point(f.referenceBytes);
    f.table.insert(std::upper_bound(f.table.begin(), f.table.end(), t,
                                    [](const TruncationPoint& a, const TruncationPoint& b) { return a.bytes < b.bytes; }),
                   t);
  }
  f.table.push_back(stored);
  for (const TruncationPoint& p : f.table)
    if (!std::isfinite(p.rmse) || !std::isfinite(p.maxError) || p.rmse < 0 || p.maxError < 0)
      throw Error(where + ": bad truncation table");
  f.geometryCrc = r.u32();
  f.coefficientChecksum = r.u32();
}

std::vector<FrameRecord> decodeIndex(const uint8_t* data, size_t size, uint64_t fileSize, const SequenceHeader& h,
                                     std::vector<SegmentRecord>& segments) {
  ByteReader r(data, size, "section INDX");
  // Each entry takes at least 27 bytes (format 6: 20), which bounds the count.
  const size_t n = size_t(r.varint(size / (h.major >= 6 ? 20 : 27) + 1, "frame count"));
  std::vector<FrameRecord> frames(n);
  const bool checksums = h.major >= 4;
  segments = h.major >= 5 ? decodeSegmentTable(r, n, fileSize, h) : std::vector<SegmentRecord>{headSegment(h)};
  if (h.major == 4) segments[0].staticChecksum = r.u32();
  // segmentStart[i]: frame i is the first of a segment (an I-frame whose
  // arrays refer to nothing earlier).
  std::vector<bool> segmentStart(n, false);
  for (const SegmentRecord& s : segments)
    if (size_t(s.firstFrame) < n) segmentStart[size_t(s.firstFrame)] = true;
  uint64_t previousOffset = 0, expectedOffset = 0;
  for (size_t i = 0; i < n; ++i) {
    FrameRecord& f = frames[i];
    const std::string where = "section INDX: frame " + std::to_string(i);
    if (h.major >= 6) {
      decodeFrameEntry(r, frames, i, fileSize, expectedOffset, h.major, where);
      if (segmentStart[i] && f.type != FrameType::I)
        throw Error(where + (h.major >= 7 ? ": a segment starts with a P- or B-frame" : ": a segment starts with a P-frame"));
    } else {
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
    }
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
      e.size = uint32_t(r.varint(std::min<uint64_t>(h.major >= 6 ? fileSize - f.offset : f.payloadSize, UINT32_MAX), "array size"));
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
    if (h.major >= 6) {  // the payload is the geometry stream and the arrays' bytes
      f.payloadSize = uint64_t(f.geometryBytes) + fieldBytes;
      if (f.payloadSize > fileSize - f.offset) throw Error(where + ": extends past the end of the file");
      expectedOffset = f.offset + f.payloadSize + 16;
    }
    if (uint64_t(f.geometryBytes) + fieldBytes != f.payloadSize)
      throw Error(where + ": array sizes do not add up to the frame's size");
    if (i > 0 && !(f.time > frames[i - 1].time)) throw Error(where + ": time values not increasing");
  }
  if (r.remaining() != 0) throw Error("section INDX: trailing bytes");
  // Format 7: every frame's type is what the prediction structure of the
  // header's options gives it, and its references follow from that.
  if (h.major >= 7)
    for (size_t k = 0; k < segments.size(); ++k) {
      const int64_t first = segments[k].firstFrame;
      const int64_t end = k + 1 < segments.size() ? segments[k + 1].firstFrame : int64_t(n);
      const PredictionStructure ps(h.options, first, end);
      for (int64_t i = first; i < end; ++i) {
        FrameRecord& f = frames[size_t(i)];
        const FrameRole role = ps.role(i);
        if (role.type != f.type)
          throw Error("section INDX: frame " + std::to_string(i) + " is stored as a" +
                      (f.type == FrameType::I ? "n I" : f.type == FrameType::P ? " P" : " B") +
                      "-frame where the file's group size and keyframe interval place a" +
                      (role.type == FrameType::I ? "n I" : role.type == FrameType::P ? " P" : " B") + "-frame");
        f.reference = role.ref0;
        if (f.predictorMask && f.type == FrameType::P && frames[size_t(role.ref0)].type != FrameType::P)
          throw Error("section INDX: frame " + std::to_string(i) +
                      ": a second-order predictor without two earlier frames on its chain");
      }
    }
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
