// Decoder::Impl: what awc::Decoder holds for an open file (the index, the
// segments it decoded, the arrays' chains, the next frame's stream), shared
// by Decoder.cpp (the public calls) and DecoderReferences.cpp (which frame
// is predicted from which, and the references kept between calls).
#pragma once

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
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <string>

namespace awc {

struct Decoder::Impl {
  std::unique_ptr<AwcFileReader> file;
  // fieldEntriesDecoded(): atomic, since arrays decode side by side; a
  // fresh Impl (open()) counts from 0 again.
  struct Count {
    std::atomic<int64_t> n{0};
    Count() = default;
    Count(const Count&) {}
    Count& operator=(const Count&) {
      n = 0;
      return *this;
    }
  } fieldEntries;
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
  uint64_t referenceMemory = Decoder::kDefaultReferenceMemory;  // Decoder::setReferenceMemory
  Decoder::ProgressReport progress;  // Decoder::setProgressReport's, on its thread only
  // Streams decoded ahead on a worker while this frame is synthesized
  // (playback asks for i + 1 after i, at the same budget): the next ones
  // playback needs (playbackStreams), used only when a call matches, and
  // dropped once the plan no longer holds them.  A slot's task touches only
  // the slot and reads what no call changes before it settles (the index,
  // the segment's model); its bytes are read on the caller's thread.
  struct Prefetched {
    int64_t planned = -1;  // the stream its task decodes, set before it starts
    int64_t frame = -1;    // that stream, once the task decoded it and was settled
    // The task's only flag, read only by settle() after the task finished:
    // the caller's fields are never written by the task (running and
    // frame are read while it runs).
    bool taskDecoded = false;
    Budget budget;
    std::vector<uint8_t> payload;
    std::vector<double> values, chainValues;
    bool running = false;  // launched and not settled (the caller's view)
    // Declared last, so destroyed first: waits for the task before the
    // buffers it writes go.  By pointer so that Impl stays movable.
    std::unique_ptr<WorkPool::Speculation> task = std::make_unique<WorkPool::Speculation>();
    // Waits for (or drops, if no worker started it) the slot's task.
    void settle() {
      task->finish();
      if (running) frame = taskDecoded ? planned : -1;
      running = false;
    }
    void clear() {
      settle();
      planned = frame = -1;
    }
    // The stream the slot holds or is decoding (-1: free).
    int64_t stream() const { return running ? planned : frame; }
    bool holds(int64_t j, const Budget& b) const { return !running && frame == j && budget == b; }
  };
  // Three slots on meshes of up to 65,536 vertices, one above.  On a small
  // mesh a worker's wake-up (tens of microseconds) is a large part of a
  // frame, and a stream takes longer to decode than a synthesis: with the
  // next streams queued, the worker goes from one to the next without
  // sleeping, and the caller decodes one no worker has started instead of
  // waiting (settleAheadFor).  A slot costs 48 bytes a vertex, 9 MB at the
  // limit.  Measured at 4 bits per vertex (docs/BENCHMARKS.md, "Decoding
  // speed"): one slot 11.7-20.1 M vertices/s on the five benchmark meshes,
  // two 18-22, three with the caller's help 23-26, four 1-3 % more.
  static constexpr size_t kAheadSlots = 3;
  static constexpr int64_t kDeepAheadPoints = int64_t(1) << 16;
  size_t aheadDepth(int64_t numPoints) const {
    return aheadOutlivesCall && numPoints <= kDeepAheadPoints ? kAheadSlots : 1;
  }
  // The previous call's frame and budget (playback asks for the next frame).
  static constexpr int64_t kNoCall = -2;
  int64_t lastFrame = kNoCall;
  Budget lastBudget;
  // What a frame() call is to the streams decoded ahead: the frame after
  // the previous call's at its budget (playback), or the first call.
  struct CallKind {
    bool playback = false, first = false;
  };
  // Settles the slots frame i at budget b reads (in playback; every slot
  // otherwise) and notes the call (DecoderAhead.cpp); kept: frame i is shown
  // from a kept reference.
  CallKind settleAheadFor(int64_t i, const Budget& b, bool kept);
  // Starts decoding ahead the streams the calls after frame i need.
  void decodeAhead(int64_t i, const Budget& b, bool iKept, const CallKind& call);
  // The slot holding stream j at budget b, decoded (its task settled), or null.
  Prefetched* prefetched(int64_t j, const Budget& b) {
    for (Prefetched& p : ahead)
      if (p.holds(j, b)) return &p;
    return nullptr;
  }
  // Whether the tasks decoding ahead (`ahead`, declared last) may run on
  // after frame() returns, beside what the caller does with the frame (a
  // reader building its output): a whole file's stream, yes; a spatial
  // block's, no, since the blocks of a frame decode side by side on the
  // pool and a task left running would hold a worker from the next block.
  bool aheadOutlivesCall = true;

  // Waits for (or drops) every task decoding ahead.  Every call that
  // changes what the tasks read (the current segment and its model, the
  // Impl itself) settles first; frame() settles the slots it reads.
  void settle() {
    for (Prefetched& p : ahead) p.settle();
  }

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
    for (Prefetched& p : ahead) p.clear();
    auto found = std::find_if(held.begin(), held.end(), [&](const auto& h) { return h->index == k; });
    std::unique_ptr<DecoderSegment> current;
    if (found != held.end()) {
      current = std::move(*found);
      held.erase(found);
    } else {
      const DecoderSegment* previous = seg && seg->index + 1 == k ? seg.get() : nullptr;
      for (const auto& h : held)
        if (h->index + 1 == k) previous = h.get();
      current = DecoderSegment::load(*file, k, previous, progress);
    }
    if (seg) held.insert(held.begin(), std::move(seg));
    seg = std::move(current);
    seg->setReferenceMemory(referenceMemory);
    uint64_t points = 0;
    size_t keep = 0;
    while (keep < held.size() && keep < kMaxHeld &&
           (keep == 0 || points + held[keep]->parametric.size() / 3 <= kHeldPoints))
      points += uint64_t(held[keep++]->parametric.size() / 3);
    held.resize(keep);
    return *seg;
  }

  // "section FRAM of time step i (t = ...): point array 'v'": the part of a
  // message after the file name (AwcFileReader adds the name to its own).
  std::string fieldPart(int64_t i, size_t k) const {
    return sectionOf(i) + ": " + describeArray(header().fields[k]);
  }

  // Frames in frame i's segment.
  int64_t segmentFrames(int64_t i) const {
    const size_t k = file->segmentOf(size_t(i));
    const auto& segs = file->segments();
    const int64_t end = k + 1 < segs.size() ? segs[k + 1].firstFrame : int64_t(file->frames().size());
    return end - segs[k].firstFrame;
  }

  // Where field k's chain goes on from to reach frame i: from where it is
  // when that lies on the way at the same budget, else from the nearest
  // state of it kept (`kept`: copied in first), else from the entry that
  // starts frame i's chain (an I-frame or lossless entry; every segment's
  // first frame is one).
  struct FieldStart {
    int64_t from = 0;
    const DecoderSegment::FieldChain::Kept* kept = nullptr;
    bool live = false, playback = false;
  };
  FieldStart fieldStart(size_t k, int64_t i) {
    DecoderSegment::FieldChain& c = seg->fieldChains[k];
    const double b = fieldBudget[k];
    const int64_t start = chainStart[k][size_t(i)];
    FieldStart s;
    s.from = start;
    s.live = c.at >= start && c.at <= i && c.budget == b && c.decoder.ready();
    s.playback = s.live && c.at == i - 1;
    // Playback looks for a state of frame i itself only where it keeps one
    // for every frame (a looped animation of small arrays).
    const bool lookUp = !s.playback || c.keepsEveryFrame(segmentFrames(i));
    const DecoderSegment::FieldChain::Kept* kept = lookUp ? c.nearest(start, i, b) : nullptr;
    if (kept && (!s.live || kept->frame > c.at)) {
      s.kept = kept;
      s.from = kept->frame + 1;
    } else if (s.live) {
      s.from = c.at + 1;
    }
    return s;
  }
  // Values field k decodes on its way to frame i from s: each entry that
  // changes the array counts its values (a jump replays a chain).
  size_t fieldWork(size_t k, int64_t i, const FieldStart& s) const {
    size_t entries = 0;
    for (int64_t j = s.from; j <= i; ++j) entries += record(j).fields[k].kind != FieldEntry::Unchanged;
    return fieldValues(k, i) * entries;
  }
  // Values of field k in frame i (tuples x components).
  size_t fieldValues(size_t k, int64_t i) const {
    const FieldInfo& f = header().fields[k];
    const SegmentRecord& sr = segmentRecord(i);
    return size_t(f.association == Association::Point ? sr.numPoints : sr.numCells) * size_t(f.components);
  }

  // Brings field k's chain to frame i from s (fieldStart).  `read`
  // serializes file access.
  template <class Read>
  void decodeField(size_t k, int64_t i, const FieldStart& s, Read read) {
    DecoderSegment::FieldChain& c = seg->fieldChains[k];
    const double b = fieldBudget[k];
    const int64_t start = chainStart[k][size_t(i)];
    const int64_t from = s.from;
    const bool playback = s.playback;
    const int64_t frames = segmentFrames(i);
    if (s.kept)
      c.decoder.copyStateFrom(s.kept->state);
    else if (!s.live)
      c.decoder.reset();
    c.at = -1;  // stays invalid if anything below throws
    const size_t count = fieldValues(k, i);
    for (int64_t j = from; j <= i; ++j) {
      const FrameRecord& r = record(j);
      const FieldEntry& e = r.fields[k];
      const std::string part = fieldPart(j, k);
      if (e.kind != FieldEntry::Unchanged) read([&] { file->readFramePart(size_t(j), r.fieldOffset(k), e.size, e.crc, c.bytes, part); });
      const size_t cut = e.embedded() && b > 0 ? std::min<size_t>(e.size, budgetBytes(b, count)) : size_t(e.size);
      c.decoder.apply(e, c.bytes.data(), cut, file->path() + ": " + part);
      ++fieldEntries.n;
      if (c.keepsEveryFrame(frames) || (!playback && (j == i || (j - start) % DecoderSegment::FieldChain::kKeepStride == 0)))
        c.keep(j, b);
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

  // The chain cut's coefficients of what decodeStreamInto decoded: it fills
  // chainValues only where the two cuts differ.
  static const std::vector<double>& chainSide(size_t cut, size_t chainCut, const std::vector<double>& values,
                                              const std::vector<double>& chainValues) {
    return cut == chainCut ? values : chainValues;
  }
  // Decodes frame i's stream (in the current segment): values at the
  // display cut, chainValues at the chain cut, in one pass over the bytes
  // both need.
  void decodeStreamInto(int64_t i, size_t cut, size_t chainCut, std::vector<uint8_t>& payload,
                        std::vector<double>& values, std::vector<double>& chainValues) const {
    readGeometry(i, payload);
    decodeReadStream(i, cut, chainCut, payload, values, chainValues);
  }
  // The same, of the bytes readGeometry(i, payload) read.
  void decodeReadStream(int64_t i, size_t cut, size_t chainCut, const std::vector<uint8_t>& payload,
                        std::vector<double>& values, std::vector<double>& chainValues) const {
    const FrameRecord& r = record(i);
    const SequenceModel& model = seg->model;
    values.resize(model.numCoefficients());
    const size_t end = std::min(std::max(cut, chainCut), size_t(r.geometryBytes));
    if (cut == chainCut) {  // the usual case: one decode serves both
      BitplaneDecoder::decode(payload.data(), end, r.maxAbs, model.layout, values.data());
      checkCoefficients(i, end, values.data());
      return;
    }
    chainValues.resize(model.numCoefficients());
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

  // DecoderReferences.cpp: which frames a frame is predicted from, and the
  // decoded references kept between calls.
  // Which frames frame i (of the current segment) is predicted from: the
  // prediction structure from format 7 on, the stored chain before.
  FrameRole roleOf(int64_t i) const;
  // The reconstructions frame i's reference is built of (at most three).
  int directReferences(int64_t i, int64_t out[3]) const;
  bool quadraticAllowed(const FrameRole& r) const;
  // References are kept per budget; every budget but a bit budget reads
  // each reference at its reference cut (chainCutFor), so they share one.
  static Budget referenceKey(const Budget& b) { return b.kind == Budget::BitsPerVertex ? b : Budget{}; }
  // Builds frame i's reference from the kept references (present at
  // `key`); returns whether any of them drifted.
  bool predict(int64_t i, const Budget& key);
  // A new kept reference for frame j at `key`, after dropping the least
  // recently used entries beyond the capacity except those in `keep`.
  StoredReference& keepReference(int64_t j, const Budget& key, bool referencesDrift, bool cutDrift,
                                 const std::vector<int64_t>& keep);
  // Decodes into the kept references what frame i's reference needs and
  // they lack at budget b; returns the streams decoded.
  // With `own`, frame i's stream is decoded too, beside the last batch of
  // references (a jump's streams side by side), when any is missing.
  struct OwnStream {
    size_t cut = 0, chainCut = 0;
    std::vector<uint8_t>* payload = nullptr;
    std::vector<double>*values = nullptr, *chainValues = nullptr;
    bool decoded = false;
  };
  int64_t prepareReferences(int64_t i, const Budget& b, OwnStream* own = nullptr);
  // What prepareReferences(i, b) would decode, in order, if the frames in
  // assumeKept were kept too.
  std::vector<int64_t> replayOrder(int64_t i, const Budget& b, const std::vector<int64_t>& assumeKept = {}) const;
  // The first `count` streams playback needs after frame i (decoded and
  // kept if iKept) at budget b, in the order it needs them: what to decode
  // ahead.  Assumes the kept references stay kept (a hint: a stream decoded
  // ahead and not asked for is dropped).
  std::vector<int64_t> playbackStreams(int64_t i, const Budget& b, bool iKept, size_t count) const;
  static constexpr int64_t kChainBatch = 4;
  std::vector<std::vector<uint8_t>> batchPayload = std::vector<std::vector<uint8_t>>(kChainBatch);
  std::vector<std::vector<double>> batchValues = std::vector<std::vector<double>>(kChainBatch);

  void requireFrame(int64_t i, int64_t n) const {
    if (i < 0 || i >= n)
      throw Error(file->path() + ": no time step " + std::to_string(i) + " (the file has " + std::to_string(n) + ")");
  }

  // Declared last, so destroyed first (each slot waits for its task).
  std::array<Prefetched, kAheadSlots> ahead;
};

} // namespace awc
