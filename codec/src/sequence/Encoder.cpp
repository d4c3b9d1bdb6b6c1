// Encoder: parametric frame -> static part; each frame -> analysis, I/P/B
// residual, embedded bit-plane stream cut by rate control, truncation table,
// closed-loop reference at the reference budget.  Under hierarchical groups
// (format 7) the frames since the last anchor wait until the next anchor
// arrives (or the segment ends); then the anchor and the B-frames between
// are coded in bisection order and written in time order.  Segments' static
// parts: EncoderSegment.cpp; rate control: EncoderTargets.cpp.
#include "sequence/EncoderImpl.h"
#include "blocks/BlockedEncoder.h"
#include "parallel/WorkPool.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>

namespace awc {
namespace {

// RMS distance of the vertices to their centroid: the unit of KG errors,
// stored per frame for the reader.
double frameSpread(const double* X, int64_t V) {
  double c[3] = {0, 0, 0}, sp = 0;
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) c[k] += X[3 * v + k] / double(V);
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) sp += (X[3 * v + k] - c[k]) * (X[3 * v + k] - c[k]);
  return std::sqrt(sp / double(V));
}

// Format 6 stores the spread as bfloat16; rounded down, a KG error computed
// from it is never below the true one, and encoder and decoder use the same.
float bfloat16Down(float x) {
  uint32_t b;
  std::memcpy(&b, &x, 4);
  b &= 0xffff0000u;
  std::memcpy(&x, &b, 4);
  return x;
}

} // namespace

FieldCoding codingFor(const EncoderOptions& o, const FieldInfo& f) {
  if (!isFloatingPoint(f.type)) return FieldCoding{FieldMode::Lossless, 0};
  for (const NamedFieldCoding& n : o.arrayCodings)
    if (n.name == f.name && (n.anyAssociation || n.association == f.association)) return n.coding;
  return o.arrays;
}

Encoder::Encoder() : impl_(new Impl) {}
Encoder::~Encoder() = default;

void Encoder::refuseIfStopped(const char* call) const {
  if (!failure_.empty())
    throw Error(std::string("encoder: ") + call + "() after an earlier error, which stopped the encoder and removed "
                "its unfinished file: " + failure_);
}

// A failure while frames were coded or written: the state is part
// advanced (arrays coded, references kept, sections written), so nothing
// later could make a valid file of it.  The temporary goes at once.
void Encoder::stop(const std::exception& why) {
  failure_ = why.what();
  if (failure_.empty()) failure_ = "an unnamed error";
  blocked_.reset();
  impl_->pending.clear();
  impl_->writer.reset();
}

void Encoder::open(const std::string& path, const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                   const EncoderOptions& options, const std::vector<FieldInfo>& fields) {
  refuseIfStopped("open");
  Impl& s = *impl_;
  if (s.writer || blocked_) throw Error("encoder: already open");
  validateOptions(options);
  if (const int32_t blocks = resolvedBlocks(options, numPoints); blocks > 1) {
    blocked_.reset(new Blocked(path, firstFrame, numPoints, cells, options, fields, blocks));
    return;
  }
  s.options = options;
  s.options.groupSize = resolvedGroupSize(options);  // HEAD stores what the file uses
  const EncoderOptions& o = s.options;
  std::vector<FieldInfo> table;
  for (const FieldInfo& f : fields) {
    const std::string where = "arrays: " + describeArray(f);
    if (f.name.empty()) throw Error("arrays: an array has no name");
    if (f.components < 1 || f.components > 1024)
      throw Error(where + " has " + std::to_string(f.components) + " components");
    if (uint8_t(f.association) > uint8_t(Association::Cell) || uint8_t(f.type) > uint8_t(ValueType::Float64))
      throw Error("arrays: array " + quoteName(f.name) + " has an unknown association or value type");
    for (const FieldInfo& g : table)
      if (g.name == f.name && g.association == f.association) throw Error(where + " is declared twice");
    FieldInfo t = f;
    t.coding = codingFor(o, f);
    table.push_back(std::move(t));
  }
  s.records.clear();
  s.segmentClosed = false;
  s.pending.clear();
  s.added = 0;
  s.segments.clear();
  s.stats = EncoderStats{};
  s.header = SequenceHeader{};
  s.header.options = o;
  s.header.fields = table;
  const std::vector<uint8_t> stat = s.buildSegment(firstFrame, numPoints, cells, "first frame", false);

  // HEAD: the first segment's counts and bounds (format 5 repeats them in
  // the segment table, with every later segment's).
  SequenceHeader& h = s.header;
  const SegmentRecord& seg = s.segment();
  h.numPoints = seg.numPoints;
  h.numCells = seg.numCells;
  for (int k = 0; k < 3; ++k) h.boundsMin[k] = seg.boundsMin[k], h.boundsMax[k] = seg.boundsMax[k];
  h.diagonal = seg.diagonal;

  s.writer.reset(new AwcFileWriter(path));
  s.writer->writeSection("HEAD", encodeHeader(h));
  s.segments.back().staticOffset = s.writer->writeSection("STAT", stat);

  const EncodedSegmentStats& ss = s.stats.segments.back();
  s.stats.numPoints = ss.numPoints;
  s.stats.baseVertices = ss.baseVertices;
  s.stats.levels = ss.levels;
  s.stats.diagonal = ss.diagonal;
  for (const FieldInfo& f : table) {
    EncodedFieldStats fs;
    fs.info = f;
    s.stats.fields.push_back(fs);
  }
}

const PolygonCells* Encoder::segmentCells() const {
  if (blocked_ || !impl_ || impl_->segments.empty()) return nullptr;
  return &impl_->cells;
}

void Encoder::startSegment(const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                           bool inheritParametricFrame) {
  if (blocked_)
    throw Error("spatial blocks: the mesh changes after time step " + std::to_string(blocked_->file.frames() - 1) + " (" +
                std::to_string(numPoints) + " points); a file of " + std::to_string(blocked_->file.numBlocks()) +
                " spatial blocks holds one mesh for the whole run: write it with one block");
  Impl& s = *impl_;
  refuseIfStopped("startSegment");
  if (!s.writer || s.finished) throw Error("encoder: startSegment() needs an open encoder");
  const int64_t next = s.added;
  if (next == s.segmentFirst)
    throw Error("encoder: startSegment() at time step " + std::to_string(next) +
                ": the current segment has no frame yet (a segment holds at least one)");
  const std::string where = "segment " + std::to_string(s.segments.size()) + " (from time step " +
                            std::to_string(next) + ")";
  try {
    s.codePending(s.added);  // the frames of the ending segment, its last one an anchor
  } catch (const std::exception& e) {
    stop(e);
    throw;
  }
  // The ending segment is closed (its last frame coded as an anchor): until
  // a new one starts, no frame can join it.
  s.segmentClosed = true;
  const std::vector<uint8_t> stat = s.buildSegment(firstFrame, numPoints, cells, where, inheritParametricFrame);
  try {
    s.segments.back().staticOffset = s.writer->writeSection("STAT", stat);
  } catch (const std::exception& e) {
    stop(e);
    throw;
  }
  s.segmentClosed = false;
}

// addFrame's passes: checkFrame; the arrays (encodeFields) and beside them,
// where the frame is an anchor, the pending frames' geometry (codeFrame:
// analysis, predictor, the stream at a fixed rate and measureCuts or
// encodeToTarget, the reference); then those frames written in time order.

void Encoder::Impl::checkFrame(size_t index, double time, const double* X, const std::vector<DataArray>& arrays,
                               const std::string& where) {
  const double previous = index > 0 ? recordOf(int64_t(index) - 1).time : 0.0;
  checkFrameTime(time, index > 0 ? &previous : nullptr, where);
  checkCoordinates(X, V, where);
  checkFrameArrays(header.fields, arrays, V, numCells, int64_t(index) == segmentFirst, index == 0, where, frameArrays);
}

EncodedFrameStats Encoder::Impl::frameStats(const FrameRecord& rec) const {
  const TruncationPoint& full = rec.table.back();
  EncodedFrameStats fs;
  fs.time = rec.time;
  fs.type = frameTypeLetter(rec.type);
  fs.geometryBytes = rec.geometryBytes;
  fs.rmse = full.rmse / diagonal();
  fs.maxError = full.maxError / diagonal();
  fs.kg = rec.spread > 0 ? 100.0 * full.rmse / rec.spread : 0;
  fs.predictorMask = rec.predictorMask;
  fs.parametricMask = rec.parametricMask;
  return fs;
}

// Each declared array's entry, appended to the payload in field order,
// and `beside` (if given) with them.  The arrays are coded side by side,
// one task each (each encoder has its own state; the transforms they share
// are read only), and `beside` is one more task (the frames' geometry,
// which reads and writes nothing an array's coding touches): their passes
// are partly serial (a bit-plane stream, the error checks, the integer
// coder), and one after the other they kept the second core idle for
// about a third of a million-vertex frame.  The bytes are those of coding
// them in order; an error is the first array's in field order, then
// beside's, as when they ran in that order.
void Encoder::Impl::encodeFields(bool intra, FrameRecord& rec, std::vector<uint8_t>& payload,
                                 const std::string& where, const std::function<void()>& beside) {
  const std::vector<FieldInfo>& table = header.fields;
  const size_t n = table.size();
  std::vector<FieldEntry> entries(n);
  std::vector<std::vector<uint8_t>> bytes(n);
  std::vector<std::exception_ptr> errors(n + 1);
  // Task 0 is beside (the largest, so it starts first), task 1 + k array k.
  auto task = [&](size_t t) {
    try {
      if (t == 0) {
        if (beside) beside();
      } else {
        const size_t k = t - 1;
        entries[k] = fieldEncoders[k].encode(frameArrays[k], intra, bytes[k], where + ": " + describeArray(table[k]));
      }
    } catch (...) {
      errors[t == 0 ? n : t - 1] = std::current_exception();
    }
  };
  WorkPool::shared().parallelFor(int64_t(n) + 1, 1, [&](int64_t b, int64_t e) {
    for (int64_t t = b; t < e; ++t) task(size_t(t));
  });
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);
  for (size_t k = 0; k < n; ++k) {
    const FieldEntry& e = entries[k];
    payload.insert(payload.end(), bytes[k].begin(), bytes[k].end());
    rec.fields.push_back(e);
    EncodedFieldStats& fs = stats.fields[k];
    fs.bytes += e.size;
    (e.kind == FieldEntry::Unchanged ? fs.unchangedFrames : e.lossy() ? fs.lossyFrames : fs.losslessFrames) += 1;
    fs.maxError = std::max(fs.maxError, double(e.maxError));
    fs.maxBound = std::max(fs.maxBound, double(e.bound));
  }
}

// Frame j (added, not yet coded): analysis, the coefficients as
// differences to its reference, the stream at the rate or target, and, if
// a later frame refers to it, its reconstruction at the reference cut
// (closed loop).
void Encoder::Impl::codeFrame(const PredictionStructure& ps, int64_t j) {
  PendingFrame& p = pending[size_t(j) - records.size()];
  FrameRecord& rec = p.rec;
  const FrameRole role = ps.role(j);
  const std::string where = describeStep(j, rec.time);
  SequenceModel& m = model;
  m.transform.analyze(p.X.data(), base.data(), det.data());
  uint32_t mask = 0, parametric = 0;
  if (role.type == FrameType::I) {
    parametric = chooseIntraPredictor();
    refs.predictIntra(m, parametric);
  } else if (role.type == FrameType::P) {
    mask = choosePredictor(role, rec.time);
    predictP(role, mask, rec.time);
    parametric = chooseParametricLevels(role);
    if (parametric) {
      // The levels M_par predicts need no second order.
      mask &= ~parametric;
      predictP(role, mask, rec.time);
      refs.takeParametricLevels(m, parametric);
    } else {
      predictP(role, mask, rec.time);
    }
  } else {
    const StoredReference* r0 = refs.find(role.ref0);
    const StoredReference* r1 = refs.find(role.ref1);
    if (!r0 || !r1) throw Error("encoder: internal error: B-frame references not kept");
    const double w = interpolationWeight(rec.time, recordOf(role.ref0).time, recordOf(role.ref1).time);
    const bool quadratic = options.quadraticInterpolation && role.ref2 >= 0;
    const StoredReference* r2 = quadratic ? refs.find(role.ref2) : nullptr;
    if (quadratic && !r2) throw Error("encoder: internal error: B-frame's third reference not kept");
    double q[3] = {};
    if (r2) quadraticWeights(rec.time, recordOf(role.ref0).time, recordOf(role.ref1).time, recordOf(role.ref2).time, q);
    mask = chooseBPredictor(role, *r0, *r1, w, r2, q);
    refs.predictB(m, *r0, *r1, w, mask, r2, q);
  }
  m.toCoefficients(base.data(), det.data(), refs.base(), refs.detail(), coef.data());
  rec.predictorMask = mask;
  rec.parametricMask = parametric;
  rec.type = role.type;
  rec.reference = role.ref0;
  targetClass = role.type == FrameType::I ? 0 : role.type == FrameType::P ? 1 : 1 + std::min(role.level, 14);
  std::vector<double> refValues;
  if (options.rateMode == RateMode::FixedBitsPerVertex) {
    p.stream = BitplaneEncoder::encode(coef.data(), m.layout, rec.maxAbs, bytesFor(options.bitsPerVertex), 0, true);
    measureCuts(p.X.data(), p.stream, rec, refValues);
  } else {
    p.stream = encodeToTarget(p.X.data(), rec, refValues, where);
  }
  p.stats = frameStats(rec);
  rec.geometryCrc = crc32(p.stream.data(), p.stream.size());
  if (role.isReference) {
    // Closed loop: later frames refer to this one at its reference cut.
    StoredReference& r = refs.acquire(j);
    refs.reconstruct(m, refValues.data(), r.base.data(), r.det.data());
  }
}

// Codes the frames added since the last anchor, the last of them (frame
// end - 1) an anchor: it first, then the B-frames between in bisection
// order; keeps as references only what later frames can refer to: that
// anchor and the one before it (a second-order predictor's R00).  Then
// writes them in time order (writePending).
void Encoder::Impl::codePending(int64_t end) {
  if (pending.empty()) return;
  codePendingGeometry(end);
  writePending();
}

void Encoder::Impl::codePendingGeometry(int64_t end) {
  const PredictionStructure ps(options, segmentFirst, end);
  const int64_t last = end - 1;
  codeFrame(ps, last);
  if (last > segmentFirst && ps.hierarchical()) {
    std::vector<int64_t> order;
    PredictionStructure::bisectionOrder(ps.anchorAtOrBefore(last - 1), last, order);
    for (int64_t j : order) codeFrame(ps, j);
  }
  const int64_t before = ps.role(last).ref0;
  std::vector<StoredReference*> drop;
  for (const auto& r : refs.entries())
    if (r->frame != last && r->frame != before) drop.push_back(r.get());
  for (StoredReference* r : drop) refs.release(r);
}

void Encoder::Impl::writePending() {
  for (PendingFrame& p : pending) writeFrame(p);
  pending.clear();
}

void Encoder::Impl::writeFrame(PendingFrame& p) {
  FrameRecord& rec = p.rec;
  std::vector<uint8_t> payload = std::move(p.stream);
  payload.insert(payload.end(), p.fields.begin(), p.fields.end());
  rec.payloadSize = payload.size();
  rec.offset = writer->writeSection("FRAM", payload);
  stats.frames.push_back(p.stats);
  records.push_back(std::move(rec));
}

void Encoder::addFrame(double time, const double* X, const std::vector<DataArray>& arrays) {
  refuseIfStopped("addFrame");
  if (blocked_) {
    blocked_->file.addFrame(time, X, arrays);  // the checks, before it records the frame
    try {
      blocked_->codeFrame(time, X, arrays);
    } catch (const std::exception& e) {
      stop(e);
      throw;
    }
    return;
  }
  Impl& s = *impl_;
  if (!s.writer || s.finished) throw Error("encoder: addFrame() needs an open encoder");
  const int64_t index = s.added;
  const std::string where = describeStep(index, time);
  if (s.segmentClosed)
    throw Error(where + ": the mesh given to startSegment() was refused, and the segment before it is closed: call "
                "startSegment() again with the new mesh");
  s.checkFrame(size_t(index), time, X, arrays, where);  // refuses before anything changes
  try {
    const PredictionStructure ps(s.options, s.segmentFirst, index + 1);
    const bool intra = ps.role(index).type == FrameType::I;

    s.pending.emplace_back();
    Impl::PendingFrame& p = s.pending.back();
    p.X.assign(X, X + 3 * s.V);
    p.rec.time = time;
    p.rec.spread = bfloat16Down(float(frameSpread(X, s.V)));
    // The arrays in time order, on their own chains (FieldCoder.h); beside
    // them, where this frame is an anchor, the geometry of the frames it
    // completes (its own included: the geometry reads no array).
    const bool anchor = ps.anchorByPosition(index);
    std::function<void()> geometry;
    if (anchor) geometry = [&s, index] { s.codePendingGeometry(index + 1); };
    // An array's chain restarts every kArrayChainFrames frames, not only
    // at keyframes: a step reached by a jump replays its entries from
    // there (docs/DESIGN.md, "Fields").
    const bool arraysIntra = intra || (index - s.segmentFirst) % kArrayChainFrames == 0;
    s.encodeFields(arraysIntra, p.rec, p.fields, where, geometry);
    ++s.added;
    if (anchor) s.writePending();
  } catch (const std::exception& e) {
    stop(e);
    throw;
  }
}

const EncoderStats& Encoder::finish() {
  refuseIfStopped("finish");
  if (blocked_) {
    try {
      return blocked_->finish();
    } catch (const Error& e) {
      if (blocked_->file.frames() == 0) throw;  // nothing to finish: still open
      stop(e);
      throw;
    } catch (const std::exception& e) {
      stop(e);
      throw;
    }
  }
  Impl& s = *impl_;
  if (!s.writer || s.finished) throw Error("encoder: finish() needs an open encoder");
  if (s.added == 0) throw Error("encoder: no frames were added");
  if (s.added == s.segmentFirst)  // a file's segments hold a frame at least
    throw Error("encoder: segment " + std::to_string(s.segments.size() - 1) + " (from time step " +
                std::to_string(s.added) + ") has no frame: add one before finish()");
  try {
    s.codePending(s.added);  // the last frames, the last one an anchor
    s.writer->finish(encodeIndex(s.records, s.segments));
  } catch (const std::exception& e) {
    stop(e);
    throw;
  }
  s.stats.fileBytes = s.writer->bytesWritten();
  s.finished = true;
  s.writer.reset();
  return s.stats;
}

const EncoderStats& Encoder::stats() const { return blocked_ ? blocked_->stats() : impl_->stats; }

} // namespace awc
