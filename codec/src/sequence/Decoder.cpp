// Decoder: lazy static part, budget -> byte cut per frame, and the decoded
// references kept between calls.
#include "awc/Decoder.h"

#include "container/AwcFile.h"
#include "container/ByteStream.h"
#include "sequence/FieldCoder.h"
#include "transform/FieldTransform.h"
#include "transform/ParametricGeometry.h"
#include "sequence/DecoderSegment.h"
#include "sequence/RateControl.h"
#include "sequence/PredictionStructure.h"
#include "sequence/ReferenceStore.h"
#include "sequence/SequenceModel.h"
#include "entropy/StaticCodec.h"
#include "container/StaticPart.h"
#include "entropy/BitplaneCoder.h"
#include "container/ValueChecksum.h"
#include "parallel/WorkPool.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <string>

namespace awc {

struct Decoder::Impl {
  std::unique_ptr<AwcFileReader> file;
  std::vector<double> times;
  // The segment being decoded (seg), and the ones decoded before it, most
  // recent first (held): scrubbing across mesh changes decodes a static
  // part once.  Held segments are kept while they hold at most
  // kHeldPoints vertices together, and always the last one (a tear of a
  // small cloth keeps every segment, a million-vertex run the last two:
  // a held segment keeps its whole model, stencils and local frames).
  static constexpr uint64_t kHeldPoints = 500000;
  static constexpr size_t kMaxHeld = 64;
  std::unique_ptr<DecoderSegment> seg;
  std::vector<std::unique_ptr<DecoderSegment>> held;
  // Per field the first frame of the chain each frame needs; the selection
  // and the budgets.
  std::vector<std::vector<int32_t>> chainStart;  // [field][frame]
  std::vector<bool> selected;
  std::vector<double> fieldBudget;
  std::vector<uint8_t> payload;
  // The next frame's stream, decoded while this frame is synthesized
  // (playback asks for i + 1 after i, at the same budget); used only when
  // the next call matches, discarded otherwise.
  struct Prefetched {
    int64_t frame = -1;
    Budget budget;
    std::vector<uint8_t> payload;
    std::vector<double> values, chainValues;
  } next;

  const SequenceHeader& header() const { return file->header(); }
  const FrameRecord& record(int64_t i) const { return file->frames()[size_t(i)]; }
  const SegmentRecord& segmentRecord(int64_t i) const { return file->segments()[file->segmentOf(size_t(i))]; }
  bool sameSegment(int64_t i, int64_t j) const { return file->segmentOf(size_t(i)) == file->segmentOf(size_t(j)); }

  void requireOpen() const {
    if (!file) throw Error("decoder: no file open");
  }

  // Makes frame i's segment the current one (decoding its static part on
  // first use).
  DecoderSegment& segmentFor(int64_t i) {
    const size_t k = file->segmentOf(size_t(i));
    if (seg && seg->index == k) return *seg;
    next.frame = -1;
    auto found = std::find_if(held.begin(), held.end(), [&](const auto& h) { return h->index == k; });
    std::unique_ptr<DecoderSegment> current;
    if (found != held.end()) {
      current = std::move(*found);
      held.erase(found);
    } else {
      const DecoderSegment* previous = seg && seg->index + 1 == k ? seg.get() : nullptr;
      for (const auto& h : held)
        if (h->index + 1 == k) previous = h.get();
      current = DecoderSegment::load(*file, k, previous);
    }
    if (seg) held.insert(held.begin(), std::move(seg));
    seg = std::move(current);
    uint64_t points = 0;
    size_t keep = 0;
    while (keep < held.size() && keep < kMaxHeld &&
           (keep == 0 || points + held[keep]->model.mesh.numVertices() <= kHeldPoints))
      points += uint64_t(held[keep++]->model.mesh.numVertices());
    held.resize(keep);
    return *seg;
  }

  // "section FRAM of time step i (t = ...): point array 'v'": the part of a
  // message after the file name (AwcFileReader adds the name to its own).
  std::string fieldPart(int64_t i, size_t k) const {
    return sectionOf(i) + ": " + describeArray(header().fields[k]);
  }

  // Brings field k's chain to frame i (in the current segment): on from
  // where it is when that lies on the way at the same budget, else from the
  // entry that starts frame i's chain (an I-frame or lossless entry; every
  // segment's first frame is one).  `read` serializes file access.
  template <class Read>
  void decodeField(size_t k, int64_t i, Read read) {
    DecoderSegment::FieldChain& c = seg->fieldChains[k];
    const double b = fieldBudget[k];
    const int64_t start = chainStart[k][size_t(i)];
    int64_t from = start;
    if (c.at >= start && c.at <= i && c.budget == b && c.decoder.ready()) from = c.at + 1;
    else c.decoder.reset();
    c.at = -1;  // stays invalid if anything below throws
    const FieldInfo& f = header().fields[k];
    const SegmentRecord& sr = segmentRecord(i);
    const size_t count = size_t(f.association == Association::Point ? sr.numPoints : sr.numCells) * size_t(f.components);
    for (int64_t j = from; j <= i; ++j) {
      const FrameRecord& r = record(j);
      const FieldEntry& e = r.fields[k];
      const std::string part = fieldPart(j, k);
      if (e.kind != FieldEntry::Unchanged) read([&] { file->readFramePart(size_t(j), r.fieldOffset(k), e.size, e.crc, c.bytes, part); });
      const size_t cut = e.embedded() && b > 0 ? std::min<size_t>(e.size, budgetBytes(b, count)) : size_t(e.size);
      c.decoder.apply(e, c.bytes.data(), cut, file->path() + ": " + part);
    }
    c.at = i;
    c.budget = b;
  }

  size_t cutFor(int64_t i, const Budget& b) const {
    const FrameRecord& r = record(i);
    const SegmentRecord& sr = segmentRecord(i);
    const double d = header().diagonal;  // the file's unit: the first frame's diagonal
    auto firstMeeting = [&](auto ok) -> size_t {
      for (const TruncationPoint& t : r.table)
        if (ok(t)) return t.bytes;
      return r.geometryBytes;
    };
    switch (b.kind) {
    case Budget::Full: return r.geometryBytes;
    case Budget::BitsPerVertex: return std::min<size_t>(r.geometryBytes, budgetBytes(b.value, sr.numPoints));
    case Budget::RelativeRmse: return firstMeeting([&](const TruncationPoint& t) { return t.rmse <= b.value * d; });
    case Budget::MaxError: return firstMeeting([&](const TruncationPoint& t) { return t.maxError <= b.value * d; });
    case Budget::KGError: return firstMeeting([&](const TruncationPoint& t) { return kgPercent(t.rmse, r.spread) <= b.value; });
    }
    return r.geometryBytes;
  }

  // The cut of frame j that the next frame's reference is built from.  A
  // bit budget reads at most that many bits of every frame, so below the
  // reference budget the chain drifts (DESIGN 2.4).  An error target is
  // answered from the truncation tables, which the encoder measured against
  // the full reference, so its chain always uses the reference cut.
  size_t chainCutFor(int64_t j, const Budget& b) const {
    const size_t ref = record(j).referenceBytes;
    return b.kind == Budget::Full || b.kind == Budget::BitsPerVertex ? std::min(cutFor(j, b), ref) : ref;
  }

  std::string sectionOf(int64_t i) const { return "section FRAM of " + describeStep(i, record(i).time); }
  std::string frameWhere(int64_t i) const { return file->path() + ": " + sectionOf(i); }

  // Values decoded from frame j's whole stored stream must hash to the
  // index's checksum (format 4): this catches a payload altered together
  // with its CRCs, and any disagreement of encoder and decoder.
  void checkCoefficients(int64_t j, size_t cut, const double* v) const {
    const FrameRecord& r = record(j);
    if (!file->hasValueChecksums() || cut < r.geometryBytes) return;
    if (valueChecksum(v, seg->model.numCoefficients()) != r.coefficientChecksum)
      throw Error(frameWhere(j) + ": decoded coefficients do not match the index checksum (file corrupted)");
  }

  // Decodes frame i's stream (in the current segment): values at the
  // display cut, chainValues at the chain cut, in one pass over the bytes
  // both need.
  void decodeStreamInto(int64_t i, size_t cut, size_t chainCut, std::vector<uint8_t>& payload,
                        std::vector<double>& values, std::vector<double>& chainValues) const {
    const FrameRecord& r = record(i);
    const SequenceModel& model = seg->model;
    readGeometry(i, payload);
    values.resize(model.numCoefficients());
    chainValues.resize(model.numCoefficients());
    const size_t end = std::min(std::max(cut, chainCut), size_t(r.geometryBytes));
    if (cut == chainCut) {  // the usual case: one decode serves both
      BitplaneDecoder::decode(payload.data(), end, r.maxAbs, model.layout, values.data());
      checkCoefficients(i, end, values.data());
      return;
    }
    std::vector<double>& display = cut == end ? values : chainValues;
    std::vector<double>& other = cut == end ? chainValues : values;
    const size_t otherCut = cut == end ? chainCut : cut;
    BitplaneDecoder::decode(payload.data(), end, r.maxAbs, model.layout, display.data(), {otherCut},
                            [&](size_t, const double* v) { std::copy(v, v + other.size(), other.begin()); });
    checkCoefficients(i, end, display.data());
  }

  void readGeometry(int64_t i, std::vector<uint8_t>& payload) const {
    const FrameRecord& r = record(i);
    file->checkFrameSection(size_t(i));
    file->readFramePart(size_t(i), 0, r.geometryBytes, r.geometryCrc, payload, sectionOf(i) + ": geometry");
  }

  // Which frames frame i (of the current segment) is predicted from: the
  // prediction structure from format 7 on, the stored chain before.
  FrameRole roleOf(int64_t i) const {
    if (file->majorVersion() >= 7) return seg->structure.role(i);
    FrameRole r;
    r.type = record(i).type;
    r.ref0 = record(i).reference;
    return r;
  }
  // The reconstructions frame i's reference is built of (at most three).
  int directReferences(int64_t i, int64_t out[3]) const {
    const FrameRole r = roleOf(i);
    if (r.type == FrameType::I) return 0;
    out[0] = r.ref0;
    if (r.type == FrameType::B) return out[1] = r.ref1, 2;
    if (record(i).predictorMask) return out[1] = roleOf(r.ref0).ref0, 2;
    return 1;
  }
  // References are kept per budget; every budget but a bit budget reads
  // each reference at its reference cut (chainCutFor), so they share one.
  static Budget referenceKey(const Budget& b) { return b.kind == Budget::BitsPerVertex ? b : Budget{}; }

  // Builds frame i's reference from the kept references (present at
  // `key`); returns whether any of them drifted.
  bool predict(int64_t i, const Budget& key) {
    DecoderSegment& g = *seg;
    const FrameRecord& rec = record(i);
    if (rec.predictorMask & ~ReferenceStore::allParts(g.model))
      throw Error(frameWhere(i) + ": the predictor mask names hierarchy levels the segment does not have (file corrupted)");
    const FrameRole r = roleOf(i);
    if (r.type == FrameType::I) {
      g.references.predictIntra(g.model);
      return false;
    }
    auto kept = [&](int64_t j) -> StoredReference& {
      StoredReference* s = g.references.find(j, key);
      if (!s) throw Error(frameWhere(i) + ": internal error: reference frame " + std::to_string(j) + " not decoded");
      s->lastUse = ++g.useClock;
      return *s;
    };
    StoredReference& r0 = kept(r.ref0);
    if (r.type == FrameType::B) {
      StoredReference& r1 = kept(r.ref1);
      g.references.predictB(g.model, r0, r1, interpolationWeight(times[size_t(i)], times[size_t(r.ref0)], times[size_t(r.ref1)]));
      return r0.drift || r1.drift;
    }
    StoredReference* r00 = nullptr;
    double factor = -1;  // the chain's 2 R0 - R00
    if (rec.predictorMask) {
      const int64_t j00 = roleOf(r.ref0).ref0;
      r00 = &kept(j00);
      if (usesGroups(header().options))
        factor = extrapolationFactor(times[size_t(i)], times[size_t(r.ref0)], times[size_t(j00)]);
    }
    g.references.predictP(g.model, r0, r00, rec.predictorMask, factor);
    return r0.drift || (r00 && r00->drift);
  }

  // A new kept reference for frame j at `key`: first drops the least
  // recently used entries beyond the capacity, except those in `keep`
  // (what the frames still to be decoded need, and the current prediction's).
  StoredReference& keepReference(int64_t j, const Budget& key, bool referencesDrift, bool cutDrift,
                                 const std::vector<int64_t>& keep) {
    DecoderSegment& g = *seg;
    while (g.references.entries().size() >= g.referenceCapacity) {
      StoredReference* victim = nullptr;
      for (const auto& e : g.references.entries()) {
        const bool needed = e->budget == key && std::find(keep.begin(), keep.end(), e->frame) != keep.end();
        if (!needed && (!victim || e->lastUse < victim->lastUse)) victim = e.get();
      }
      if (!victim) break;  // all needed: hold one more for now
      g.references.release(victim);
    }
    StoredReference& e = g.references.acquire(j);
    e.budget = key;
    e.referencesDrift = referencesDrift;
    e.drift = referencesDrift || cutDrift;
    e.lastUse = ++g.useClock;
    return e;
  }

  // Decodes into the kept references every frame frame i's reference needs
  // (directly or on the way) that is not kept at budget b, from its
  // keyframe or from what is kept: a chain replays the frames since the
  // keyframe, a hierarchical group the anchors and at most ceil(log2 G)
  // B-frames.  The streams are independent of each other, so they are
  // decoded a few at a time on all threads; only the cheap accumulation
  // into the references is sequential.  Returns the streams decoded.
  static constexpr int64_t kChainBatch = 4;
  std::vector<std::vector<uint8_t>> batchPayload = std::vector<std::vector<uint8_t>>(kChainBatch);
  std::vector<std::vector<double>> batchValues = std::vector<std::vector<double>>(kChainBatch);

  int64_t prepareReferences(int64_t i, const Budget& b) {
    DecoderSegment& g = *seg;
    const Budget key = referenceKey(b);
    auto missing = [&](int64_t j) { return !g.references.find(j, key); };
    // Depth-first, references before the frames predicted from them.
    std::vector<int64_t> order;
    std::vector<std::pair<int64_t, bool>> stack;
    int64_t d[3];
    for (int n = directReferences(i, d), k = 0; k < n; ++k)
      if (missing(d[k])) stack.push_back({d[k], false});
    while (!stack.empty()) {
      auto [j, expanded] = stack.back();
      const bool done = std::find(order.begin(), order.end(), j) != order.end();
      if (done || expanded) {
        stack.pop_back();
        if (!done) order.push_back(j);
        continue;
      }
      stack.back().second = true;
      for (int n = directReferences(j, d), k = 0; k < n; ++k)
        if (missing(d[k]) && std::find(order.begin(), order.end(), d[k]) == order.end()) stack.push_back({d[k], false});
    }
    // What the frames after position t still need.
    auto neededAfter = [&](size_t t) {
      std::vector<int64_t> keep;
      for (size_t u = t; u <= order.size(); ++u) {
        const int n = directReferences(u < order.size() ? order[u] : i, d);
        keep.insert(keep.end(), d, d + n);
      }
      return keep;
    };
    for (size_t j0 = 0; j0 < order.size(); j0 += kChainBatch) {
      const size_t n = std::min<size_t>(order.size() - j0, kChainBatch);
      for (size_t t = 0; t < n; ++t) readGeometry(order[j0 + t], batchPayload[t]);
      std::vector<std::string> errors(n);
      WorkPool::shared().parallelFor(int64_t(n), 1, [&](int64_t t0, int64_t t1) {
        for (int64_t t = t0; t < t1; ++t) {
          const int64_t j = order[j0 + size_t(t)];
          try {
            batchValues[size_t(t)].resize(g.model.numCoefficients());
            const size_t cut = chainCutFor(j, b);
            BitplaneDecoder::decode(batchPayload[size_t(t)].data(), cut, record(j).maxAbs, g.model.layout,
                                    batchValues[size_t(t)].data());
            checkCoefficients(j, cut, batchValues[size_t(t)].data());
          } catch (const std::exception& e) {
            errors[size_t(t)] = e.what();
          }
        }
      });
      for (size_t t = 0; t < n; ++t) {
        const int64_t j = order[j0 + t];
        if (!errors[t].empty()) throw Error(errors[t]);
        const bool drift = predict(j, key);
        StoredReference& e = keepReference(j, key, drift, chainCutFor(j, b) < record(j).referenceBytes, neededAfter(j0 + t));
        g.references.reconstruct(g.model, batchValues[t].data(), e.base.data(), e.det.data());
      }
    }
    return int64_t(order.size());
  }

  void requireFrame(int64_t i, int64_t n) const {
    if (i < 0 || i >= n)
      throw Error(file->path() + ": no time step " + std::to_string(i) + " (the file has " + std::to_string(n) + ")");
  }
};

Decoder::Decoder() : impl_(new Impl) {}
Decoder::~Decoder() = default;

void Decoder::open(const std::string& path) {
  Impl fresh;
  fresh.file.reset(new AwcFileReader(path));
  for (const FrameRecord& r : fresh.file->frames()) fresh.times.push_back(r.time);
  if (fresh.times.empty()) throw Error(path + ": section INDX: the file has no frames");
  const size_t numFields = fresh.file->header().fields.size();
  fresh.selected.assign(numFields, true);
  fresh.fieldBudget.assign(numFields, 0.0);
  fresh.chainStart.assign(numFields, std::vector<int32_t>(fresh.times.size(), 0));
  std::vector<bool> segmentStart(fresh.times.size(), false);
  for (const SegmentRecord& sr : fresh.file->segments()) segmentStart[size_t(sr.firstFrame)] = true;
  for (size_t k = 0; k < numFields; ++k)
    for (size_t i = 0; i < fresh.times.size(); ++i) {
      const bool starts = fresh.file->frames()[i].fields[k].startsChain() || segmentStart[i];
      fresh.chainStart[k][i] = starts ? int32_t(i) : fresh.chainStart[k][i - 1];
    }
  *impl_ = std::move(fresh);
}

int64_t Decoder::numFrames() const { return int64_t(impl_->times.size()); }
int64_t Decoder::numPoints() const {
  impl_->requireOpen();
  return int64_t(impl_->file->segments()[0].numPoints);
}
int64_t Decoder::numCells() const {
  impl_->requireOpen();
  return int64_t(impl_->file->segments()[0].numCells);
}
double Decoder::diagonal() const {
  impl_->requireOpen();
  return impl_->file->segments()[0].diagonal;
}
int64_t Decoder::numSegments() const {
  impl_->requireOpen();
  return int64_t(impl_->file->segments().size());
}
int64_t Decoder::segmentOf(int64_t i) const {
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return int64_t(impl_->file->segmentOf(size_t(i)));
}
SegmentInfo Decoder::segment(int64_t k) const {
  impl_->requireOpen();
  const auto& table = impl_->file->segments();
  if (k < 0 || size_t(k) >= table.size()) throw Error("decoder: no segment " + std::to_string(k));
  const SegmentRecord& sr = table[size_t(k)];
  SegmentInfo info;
  info.firstFrame = sr.firstFrame;
  info.numFrames = (size_t(k) + 1 < table.size() ? table[size_t(k) + 1].firstFrame : numFrames()) - sr.firstFrame;
  info.numPoints = int64_t(sr.numPoints);
  info.numCells = int64_t(sr.numCells);
  info.diagonal = sr.diagonal;
  // The STAT section runs from its offset to the segment's first frame
  // (tag, length and CRC are 16 bytes).
  info.staticBytes = impl_->record(sr.firstFrame).offset - sr.staticOffset - 16;
  if (impl_->file->majorVersion() >= 5) {
    std::vector<uint8_t> stat;
    impl_->file->readStaticPart(size_t(k), stat);
    CellSource cells = CellSource::Coded;
    ParametricSource frame = ParametricSource::Coded;
    peekSources(stat.data(), stat.size(), cells, frame);
    info.inheritedParametricFrame = frame == ParametricSource::Inherited;
    info.editedCells = cells == CellSource::Edited;
  }
  return info;
}
int64_t Decoder::numPoints(int64_t i) const {
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return int64_t(impl_->segmentRecord(i).numPoints);
}
int64_t Decoder::numCells(int64_t i) const {
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return int64_t(impl_->segmentRecord(i).numCells);
}
double Decoder::diagonal(int64_t i) const {
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return impl_->segmentRecord(i).diagonal;
}
const std::vector<double>& Decoder::times() const { return impl_->times; }
const EncoderOptions& Decoder::options() const {
  impl_->requireOpen();
  return impl_->header().options;
}
uint64_t Decoder::fileBytes() const {
  impl_->requireOpen();
  return impl_->file->fileSize();
}
uint64_t Decoder::indexBytes() const {
  impl_->requireOpen();
  return impl_->file->indexBytes();
}
uint16_t Decoder::formatVersion() const {
  impl_->requireOpen();
  return impl_->file->majorVersion();
}
double Decoder::storedBitsPerVertex(int64_t i) const {
  return 8.0 * impl_->record(i).geometryBytes / double(numPoints(i));
}
double Decoder::referenceBitsPerVertex(int64_t i) const {
  return 8.0 * impl_->record(i).referenceBytes / double(numPoints(i));
}
char Decoder::frameType(int64_t i) const {
  const FrameType t = impl_->record(i).type;
  return t == FrameType::I ? 'I' : t == FrameType::P ? 'P' : 'B';
}

const PolygonCells& Decoder::cells() { return cells(0); }
const PolygonCells& Decoder::cells(int64_t i) {
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return impl_->segmentFor(i).cells;
}
const std::vector<FieldInfo>& Decoder::fields() const {
  impl_->requireOpen();
  return impl_->header().fields;
}

void Decoder::setFieldSelection(const std::vector<bool>& selected) {
  impl_->requireOpen();
  if (selected.size() != impl_->selected.size())
    throw Error("decoder: the field selection has " + std::to_string(selected.size()) + " flags, the file " +
                std::to_string(impl_->selected.size()) + " arrays");
  impl_->selected = selected;
}

void Decoder::setFieldBudget(size_t k, double bitsPerValue) {
  impl_->requireOpen();
  if (k >= impl_->fieldBudget.size()) throw Error("decoder: no array " + std::to_string(k));
  if (!(bitsPerValue >= 0) || !std::isfinite(bitsPerValue)) throw Error("decoder: invalid array budget");
  impl_->fieldBudget[k] = bitsPerValue;
}

FieldReport Decoder::storedField(int64_t i, size_t k) const {
  impl_->requireOpen();
  if (i < 0 || i >= numFrames() || k >= impl_->fieldBudget.size()) throw Error("decoder: no such frame or array");
  const FieldEntry& e = impl_->record(i).fields[k];
  FieldReport r;
  r.kind = e.kind == FieldEntry::Unchanged ? 'U'
           : e.kind == FieldEntry::Lossless ? 'L'
           : e.wavelet()                    ? 'W'
           : e.hierarchical()               ? 'H'
                                            : 'Q';
  r.bytesStored = e.size;
  r.range = e.range;
  r.maxErrorBound = e.bound;
  r.maxError = std::min(e.maxError, e.bound);
  r.rmse = std::min(e.rmse, e.maxError);
  return r;
}

void Decoder::arrays(int64_t i, DecodedFrame& out) {
  Impl& s = *impl_;
  s.requireOpen();
  s.requireFrame(i, numFrames());
  DecoderSegment& g = s.segmentFor(i);
  std::vector<size_t> chosen;
  size_t work = 0;  // values to decode; a thread team costs more than small arrays do
  for (size_t k = 0; k < s.selected.size(); ++k)
    if (s.selected[k]) {
      chosen.push_back(k);
      const FieldInfo& f = s.header().fields[k];
      work += size_t(f.association == Association::Point ? numPoints(i) : numCells(i)) * size_t(f.components);
    }
  std::vector<std::string> errors(chosen.size());
  std::mutex fileMu;  // one reader of the file at a time
  auto decodeOne = [&](size_t j) {
    try {
      s.decodeField(chosen[j], i, [&](auto readPart) {
        std::lock_guard<std::mutex> g(fileMu);
        readPart();
      });
    } catch (const std::exception& e) {
      errors[j] = e.what();
    }
  };
  // A thread costs more than small arrays do.
  if (chosen.size() > 1 && work >= 65536)
    WorkPool::shared().parallelFor(int64_t(chosen.size()), 1, [&](int64_t a, int64_t b) {
      for (int64_t j = a; j < b; ++j) decodeOne(size_t(j));
    });
  else
    for (size_t j = 0; j < chosen.size(); ++j) decodeOne(j);
  for (const std::string& e : errors)
    if (!e.empty()) throw Error(e);
  out.arrays.resize(chosen.size());
  out.fieldReports.resize(chosen.size());
  for (size_t j = 0; j < chosen.size(); ++j) {
    g.fieldChains[chosen[j]].decoder.output(out.arrays[j]);
    out.fieldReports[j] = g.fieldChains[chosen[j]].decoder.report();
  }

  out.time = s.record(i).time;
}

DecodedFrame Decoder::frame(int64_t i, const Budget& budget) {
  DecodedFrame out;
  frame(i, budget, out);
  return out;
}

void Decoder::frame(int64_t i, const Budget& budget, DecodedFrame& out) {
  Impl& s = *impl_;
  s.requireOpen();
  s.requireFrame(i, numFrames());
  if (budget.kind > Budget::MaxError || !std::isfinite(budget.value) || budget.value < 0)
    throw Error("decoder: invalid budget");
  DecoderSegment& g = s.segmentFor(i);
  const Budget key = Impl::referenceKey(budget);
  const size_t cut = s.cutFor(i, budget), chainCut = s.chainCutFor(i, budget);
  const FrameRecord& r = s.record(i);
  const int64_t V = numPoints(i);
  SequenceModel& m = g.model;
  out.positions.resize(3 * size_t(V));
  // A frame already decoded as a reference at this cut (a group's anchor or
  // middle frame, decoded ahead for the frames before it) is synthesized
  // from what is kept, without its stream.
  const FrameRole role = s.roleOf(i);
  StoredReference* kept = role.isReference && cut == chainCut ? g.references.find(i, key) : nullptr;
  const bool decoded = kept != nullptr;
  int64_t replayed = 0;
  bool drift = false;
  if (decoded) {
    kept->lastUse = ++g.useClock;
    drift = kept->referencesDrift;
    s.next.frame = -1;
  } else {
    replayed = s.prepareReferences(i, budget);
    drift = s.predict(i, key);
    if (s.next.frame == i && s.next.budget == budget) {
      s.payload.swap(s.next.payload);
      g.values.swap(s.next.values);
      g.chainValues.swap(s.next.chainValues);
    } else {
      s.decodeStreamInto(i, cut, chainCut, s.payload, g.values, g.chainValues);
    }
    s.next.frame = -1;
  }

  // Display: reference + this frame at the budget, while a second thread
  // decodes the next frame's stream (it touches only s.next and the file,
  // which nothing else here reads).  A failure there is dropped: the call
  // for that frame decodes it again and reports it.  The next frame of
  // another segment needs that segment's model: it is not prefetched, nor
  // is one that is kept already.
  // The next frame's stream on a worker, if one is free (WorkPool.h): its
  // result is used only if it ran, and a worker that was not scheduled in
  // time is not waited for.
  WorkPool& pool = WorkPool::shared();
  WorkPool::Speculation ahead;
  if (i + 1 < numFrames() && s.sameSegment(i, i + 1) && pool.threads() > 1 && !g.references.find(i + 1, key))
    pool.speculate(
        [&s, i, budget] {
          try {
            s.decodeStreamInto(i + 1, s.cutFor(i + 1, budget), s.chainCutFor(i + 1, budget), s.next.payload,
                               s.next.values, s.next.chainValues);
            s.next.frame = i + 1;
            s.next.budget = budget;
          } catch (...) {
            s.next.frame = -1;
          }
        },
        ahead);
  // A frame later frames refer to is kept at its chain cut (its reference
  // cut, or the budget below it); at equal cuts the display coefficients
  // are the chain's, reconstructed once.
  bool added = false;
  if (!decoded && role.isReference) {
    int64_t d[3];
    const int n = s.directReferences(i, d);
    kept = &s.keepReference(i, key, drift, chainCut < r.referenceBytes, std::vector<int64_t>(d, d + n));
    added = true;
    // decodeStreamInto fills chainValues only where the two cuts differ.
    g.references.reconstruct(m, chainCut == cut ? g.values.data() : g.chainValues.data(), kept->base.data(),
                             kept->det.data());
  }
  const bool shared = kept && chainCut == cut;
  if (!shared) g.references.reconstruct(m, g.values.data(), g.base.data(), g.det.data());
  m.transform.synthesize(shared ? kept->base.data() : g.base.data(), shared ? kept->det.data() : g.det.data(),
                         out.positions.data());
  ahead.finish();
  // Valid files cannot produce this; a corrupted one whose checksums were
  // forged could (huge scales overflow).  Never hand NaN to a viewer.
  for (double x : out.positions)
    if (!std::isfinite(x)) {
      if (added) g.references.release(kept);
      throw Error(s.frameWhere(i) + ": decoded positions are not finite (file corrupted)");
    }

  arrays(i, out);

  out.streamsDecoded = replayed + 1;
  out.time = r.time;
  out.segment = int64_t(g.index);
  out.bytesUsed = uint32_t(cut);
  out.bitsPerVertex = 8.0 * double(cut) / double(V);
  out.drift = drift;
  const TruncationPoint* bound = nullptr;
  for (const TruncationPoint& t : r.table)
    if (t.bytes <= cut) bound = &t;
  const double d = s.header().diagonal;
  if (bound) {
    out.rmseBound = bound->rmse / d;
    out.maxErrorBound = bound->maxError / d;
    out.kgBound = kgPercent(bound->rmse, r.spread);
  } else {
    out.rmseBound = out.maxErrorBound = out.kgBound = INFINITY;
  }
}

} // namespace awc
