// Decoder: lazy static part, budget -> byte cut per frame, and the decoded
// references kept between calls.
#include "sequence/DecoderImpl.h"

#include "blocks/BlockedDecoder.h"

#include "sequence/PredictionStructure.h"
#include "parallel/WorkPool.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <thread>
#include <mutex>
#include <string>

namespace awc {
namespace {

// A step's arrays decode side by side from this many values (summed over
// the entries each array applies).  Waking a pool thread costs a few
// microseconds: the 991-vertex ball's arrays (about 10k values a step) took
// 0.37 ms a step in playback one after the other and 0.24 ms side by side
// (a jump into a chain 1.17 -> 0.76 ms), the flag's (27k) 1.38 -> 0.79 ms,
// and the same beside a busy core (0.38 -> 0.37, 1.47 -> 1.43 ms); the
// bound had been 65,536 values.
constexpr size_t kParallelArrayValues = 4096;

} // namespace

Decoder::Decoder() : impl_(new Impl) {}
Decoder::~Decoder() = default;

void Decoder::open(const std::string& path) {
  impl_->settle();
  if (Blocked::isBlocked(path)) {
    auto blocked = std::make_unique<Blocked>(path);
    *impl_ = Impl{};
    blocked_ = std::move(blocked);
  } else {
    openStream(path, 0, UINT64_MAX, path);
    blocked_.reset();
  }
  setReferenceMemory(referenceMemory_);
  applyProgressReport();
}

void Decoder::setProgressReport(ProgressReport report) {
  progress_ = std::move(report);
  progressThread_ = std::this_thread::get_id();
  applyProgressReport();
}

void Decoder::applyProgressReport() {
  impl_->progress = nullptr;
  if (blocked_ || !progress_) return;
  impl_->progress = [report = progress_, thread = progressThread_](double fraction, const char* stage) {
    if (std::this_thread::get_id() == thread) report(fraction, stage);
  };
}

void Decoder::setReferenceMemory(uint64_t bytes) {
  referenceMemory_ = bytes;
  if (blocked_) {
    for (auto& b : blocked_->blocks) b->setReferenceMemory(bytes / blocked_->blocks.size());
    return;
  }
  impl_->referenceMemory = bytes;
  if (impl_->seg) impl_->seg->setReferenceMemory(bytes);
}

void Decoder::openStream(const std::string& path, uint64_t offset, uint64_t length, const std::string& name) {
  Impl fresh;
  fresh.aheadOutlivesCall = offset == 0 && length == UINT64_MAX;  // not a spatial block's stream
  fresh.file.reset(offset == 0 && length == UINT64_MAX ? new AwcFileReader(path)
                                                       : new AwcFileReader(path, offset, length, name));
  for (const FrameRecord& r : fresh.file->frames()) fresh.times.push_back(r.time);
  if (fresh.times.empty()) throw Error(name + ": section INDX: the file has no frames");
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

int64_t Decoder::numFrames() const { return blocked_ ? blocked_->blocks.front()->numFrames() : int64_t(impl_->times.size()); }
int64_t Decoder::numPoints() const {
  if (blocked_) return blocked_->table.numPoints;
  impl_->requireOpen();
  return int64_t(impl_->file->segments()[0].numPoints);
}
int64_t Decoder::numCells() const {
  if (blocked_) return blocked_->table.numCells;
  impl_->requireOpen();
  return int64_t(impl_->file->segments()[0].numCells);
}
double Decoder::diagonal() const {
  if (blocked_) return blocked_->table.diagonal;
  impl_->requireOpen();
  return impl_->file->segments()[0].diagonal;
}
int64_t Decoder::numSegments() const {
  if (blocked_) return 1;
  impl_->requireOpen();
  return int64_t(impl_->file->segments().size());
}
int64_t Decoder::segmentOf(int64_t i) const {
  if (blocked_) {
    blocked_->requireFrame(i);
    return 0;
  }
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return int64_t(impl_->file->segmentOf(size_t(i)));
}
SegmentInfo Decoder::segment(int64_t k) const {
  if (blocked_) {
    if (k != 0) throw Error("decoder: no segment " + std::to_string(k));
    SegmentInfo info = blocked_->blocks.front()->segment(0);
    info.numPoints = blocked_->table.numPoints;
    info.numCells = blocked_->table.numCells;
    info.diagonal = blocked_->table.diagonal;
    for (size_t b = 1; b < blocked_->blocks.size(); ++b) {
      const SegmentInfo g = blocked_->blocks[b]->segment(0);
      info.staticBytes += g.staticBytes;
      info.connectivityBytes += g.connectivityBytes;
      info.parametricGeometryBytes += g.parametricGeometryBytes;
      info.hierarchyBytes += g.hierarchyBytes;
    }
    return info;
  }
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
  std::vector<uint8_t> stat;
  impl_->file->readStaticPart(size_t(k), stat);
  const uint16_t major = impl_->file->majorVersion();
  if (major >= 5) {
    CellSource cells = CellSource::Coded;
    ParametricSource frame = ParametricSource::Coded;
    peekSources(stat.data(), stat.size(), cells, frame);
    info.inheritedParametricFrame = frame == ParametricSource::Inherited;
    info.editedCells = cells == CellSource::Edited;
  }
  try {
    const StaticPartSizes parts = peekStaticPartSizes(stat.data(), stat.size(), major);
    info.connectivityBytes = parts.connectivity;
    info.parametricGeometryBytes = parts.geometry;
    info.hierarchyBytes = parts.hierarchy;
  } catch (const Error&) {
    // Left at 0: decoding the segment names what is wrong with it.
  }
  return info;
}
int64_t Decoder::numPoints(int64_t i) const {
  if (blocked_) {
    blocked_->requireFrame(i);
    return blocked_->table.numPoints;
  }
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return int64_t(impl_->segmentRecord(i).numPoints);
}
int64_t Decoder::numCells(int64_t i) const {
  if (blocked_) {
    blocked_->requireFrame(i);
    return blocked_->table.numCells;
  }
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return int64_t(impl_->segmentRecord(i).numCells);
}
double Decoder::diagonal(int64_t i) const {
  if (blocked_) {
    blocked_->requireFrame(i);
    return blocked_->table.diagonal;
  }
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  return impl_->segmentRecord(i).diagonal;
}
const std::vector<double>& Decoder::times() const { return blocked_ ? blocked_->blocks.front()->times() : impl_->times; }
const EncoderOptions& Decoder::options() const {
  if (blocked_) return blocked_->options;
  impl_->requireOpen();
  return impl_->header().options;
}
uint64_t Decoder::fileBytes() const {
  if (blocked_) return blocked_->fileSize;
  impl_->requireOpen();
  return impl_->file->fileSize();
}
uint64_t Decoder::indexBytes() const {
  if (blocked_) {
    uint64_t bytes = blocked_->tableBytes;
    for (const auto& b : blocked_->blocks) bytes += b->indexBytes();
    return bytes;
  }
  impl_->requireOpen();
  return impl_->file->indexBytes();
}
uint16_t Decoder::formatVersion() const {
  if (blocked_) return blocked_->major;
  impl_->requireOpen();
  return impl_->file->majorVersion();
}
double Decoder::storedBitsPerVertex(int64_t i) const {
  if (blocked_) {
    double bits = 0;
    for (const auto& b : blocked_->blocks) bits += b->storedBitsPerVertex(i) * double(b->numPoints());
    return bits / double(blocked_->table.numPoints);
  }
  return 8.0 * impl_->record(i).geometryBytes / double(numPoints(i));
}
double Decoder::referenceBitsPerVertex(int64_t i) const {
  if (blocked_) {
    double bits = 0;
    for (const auto& b : blocked_->blocks) bits = std::max(bits, b->referenceBitsPerVertex(i));
    return bits * blocked_->heldPerPoint;  // in bits per user vertex, as budgets are
  }
  return 8.0 * impl_->record(i).referenceBytes / double(numPoints(i));
}
char Decoder::frameType(int64_t i) const {
  if (blocked_) return blocked_->blocks.front()->frameType(i);
  return frameTypeLetter(impl_->record(i).type); }

const PolygonCells& Decoder::cells() { return cells(0); }
const PolygonCells& Decoder::cells(int64_t i) {
  if (blocked_) {
    blocked_->requireFrame(i);
    return blocked_->userCells();
  }
  impl_->requireOpen();
  impl_->requireFrame(i, numFrames());
  DecoderSegment& s = impl_->segmentFor(i);
  if (s.cellsReleased) {
    s.cells = segmentCells(*impl_->file, s.index);
    s.cellsReleased = false;
  }
  return s.cells;
}
void Decoder::releaseCells() {
  if (blocked_) {
    // The user's cells, gathered from the blocks' (which stay: pieces are
    // built from them), are gathered again if asked.
    blocked_->cells = PolygonCells{};
    blocked_->cellsReady = false;
    return;
  }
  impl_->requireOpen();
  auto release = [](DecoderSegment* s) {
    if (!s || s->cellsReleased) return;
    s->cells = PolygonCells{};  // frees the arrays
    s->cellsReleased = true;
  };
  release(impl_->seg.get());
  for (auto& h : impl_->held) release(h.get());
}
const std::vector<FieldInfo>& Decoder::fields() const {
  if (blocked_) return blocked_->blocks.front()->fields();
  impl_->requireOpen();
  return impl_->header().fields;
}

void Decoder::setFieldSelection(const std::vector<bool>& selected) {
  if (blocked_) {
    for (auto& b : blocked_->blocks) b->setFieldSelection(selected);
    return;
  }
  impl_->requireOpen();
  if (selected.size() != impl_->selected.size())
    throw Error("decoder: the field selection has " + std::to_string(selected.size()) + " flags, the file " +
                std::to_string(impl_->selected.size()) + " arrays");
  impl_->selected = selected;
}

void Decoder::setFieldBudget(size_t k, double bitsPerValue) {
  if (blocked_) {
    for (auto& b : blocked_->blocks) b->setFieldBudget(k, bitsPerValue);
    return;
  }
  impl_->requireOpen();
  if (k >= impl_->fieldBudget.size()) throw Error("decoder: no array " + std::to_string(k));
  if (!(bitsPerValue >= 0) || !std::isfinite(bitsPerValue)) throw Error("decoder: invalid array budget");
  impl_->fieldBudget[k] = bitsPerValue;
}

FieldReport Decoder::storedField(int64_t i, size_t k) const {
  if (blocked_) return blocked_->storedField(i, k);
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
  if (blocked_) return blocked_->arrays(i, out, &arrayDestination_);
  Impl& s = *impl_;
  s.requireOpen();
  s.requireFrame(i, numFrames());
  DecoderSegment& g = s.segmentFor(i);
  std::vector<size_t> chosen;
  for (size_t k = 0; k < s.selected.size(); ++k)
    if (s.selected[k]) chosen.push_back(k);
  // Where each chain goes on from, and the values it decodes on the way: a
  // step in playback decodes one entry per array, a jump replays up to a
  // chain of them.
  std::vector<Impl::FieldStart> starts(chosen.size());
  std::vector<size_t> work(chosen.size());
  size_t total = 0;
  for (size_t j = 0; j < chosen.size(); ++j) {
    starts[j] = s.fieldStart(chosen[j], i);
    work[j] = s.fieldWork(chosen[j], i, starts[j]);
    total += work[j];
  }
  std::vector<std::string> errors(chosen.size());
  std::mutex fileMu;  // one reader of the file at a time
  auto decodeOne = [&](size_t j) {
    try {
      s.decodeField(chosen[j], i, starts[j], [&](auto readPart) {
        std::lock_guard<std::mutex> g(fileMu);
        readPart();
      });
    } catch (const std::exception& e) {
      errors[j] = e.what();
    }
  };
  // The arrays side by side, largest first (so that the last to start is a
  // small one; each array's chain is its own, so the values do not depend
  // on the order), unless there are too few values to pay for waking a
  // thread (kParallelArrayValues).
  if (chosen.size() > 1 && total >= kParallelArrayValues) {
    std::vector<size_t> order(chosen.size());
    for (size_t j = 0; j < order.size(); ++j) order[j] = j;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return work[a] > work[b]; });
    WorkPool::shared().parallelFor(int64_t(chosen.size()), 1, [&](int64_t a, int64_t b) {
      for (int64_t j = a; j < b; ++j) decodeOne(order[size_t(j)]);
    });
  } else {
    for (size_t j = 0; j < chosen.size(); ++j) decodeOne(j);
  }
  for (const std::string& e : errors)
    if (!e.empty()) throw Error(e);
  out.arrays.resize(chosen.size());
  out.fieldReports.resize(chosen.size());
  for (size_t j = 0; j < chosen.size(); ++j) {
    const FieldDecoder& fd = g.fieldChains[chosen[j]].decoder;
    if (arrayDestination_) {
      fd.describe(out.arrays[j]);
      void* to = arrayDestination_(j, out.arrays[j]);
      if (!to && fd.valueBytes() > 0)
        throw Error("decoder: no memory given for " + describeArray(s.header().fields[chosen[j]]));
      fd.copyValues(to);
    } else {
      fd.output(out.arrays[j]);
    }
    out.fieldReports[j] = fd.report();
  }

  out.time = s.record(i).time;
}

void Decoder::setArrayDestination(ArrayDestination destination) { arrayDestination_ = std::move(destination); }

int64_t Decoder::fieldEntriesDecoded() const {
  if (!blocked_) return impl_->fieldEntries.n.load();
  int64_t n = 0;
  for (const auto& b : blocked_->blocks) n += b->fieldEntriesDecoded();
  return n;
}

int64_t Decoder::numBlocks() const { return blocked_ ? blocked_->table.numBlocks() : 1; }

const std::vector<int64_t>& Decoder::blockPointIds(int64_t k) const {
  static const std::vector<int64_t> identity;
  if (k < 0 || k >= numBlocks()) throw Error("decoder: no block " + std::to_string(k));
  return blocked_ ? blocked_->table.localPointIds[size_t(k)] : identity;
}

const std::vector<int64_t>& Decoder::blockCellIds(int64_t k) const {
  static const std::vector<int64_t> identity;
  if (k < 0 || k >= numBlocks()) throw Error("decoder: no block " + std::to_string(k));
  return blocked_ ? blocked_->streamCellIds[size_t(k)] : identity;
}

int64_t Decoder::blockOwnCells(int64_t k) const {
  if (k < 0 || k >= numBlocks()) throw Error("decoder: no block " + std::to_string(k));
  return blocked_ ? int64_t(blocked_->table.cellIds[size_t(k)].size()) : numCells();
}

const PolygonCells& Decoder::blockCells(int64_t k) {
  if (k < 0 || k >= numBlocks()) throw Error("decoder: no block " + std::to_string(k));
  return blocked_ ? blocked_->blocks[size_t(k)]->cells() : cells(0);
}

void Decoder::blockFrame(int64_t k, int64_t i, const Budget& budget, DecodedFrame& out) {
  if (k < 0 || k >= numBlocks()) throw Error("decoder: no block " + std::to_string(k));
  if (!blocked_) return frame(i, budget, out);
  blocked_->requireFrame(i);
  if (budget.kind > Budget::MaxError || !std::isfinite(budget.value) || budget.value < 0)
    throw Error("decoder: invalid budget");
  blocked_->blockFrame(k, i, budget, out);
}

void Decoder::piece(int64_t first, int64_t last, int ghostLevels, int64_t i, const Budget& budget,
                    PieceLayout& layout, DecodedFrame& out) {
  if (!blocked_) throw Error("decoder: the file has one block; read it with frame()");
  blocked_->requireFrame(i);
  if (budget.kind > Budget::MaxError || !std::isfinite(budget.value) || budget.value < 0)
    throw Error("decoder: invalid budget");
  if (ghostLevels < 0 || ghostLevels > 16) throw Error("decoder: " + std::to_string(ghostLevels) + " ghost levels");
  blocked_->piece(first, last, ghostLevels, i, budget, layout, out, &arrayDestination_);
}

DecodedFrame Decoder::frame(int64_t i, const Budget& budget) {
  DecodedFrame out;
  frame(i, budget, out);
  return out;
}

void Decoder::frame(int64_t i, const Budget& budget, DecodedFrame& out) {
  if (blocked_) {
    blocked_->requireFrame(i);
    if (budget.kind > Budget::MaxError || !std::isfinite(budget.value) || budget.value < 0)
      throw Error("decoder: invalid budget");
    return blocked_->frame(i, budget, out, &arrayDestination_);
  }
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
  // The streams decoded ahead that this call reads (DecoderAhead.cpp).
  const Impl::CallKind call = s.settleAheadFor(i, budget, decoded);
  if (decoded) {
    kept->lastUse = ++g.useClock;
    drift = kept->referencesDrift;
  } else {
    // Its stream: decoded ahead, else beside its references' (a jump), else here.
    Impl::Prefetched* decodedAhead = s.prefetched(i, budget);
    Impl::OwnStream own{cut, chainCut, &s.payload, &g.values, &g.chainValues};
    replayed = s.prepareReferences(i, budget, decodedAhead ? nullptr : &own);
    drift = s.predict(i, key);
    if (decodedAhead) {
      s.payload.swap(decodedAhead->payload);
      g.values.swap(decodedAhead->values);
      g.chainValues.swap(decodedAhead->chainValues);
      decodedAhead->clear();
    } else if (!own.decoded) {
      s.decodeStreamInto(i, cut, chainCut, s.payload, g.values, g.chainValues);
    }
  }

  // Display: reference + this frame at the budget, while a worker decodes
  // the streams the next calls need (DecoderAhead.cpp).
  s.decodeAhead(i, budget, role.isReference, call);
  // A frame later frames refer to is kept at its chain cut (its reference
  // cut, or the budget below it); at equal cuts the display coefficients
  // are the chain's, reconstructed once.
  bool added = false;
  if (!decoded && role.isReference) {
    int64_t d[3];
    const int n = s.directReferences(i, d);
    kept = &s.keepReference(i, key, drift, chainCut < r.referenceBytes, std::vector<int64_t>(d, d + n));
    added = true;
    g.references.reconstruct(m, Impl::chainSide(cut, chainCut, g.values, g.chainValues).data(), kept->base.data(),
                             kept->det.data());
  }
  const bool shared = kept && chainCut == cut;
  if (!shared) {
    g.base.resize(m.numBase3());
    g.det.resize(m.numDetail3());
    g.references.reconstruct(m, g.values.data(), g.base.data(), g.det.data());
  }
  m.transform.synthesize(shared ? kept->base.data() : g.base.data(), shared ? kept->det.data() : g.det.data(),
                         out.positions.data());
  if (!s.aheadOutlivesCall) s.settle();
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
