// Encoder: parametric frame -> static part; each frame -> analysis, I/P/B
// residual, embedded bit-plane stream cut by rate control, truncation table,
// closed-loop reference at the reference budget.  Under hierarchical groups
// (format 7) the frames since the last anchor wait until the next anchor
// arrives (or the segment ends); then the anchor and the B-frames between
// are coded in bisection order and written in time order.
#include "awc/Encoder.h"

#include "container/AwcFile.h"
#include "container/Crc32.h"
#include "container/ValueChecksum.h"
#include "container/FormatConstants.h"
#include "sequence/FieldCoder.h"
#include "sequence/EncoderChecks.h"
#include "sequence/InheritedFrame.h"
#include "transform/FieldTransform.h"
#include "transform/ParametricGeometry.h"
#include "sequence/RateControl.h"
#include "sequence/PredictionStructure.h"
#include "sequence/ReferenceStore.h"
#include "sequence/SequenceModel.h"
#include "entropy/StaticCodec.h"
#include "container/StaticPart.h"
#include "container/ByteStream.h"
#include "entropy/BitplaneCoder.h"
#include "awc/Error.h"
#include "awc/Metrics.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace awc {
namespace {

constexpr double kMaxCoordinate = 1e36;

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

struct Encoder::Impl {
  EncoderOptions options;
  SequenceHeader header;
  std::unique_ptr<AwcFileWriter> writer;
  std::vector<FrameRecord> records;
  std::vector<SegmentRecord> segments;
  EncoderStats stats;
  bool finished = false;
  // The current segment: its model, counts and first frame.
  SequenceModel model;
  int64_t V = 0, numCells = 0, segmentFirst = 0;
  // References (frames as the decoder reconstructs them) and scratch.
  ReferenceStore refs;
  // Frames added and not yet written (the first is frame records.size()):
  // under groups, those since the last anchor; each with its arrays already
  // coded (they are coded in time order, on their own chains).
  struct PendingFrame {
    std::vector<double> X;
    FrameRecord rec;
    std::vector<uint8_t> stream, fields;
    EncodedFrameStats stats;
  };
  std::vector<PendingFrame> pending;
  int64_t added = 0;  // frames given to addFrame
  FrameRecord& recordOf(int64_t j) {
    return j < int64_t(records.size()) ? records[size_t(j)] : pending[size_t(j) - records.size()].rec;
  }
  std::vector<double> base, det, coef, values, recBase, recDet, positions;
  // Fields: one transform per component count (they share the geometry's
  // stencils), one encoder per declared array.
  FieldTransformSet fieldTransforms;
  std::vector<FieldEncoder> fieldEncoders;
  std::vector<const DataArray*> frameArrays;
  ParametricQuantizer quantizer;  // the current segment's parametric quantizer
  // Under a target: the last stored size of each kind of frame (I, P, B by
  // bisection level), and the kind being coded.
  size_t lastTargetBytes[16] = {};
  int targetClass = 0;
  // A whole-run target: squared error and vertices of the stored frames so
  // far, and the rate-distortion slope (equalSlopeCut).
  double runSquaredError = 0, runVertices = 0, runLambda = 0;
  PolygonCells cells;             // the current segment's cells

  const SegmentRecord& segment() const { return segments.back(); }
  // The unit of relative errors for the whole file: the first frame's
  // diagonal (HEAD), in every segment, so a target means the same thing
  // before and after a mesh change (a segment's own diagonal is recorded).
  double diagonal() const { return header.diagonal; }
  size_t bytesFor(double bitsPerVertex) const { return std::max<size_t>(1, budgetBytes(bitsPerVertex, uint64_t(V))); }
  // Reconstructed positions from decoded coefficient values, on the chain's
  // current reference.
  const std::vector<double>& reconstruct(const double* v) {
    refs.reconstruct(model, v, recBase.data(), recDet.data());
    model.transform.synthesize(recBase.data(), recDet.data(), positions.data());
    return positions;
  }
  std::vector<uint8_t> buildSegment(const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                                    const std::string& where, bool inherit);
  void checkFrame(size_t index, double time, const double* X, const std::vector<DataArray>& arrays,
                  const std::string& where);
  std::vector<uint8_t> encodeToTarget(const double* X, FrameRecord& rec, std::vector<double>& refValues,
                                      const std::string& where);
  void measureCuts(const double* X, const std::vector<uint8_t>& stream, FrameRecord& rec,
                   std::vector<double>& refValues);
  EncodedFrameStats frameStats(const FrameRecord& rec) const;
  uint32_t choosePredictor(const FrameRole& role, double time);
  void predictP(const FrameRole& role, uint32_t mask, double time);
  void codeFrame(const PredictionStructure& ps, int64_t j);
  void codePending(int64_t end);
  void writeFrame(PendingFrame& p);
  double equalSlopeError(const std::vector<size_t>& cuts, const std::vector<TruncationPoint>& measured,
                         double allowed);
  void encodeFields(bool intra, FrameRecord& rec, std::vector<uint8_t>& payload, const std::string& where);
};

Encoder::Encoder() : impl_(new Impl) {}
Encoder::~Encoder() = default;

// A segment's static part from its parametric frame, quantized (both sides
// build everything from the quantized frame), and the encoder's state for
// it: model, reference chain, array encoders.  Appends the segment's record
// (without its STAT offset) and statistics; returns the STAT payload.
// `where` starts messages about the mesh ("first frame", "segment 2 ...").
// inherit: the segment may take the previous segment's parametric frame
// (InheritedFrame.h) where its mesh continues that one.
std::vector<uint8_t> Encoder::Impl::buildSegment(const double* firstFrame, int64_t numPoints,
                                                 const PolygonCells& cells, const std::string& where, bool inherit) {
  const EncoderOptions& o = options;
  TriangleMesh mesh;
  try {
    mesh = TriangleMesh::fromPolygons(firstFrame, numPoints, cells);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  const int64_t used = countUsedVertices(cells);
  if (numPoints > maxPointsFor(used))
    throw Error(where + ": " + std::to_string(numPoints - used) + " of the " + std::to_string(numPoints) +
                " points are in no cell; AWC compresses surfaces and keeps at most " +
                std::to_string(maxPointsFor(used) - used) + " unused points");
  SegmentRecord seg;
  seg.firstFrame = added;
  seg.numPoints = uint64_t(numPoints);
  seg.numCells = uint64_t(cells.numCells());
  for (int k = 0; k < 3; ++k) seg.boundsMin[k] = INFINITY, seg.boundsMax[k] = -INFINITY;
  for (int64_t v = 0; v < numPoints; ++v)
    for (int k = 0; k < 3; ++k) {
      seg.boundsMin[k] = std::min(seg.boundsMin[k], firstFrame[3 * v + k]);
      seg.boundsMax[k] = std::max(seg.boundsMax[k], firstFrame[3 * v + k]);
    }
  double d2 = 0;
  for (int k = 0; k < 3; ++k) d2 += (seg.boundsMax[k] - seg.boundsMin[k]) * (seg.boundsMax[k] - seg.boundsMin[k]);
  seg.diagonal = std::sqrt(d2);
  refuseDegenerateFirstFrame(mesh, firstFrame, seg.diagonal, where);

  StaticPart sp;
  InheritedFrame inherited;
  const bool inherits = inherit && !segments.empty() &&
                        inheritParametricFrame(model.mesh.positions(), quantizer, mesh, inherited);
  std::vector<int64_t> q;
  if (inherits) {
    // The previous frame's dequantized positions, exactly, and the new
    // vertices' on its grid: nothing else to code.
    sp.quantizer = quantizer;
    sp.source = ParametricSource::Inherited;
    sp.keptVertices = inherited.keptVertices;
    sp.added = std::move(inherited.added);
    mesh.setPositions(inherited.positions.data());
  } else {
    sp.quantizer = ParametricQuantizer::fit(firstFrame, numPoints,
                                            o.parametricBits ? o.parametricBits : automaticParametricBits(mesh));
    q = sp.quantizer.quantize(firstFrame, numPoints);
    mesh.setPositions(sp.quantizer.dequantize(q).data());
  }
  ProgressiveHierarchy hierarchy = ProgressiveHierarchy::build(mesh, o.hierarchy);
  sp.cells = cells;
  sp.quadSplits = mesh.quadSplits();
  if (!inherits) sp.geometry = encodeParametricGeometry(q, mesh, hierarchy, sp.quantizer.bits);
  sp.hierarchyRecord = hierarchy.serialize();
  quantizer = sp.quantizer;
  StaticPartSizes sizes;
  // The cells as an edit of the previous segment's where that is smaller
  // (a tear changes a few in place): a segment costs what changed.
  std::vector<uint8_t> stat = encodeStaticPart(sp, sizes, segments.empty() ? nullptr : &this->cells);
  this->cells = cells;

  model = makeSequenceModel(std::move(mesh), std::move(hierarchy), o.transform, o.contexts);
  seg.staticChecksum = valueChecksum(model.mesh.positions().data(), model.mesh.positions().size());
  V = numPoints;
  numCells = cells.numCells();
  segmentFirst = seg.firstFrame;
  std::fill(std::begin(lastTargetBytes), std::end(lastTargetBytes), 0);
  const size_t nb = model.numBase3(), nd = model.numDetail3(), n = model.numCoefficients();
  refs.init(model);
  base.assign(nb, 0), det.assign(nd, 0);
  recBase.assign(nb, 0), recDet.assign(nd, 0), coef.assign(n, 0), values.assign(n, 0);
  positions.assign(3 * size_t(numPoints), 0);
  // The arrays start over on the new mesh: nothing refers to the previous
  // segment's values.
  fieldTransforms = FieldTransformSet{};
  fieldEncoders.clear();
  for (const FieldInfo& f : header.fields)
    fieldEncoders.emplace_back(f, fieldTransforms.forField(model.transform, f),
                               f.association == Association::Point ? numPoints : numCells);

  EncodedSegmentStats ss;
  ss.firstFrame = seg.firstFrame;
  ss.numPoints = numPoints;
  ss.numCells = numCells;
  ss.baseVertices = model.transform.numBase();
  ss.levels = model.transform.numLevels();
  ss.staticBytes = stat.size();
  ss.connectivityBytes = sizes.connectivity;
  ss.parametricGeometryBytes = sizes.geometry;
  ss.hierarchyBytes = sizes.hierarchy;
  ss.diagonal = seg.diagonal;
  ss.inheritedParametricFrame = inherits;
  ss.editedCells = sizes.cellsEdited;
  stats.segments.push_back(ss);
  stats.staticBytes += ss.staticBytes;
  stats.connectivityBytes += ss.connectivityBytes;
  stats.parametricGeometryBytes += ss.parametricGeometryBytes;
  stats.hierarchyBytes += ss.hierarchyBytes;
  segments.push_back(seg);
  return stat;
}

void Encoder::open(const std::string& path, const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                   const EncoderOptions& options, const std::vector<FieldInfo>& fields) {
  Impl& s = *impl_;
  if (s.writer) throw Error("encoder: already open");
  validateOptions(options);
  const EncoderOptions& o = options;
  s.options = o;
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

void Encoder::startSegment(const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                           bool inheritParametricFrame) {
  Impl& s = *impl_;
  if (!s.writer || s.finished) throw Error("encoder: startSegment() needs an open encoder");
  const int64_t next = s.added;
  if (next == s.segmentFirst)
    throw Error("encoder: startSegment() at time step " + std::to_string(next) +
                ": the current segment has no frame yet (a segment holds at least one)");
  const std::string where = "segment " + std::to_string(s.segments.size()) + " (from time step " +
                            std::to_string(next) + ")";
  s.codePending(s.added);  // the frames of the ending segment, its last one an anchor
  const std::vector<uint8_t> stat = s.buildSegment(firstFrame, numPoints, cells, where, inheritParametricFrame);
  s.segments.back().staticOffset = s.writer->writeSection("STAT", stat);
}

// addFrame's passes, in order: checkFrame, (analysis), the stream at a
// fixed rate and measureCuts, or encodeToTarget; recordStats, (reference),
// encodeFields.

void Encoder::Impl::checkFrame(size_t index, double time, const double* X, const std::vector<DataArray>& arrays,
                               const std::string& where) {
  if (!std::isfinite(time)) throw Error(where + ": time value is not finite");
  if (index > 0 && !(time > recordOf(int64_t(index) - 1).time))
    throw Error(where + ": time values must increase (previous " + formatNumber(recordOf(int64_t(index) - 1).time) + ")");
  // The index stores errors and spreads as float32: coordinates must keep
  // them finite (1e36 leaves room for differences and sums).
  for (int64_t i = 0; i < 3 * V; ++i) {
    if (!std::isfinite(X[i])) throw Error(where + ": vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
    if (std::fabs(X[i]) > kMaxCoordinate)
      throw Error(where + ": vertex " + std::to_string(i / 3) + " has the coordinate " + formatNumber(X[i]) +
                  ", beyond the +-1e36 AWC can store errors for");
  }
  // Every array must be a declared field, at most once; the first frame
  // carries them all.
  const std::vector<FieldInfo>& table = header.fields;
  frameArrays.assign(table.size(), nullptr);
  for (const DataArray& a : arrays) {
    validateArray(a, V, numCells, where);
    size_t k = 0;
    while (k < table.size() && !(table[k].name == a.name && table[k].association == a.association)) ++k;
    const std::string what = where + ": " + describeArray(fieldInfoOf(a));
    if (k == table.size()) throw Error(what + " was not declared when the file was opened");
    if (frameArrays[k]) throw Error(what + " is given twice");
    if (a.type != table[k].type || a.components != table[k].components)
      throw Error(what + " changed its type or component count");
    frameArrays[k] = &a;
  }
  if (int64_t(index) == segmentFirst)
    for (size_t k = 0; k < table.size(); ++k)
      if (!frameArrays[k])
        throw Error(where + ": " + describeArray(table[k]) + " is missing from the first frame" +
                    (index == 0 ? "" : " of a segment"));
}

// Under an error target: the frame's coefficients coded, and cut to the
// least bytes that meet the target, from a few decoding passes (a
// bisection of whole decodes ran at 15 frames/s on the 16k-vertex cloth;
// what costs is each measurement: synthesis and error, ~1 ms there).
//   The stream is coded up to 2.5x the last frame of its type (I or P):
//   the size the target needs moves slowly from frame to frame.
//   Pass 1 measures the truncationPoints largest cuts sqrt(2) apart; they
//   become the truncation table below the chosen size.  If even the smallest meets
//   the target, it runs again below it; if the largest fails on a capped
//   stream, the stream is coded whole and it runs again.
//   Between the two cuts that bracket the target the error is close to a
//   power of the size: interpolating log(error) over log(bytes) estimates
//   the cut, refined below by regula falsi.
// The chosen size is always one whose measured error meets the target (at
// worst the bracket's upper cut), so the promise holds exactly as before.
// Fills rec's sizes and table and refValues, as measureCuts does.
std::vector<uint8_t> Encoder::Impl::encodeToTarget(const double* X, FrameRecord& rec, std::vector<double>& refValues,
                                                   const std::string& where) {
  const int kPassCuts = std::max(options.truncationPoints, 2);
  const EncoderOptions& o = options;
  const size_t n = model.numCoefficients();
  size_t& last = lastTargetBytes[targetClass];
  size_t cap = last > 0 && last < SIZE_MAX / 4 ? size_t(2.5 * double(last)) + 64 : SIZE_MAX;
  std::vector<uint8_t> stream = BitplaneEncoder::encode(coef.data(), model.layout, rec.maxAbs, cap, 0, true);
  // A whole-run target: this frame may spend what the frames before left
  // of the run's squared-error budget (so every prefix of the run meets
  // the target), measured as its mean squared error against that budget.
  const bool run = o.rateMode == RateMode::SequenceRmse;
  const double allowed = o.targetError * diagonal() * o.targetError * diagonal();  // per vertex
  const double budget = run ? (allowed * (runVertices + double(V)) - runSquaredError) / double(V) : 0;
  double frameMse = budget;  // what this frame aims at (equalSlopeError lowers it)
  auto ratioOf = [&](const FrameError& e) {
    if (run) return e.rmse * e.rmse / frameMse;
    return targetRatio(o.rateMode, o.targetError, e.rmse, e.maxError, rec.spread, diagonal());
  };
  std::vector<size_t> cuts;
  std::vector<TruncationPoint> measured;
  std::vector<double> ratio;
  // The cuts form one series from `top` (format 6 stores it as anchor and
  // first member); ks[j] is the member index of cuts[j].
  std::vector<uint32_t> ks;
  uint64_t top = stream.size();
  uint32_t kBegin = 0;
  for (;;) {
    std::vector<size_t> pass;
    std::vector<uint32_t> pk;
    uint64_t c = top;
    for (uint32_t k = 0; k < kBegin; ++k) c = format::nextTruncationCut(c);
    for (uint32_t k = kBegin; k < kBegin + kPassCuts; ++k, c = format::nextTruncationCut(c)) {
      if (k > 0 && c < 8) break;
      pass.push_back(size_t(c));
      pk.push_back(k);
    }
    if (pass.empty()) break;
    std::reverse(pass.begin(), pass.end());
    std::reverse(pk.begin(), pk.end());
    std::vector<TruncationPoint> pm(pass.size());
    std::vector<double> pr(pass.size());
    BitplaneDecoder::decode(stream.data(), pass.back(), rec.maxAbs, model.layout, values.data(), pass,
                            [&](size_t k, const double* v) {
                              const FrameError e = frameError(X, reconstruct(v).data(), V);
                              pm[k] = {uint32_t(pass[k]), float(e.rmse), float(e.maxError)};
                              pr[k] = ratioOf(e);
                            });
    if (kBegin == 0 && !(pr.back() <= 1) && stream.size() >= cap) {  // the cap was too low: code it whole
      stream = BitplaneEncoder::encode(coef.data(), model.layout, rec.maxAbs, SIZE_MAX, 0, true);
      cap = SIZE_MAX;
      top = stream.size();
      continue;
    }
    // Below what this pass measured, keeping what it found above.
    pass.insert(pass.end(), cuts.begin(), cuts.end());
    pk.insert(pk.end(), ks.begin(), ks.end());
    pm.insert(pm.end(), measured.begin(), measured.end());
    pr.insert(pr.end(), ratio.begin(), ratio.end());
    cuts.swap(pass), ks.swap(pk), measured.swap(pm), ratio.swap(pr);
    kBegin = ks.front() + 1;
    if (ratio.front() <= 1 && cuts.front() >= 16 && kBegin < 60) continue;
    break;
  }
  if (!(ratio.back() <= 1))
    throw Error(where + ": the target error " + formatNumber(o.targetError) +
                " is below what 31-bit coefficients can reach");
  // The smallest measured cut from which every larger one meets it.
  auto lowestMeeting = [&] {
    size_t h = cuts.size() - 1;
    while (h > 0 && ratio[h - 1] <= 1) --h;
    return h;
  };
  // Under a whole-run target: the measured cuts against a new aim.
  auto aimAt = [&](double mse) {
    frameMse = mse;
    for (size_t k = 0; k < cuts.size(); ++k) ratio[k] = double(measured[k].rmse) * double(measured[k].rmse) / frameMse;
  };
  size_t hi = lowestMeeting();
  if (run) {
    // The frame's error where the run's slope touches its measured curve,
    // within the budget; then the least bytes that reach it, as for a
    // per-frame target.
    aimAt(std::min(budget, equalSlopeError(cuts, measured, allowed)));
    hi = lowestMeeting();
    if (!(ratio[hi] <= 1)) {  // below every measured cut: the budget itself
      aimAt(budget);
      hi = lowestMeeting();
    }
  }
  const size_t up = cuts[hi];
  // Regula falsi in log-log, aiming 1 % above the first estimate (the curve
  // is convex there, so an estimate tends to fall short) and 1 % more after
  // each miss: at most four measurements, each a decode to the candidate.
  // On the 16k-vertex cloth it measures 1.8 per frame, and the files come
  // out 1.5 % larger than a bisection's (docs/BENCHMARKS.md).
  size_t chosen = up;
  TruncationPoint chosenPoint = measured[hi];
  std::vector<double> chosenValues;
  auto measureAt = [&](size_t c, TruncationPoint& t) {
    BitplaneDecoder::decode(stream.data(), c, rec.maxAbs, model.layout, values.data());
    const FrameError e = frameError(X, reconstruct(values.data()).data(), V);
    t = {uint32_t(c), float(e.rmse), float(e.maxError)};
    return ratioOf(e);
  };
  if (hi > 0) {
    double lo = double(cuts[hi - 1]), rl = ratio[hi - 1], ub = double(up), ru = ratio[hi];
    for (int step = 0; step < 4; ++step) {
      double estimate = std::sqrt(lo * ub);
      if (ru > 0 && std::isfinite(rl) && rl > ru)
        estimate = std::exp(std::log(lo) + std::log(rl) * (std::log(ub) - std::log(lo)) / (std::log(rl) - std::log(ru)));
      const size_t c = size_t(std::llround((1.01 + 0.01 * step) * estimate));
      if (double(c) <= lo || double(c) >= ub) break;
      TruncationPoint t;
      const double r = measureAt(c, t);
      if (r <= 1) {
        chosen = c, chosenPoint = t, chosenValues = values;
        break;
      }
      lo = double(c), rl = r;
    }
  }
  if (chosen == up) {  // the bracket's upper cut: its values
    chosenValues.resize(n);
    BitplaneDecoder::decode(stream.data(), up, rec.maxAbs, model.layout, chosenValues.data());
  }
  // The reference budget's cut, where it lies below.
  const size_t refBudget = o.referenceBitsPerVertex > 0 ? bytesFor(o.referenceBitsPerVertex) : SIZE_MAX;
  TruncationPoint refPoint;
  std::vector<double> refSnapshot;
  if (refBudget < chosen) {
    measureAt(refBudget, refPoint);
    refSnapshot = values;
  }
  stream.resize(chosen);
  last = chosen;
  if (run) {  // the run's account, and the slope for the next frame
    runSquaredError += double(V) * double(chosenPoint.rmse) * double(chosenPoint.rmse);
    runVertices += double(V);
    const double mean = runSquaredError / runVertices;
    runLambda *= std::clamp(mean / allowed, 0.7, 1.4);
  }
  const size_t refCut = std::min(chosen, refBudget);
  refValues = refCut == chosen ? chosenValues : refSnapshot;
  rec.geometryBytes = uint32_t(chosen);
  rec.referenceBytes = uint32_t(refCut);
  // The table: pass 1's cuts below the chosen size (the largest ones, a
  // run of the series), the reference cut, the stored size.
  const size_t kept = std::min(hi, size_t(std::max(o.truncationPoints - 1, 0)));
  for (size_t k = hi - kept; k < hi; ++k) rec.table.push_back(measured[k]);
  rec.tableAnchor = uint32_t(top);
  rec.tableFirst = kept > 0 ? ks[hi - 1] : 1;
  if (refCut < chosen) rec.table.push_back(refPoint);
  rec.table.push_back(chosenPoint);
  std::sort(rec.table.begin(), rec.table.end(),
            [](const TruncationPoint& a, const TruncationPoint& b) { return a.bytes < b.bytes; });
  rec.table.erase(std::unique(rec.table.begin(), rec.table.end(),
                              [](const TruncationPoint& a, const TruncationPoint& b) { return a.bytes == b.bytes; }),
                  rec.table.end());
  rec.coefficientChecksum = valueChecksum(chosenValues.data(), n);
  return stream;
}

// The truncation table (stored size, then down by sqrt(2) per point, and
// the reference cut) with the errors measured at each cut, in one decoding
// pass; refValues receives the coefficients at the reference cut, values
// those of the whole stream.
void Encoder::Impl::measureCuts(const double* X, const std::vector<uint8_t>& stream, FrameRecord& rec,
                                std::vector<double>& refValues) {
  const size_t refCut = options.referenceBitsPerVertex > 0
                          ? std::min(stream.size(), bytesFor(options.referenceBitsPerVertex))
                          : stream.size();
  rec.geometryBytes = uint32_t(stream.size());
  rec.referenceBytes = uint32_t(refCut);
  std::vector<size_t> cuts;
  uint64_t c = stream.size();
  for (int k = 0; k < options.truncationPoints; ++k, c = format::nextTruncationCut(c)) {
    if (c < 8 && k > 0) break;
    cuts.push_back(size_t(c));
  }
  rec.tableAnchor = 0;  // the stored size
  rec.tableFirst = 1;
  cuts.push_back(refCut);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  const size_t n = model.numCoefficients();
  refValues.assign(n, 0.0);
  BitplaneDecoder::decode(stream.data(), stream.size(), rec.maxAbs, model.layout, values.data(), cuts,
                          [&](size_t k, const double* v) {
                            if (cuts[k] == refCut) std::copy(v, v + n, refValues.begin());
                            const FrameError e = frameError(X, reconstruct(v).data(), V);
                            rec.table.push_back({uint32_t(cuts[k]), float(e.rmse), float(e.maxError)});
                          });
  rec.coefficientChecksum = valueChecksum(values.data(), n);
}

// Under a whole-run target: the squared error per vertex at which this
// frame's rate-distortion curve has the run's slope lambda (bits per unit
// of squared error per vertex).  Equal slopes spread the bits where they
// buy the most error: a frame whose error falls fast with its bytes gets
// more of them.  Between two measured cuts the curve is taken as a power
// law R = R_a (D / D_a)^beta (straight in log-log), whose slope 8 dR/dD =
// -lambda V has one solution.  lambda starts at the high-rate model's
// slope at the target, 3 / (2 ln 2 E) (three coordinates, each 1/2 log2
// of its variance over its distortion), and follows the run's mean error
// (addFrame's update).
double Encoder::Impl::equalSlopeError(const std::vector<size_t>& cuts, const std::vector<TruncationPoint>& measured,
                                      double allowed) {
  if (!(runLambda > 0)) runLambda = 3.0 / (2.0 * std::log(2.0) * allowed);
  // cuts ascend, errors fall: segment (a, b) with a the smaller cut.
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double Ra = double(cuts[k]), Rb = double(cuts[k + 1]);
    const double Da = double(measured[k].rmse) * double(measured[k].rmse);
    const double Db = double(measured[k + 1].rmse) * double(measured[k + 1].rmse);
    if (!(Ra > 0 && Db > 0 && Da > Db)) continue;
    const double beta = std::log(Rb / Ra) / std::log(Db / Da);  // < 0
    const double D = Da * std::pow(-runLambda * double(V) * Da / (8.0 * beta * Ra), 1.0 / (beta - 1.0));
    if (D <= Da && D >= Db) return D;
  }
  return allowed;
}

// A P-frame's temporal predictor, part by part (base, each detail level):
// second order (2 R(t-1) - R(t-2)) where it codes cheaper.  The cost of a
// part is estimated as sum 1/2 log2(1 + (c / D)^2) over its residual
// coefficients c, the rate of a Gaussian source at distortion D (D: the
// previous frame's stored RMSE, what this frame will be coded to): a
// residual below the coding noise costs nothing either way, so the
// extrapolation, which doubles the previous frames' noise, wins only
// where the motion it predicts is larger than that noise (smooth motion
// at coarse levels).  It must be 5 % cheaper to be chosen.  Comparing plain
// residual energies instead made chicken crossing 7 % larger at RMSE 1e-4
// (alternating choices); this rule leaves it within 0.5 % of first order
// and makes the simulated scenes 3-5 % smaller (docs/BENCHMARKS.md).
// Leaves coef to be overwritten by the caller.
uint32_t Encoder::Impl::choosePredictor(const FrameRole& role, double time) {
  if (!options.secondOrderPrediction || role.type != FrameType::P || recordOf(role.ref0).type != FrameType::P) return 0;
  const SequenceModel& m = model;
  const uint32_t all = ReferenceStore::allParts(m);
  const size_t off = m.numMotion3() + m.numBase3();
  const auto& lo = m.transform.levelOffsets();
  const float lastStoredRmse = recordOf(role.ref0).table.back().rmse;  // the reference's, on this chain
  const double d = lastStoredRmse > 0 ? lastStoredRmse : 1e-12 * diagonal();
  const double inv2 = 1.0 / (d * d);
  auto sums = [&](uint32_t mask, std::vector<double>& out) {
    predictP(role, mask, time);
    m.toCoefficients(base.data(), det.data(), refs.base(), refs.detail(), coef.data());
    out.assign(lo.size(), 0.0);  // [0] base, [1 + l] level l
    auto cost = [&](double c) { return std::log1p(c * c * inv2); };  // natural units: only compared
    for (size_t i = 0; i < off; ++i) out[0] += cost(coef[i]);
    for (size_t l = 0; l + 1 < lo.size(); ++l)
      for (size_t i = off + 3 * size_t(lo[l]); i < off + 3 * size_t(lo[l + 1]); ++i) out[l + 1] += cost(coef[i]);
  };
  std::vector<double> first, second;
  sums(0, first);
  sums(all, second);
  uint32_t mask = 0;
  for (size_t p = 0; p < first.size() && p < 32; ++p)
    if (second[p] < 0.95 * first[p]) mask |= uint32_t(1) << p;
  return mask & all;
}

// A P-frame's reference under `mask`: its reference frame R0, extrapolated
// from R0's own reference on the masked parts (ReferenceStore.h).
void Encoder::Impl::predictP(const FrameRole& role, uint32_t mask, double time) {
  const StoredReference* r0 = refs.find(role.ref0);
  if (!r0) throw Error("encoder: internal error: reference frame " + std::to_string(role.ref0) + " not kept");
  const StoredReference* r00 = nullptr;
  double factor = -1;
  if (mask) {
    const int64_t j00 = recordOf(role.ref0).reference;
    r00 = refs.find(j00);
    if (usesGroups(options)) factor = extrapolationFactor(time, recordOf(role.ref0).time, recordOf(j00).time);
  }
  refs.predictP(model, *r0, r00, mask, factor);
}

EncodedFrameStats Encoder::Impl::frameStats(const FrameRecord& rec) const {
  const TruncationPoint& full = rec.table.back();
  EncodedFrameStats fs;
  fs.time = rec.time;
  fs.type = rec.type == FrameType::I ? 'I' : rec.type == FrameType::P ? 'P' : 'B';
  fs.geometryBytes = rec.geometryBytes;
  fs.rmse = full.rmse / diagonal();
  fs.maxError = full.maxError / diagonal();
  fs.kg = rec.spread > 0 ? 100.0 * full.rmse / rec.spread : 0;
  fs.predictorMask = rec.predictorMask;
  return fs;
}

// Each declared array's entry, appended to the payload in field order.
void Encoder::Impl::encodeFields(bool intra, FrameRecord& rec, std::vector<uint8_t>& payload,
                                 const std::string& where) {
  const std::vector<FieldInfo>& table = header.fields;
  for (size_t k = 0; k < table.size(); ++k) {
    const FieldEntry e = fieldEncoders[k].encode(frameArrays[k], intra, payload, where + ": " + describeArray(table[k]));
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
  uint32_t mask = 0;
  if (role.type == FrameType::I) {
    refs.predictIntra(m);
  } else if (role.type == FrameType::P) {
    mask = choosePredictor(role, rec.time);
    predictP(role, mask, rec.time);
  } else {
    const StoredReference* r0 = refs.find(role.ref0);
    const StoredReference* r1 = refs.find(role.ref1);
    if (!r0 || !r1) throw Error("encoder: internal error: B-frame references not kept");
    refs.predictB(m, *r0, *r1, interpolationWeight(rec.time, recordOf(role.ref0).time, recordOf(role.ref1).time));
  }
  m.toCoefficients(base.data(), det.data(), refs.base(), refs.detail(), coef.data());
  rec.predictorMask = mask;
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
// order.  Then writes them in time order, and keeps as references only
// what later frames can refer to: that anchor and the one before it (a
// second-order predictor's R00).
void Encoder::Impl::codePending(int64_t end) {
  if (pending.empty()) return;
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
  Impl& s = *impl_;
  if (!s.writer || s.finished) throw Error("encoder: addFrame() needs an open encoder");
  const int64_t index = s.added;
  const std::string where = describeStep(index, time);
  s.checkFrame(size_t(index), time, X, arrays, where);
  const PredictionStructure ps(s.options, s.segmentFirst, index + 1);
  const bool intra = ps.role(index).type == FrameType::I;

  Impl::PendingFrame p;
  p.X.assign(X, X + 3 * s.V);
  p.rec.time = time;
  p.rec.spread = bfloat16Down(float(frameSpread(X, s.V)));
  // The arrays in time order, on their own chains (FieldCoder.h).
  s.encodeFields(intra, p.rec, p.fields, where);
  s.pending.push_back(std::move(p));
  ++s.added;
  if (ps.anchorByPosition(index)) s.codePending(index + 1);
}

const EncoderStats& Encoder::finish() {
  Impl& s = *impl_;
  if (!s.writer || s.finished) throw Error("encoder: finish() needs an open encoder");
  if (s.added == 0) throw Error("encoder: no frames were added");
  s.codePending(s.added);  // the last frames, the last one an anchor
  s.writer->finish(encodeIndex(s.records, s.segments));
  s.stats.fileBytes = s.writer->bytesWritten();
  s.finished = true;
  s.writer.reset();
  return s.stats;
}

const EncoderStats& Encoder::stats() const { return impl_->stats; }

} // namespace awc
