#include "sequence/DecoderSegment.h"

#include "container/StaticPart.h"
#include "container/ValueChecksum.h"
#include "entropy/StaticCodec.h"
#include "mesh/LevelRings.h"
#include "transform/ParametricGeometry.h"
#include "awc/Error.h"

#include <algorithm>
#include <string>

namespace awc {

namespace {

// "section STAT" (one segment) or "section STAT of segment k".
std::string sectionName(const AwcFileReader& file, size_t index) {
  return file.segments().size() > 1 ? "section STAT of segment " + std::to_string(index) : std::string("section STAT");
}

// Segment `index`'s STAT, parsed and checked against its segment record
// and HEAD (not yet its parametric frame).  previousCells: the previous
// segment's cells (needed where this one's are an edit of them).
StaticPart readStatic(AwcFileReader& file, size_t index, const PolygonCells* previousCells) {
  const SequenceHeader& h = file.header();
  const SegmentRecord& seg = file.segments()[index];
  const std::string section = sectionName(file, index);
  std::vector<uint8_t> bytes;
  file.readStaticPart(index, bytes);
  try {
    PreviousSegment previous;
    if (index > 0) {
      previous.numPoints = int64_t(file.segments()[index - 1].numPoints);
      previous.numCells = int64_t(file.segments()[index - 1].numCells);
      previous.cells = previousCells;
    }
    StaticPart sp = decodeStaticPart(bytes.data(), bytes.size(), int64_t(seg.numPoints), int64_t(seg.numCells),
                                     h.major, previous);
    // HEAD's option: the bits every segment used, or 0 (format 6:
    // automatic, each segment's own, which STAT holds).
    if (sp.quantizer.bits != h.options.parametricBits && !(h.major >= 6 && h.options.parametricBits == 0))
      throw Error(section + ": parametric frame quantized to " + std::to_string(sp.quantizer.bits) +
                  " bits, HEAD says " + std::to_string(h.options.parametricBits) + " (file corrupted)");
    const int64_t used = countUsedVertices(sp.cells);
    if (int64_t(seg.numPoints) > maxPointsFor(used))
      throw Error(section + ": " + std::to_string(seg.numPoints) + " points but the cells use only " +
                  std::to_string(used) + " (file corrupted)");
    return sp;
  } catch (const Error& e) {
    const std::string msg = e.what();
    throw Error(file.path() + ": " + (msg.rfind("section", 0) == 0 ? msg : section + ": " + msg));
  }
}

// The mesh and hierarchy of a parsed STAT, and the coded parametric frame
// decoded on them: connectivity first (placeholder positions), since the
// hierarchy orders the frame's coding.
void buildCoded(const StaticPart& sp, int64_t numPoints, TriangleMesh& mesh, ProgressiveHierarchy& hierarchy,
                LevelRings& rings, std::vector<double>* positions, const DecoderSegment::Progress& progress = {}) {
  std::vector<double> zeros(3 * size_t(numPoints), 0.0);
  mesh = TriangleMesh::fromPolygons(zeros.data(), numPoints, sp.cells, &sp.quadSplits);
  if (progress) progress(0.15, "hierarchy");
  hierarchy = ProgressiveHierarchy::deserialize(sp.hierarchyRecord.data(), sp.hierarchyRecord.size(), mesh, &rings);
  if (progress) progress(0.6, "parametric frame");
  if (positions) {
    const std::vector<int64_t> q =
        decodeParametricGeometry(sp.geometry.data(), sp.geometry.size(), hierarchy, rings, sp.quantizer.bits, sp.formatMajor);
    *positions = sp.quantizer.dequantize(q);
  }
}

// Segment k's cell and parametric frame sources, from its STAT's first
// bytes (format 5 on).
void sourcesOf(AwcFileReader& file, size_t k, CellSource& cells, ParametricSource& frame) {
  std::vector<uint8_t> bytes;
  file.readStaticPart(k, bytes);
  try {
    peekSources(bytes.data(), bytes.size(), cells, frame);
  } catch (const Error&) {
    throw Error(file.path() + ": " + sectionName(file, k) + ": unknown cell or parametric frame source (file corrupted)");
  }
}

// The last segment at or before index whose cells are coded (before
// format 5 every segment's are).
size_t codedCellsAtOrBefore(AwcFileReader& file, size_t index) {
  if (file.header().major < 5) return index;
  for (size_t base = index;; --base) {
    CellSource cells;
    ParametricSource frame;
    sourcesOf(file, base, cells, frame);
    if (cells == CellSource::Coded || base == 0) return base;
  }
}

// What a segment refers to of the previous one.
struct Resolved {
  PolygonCells cells;
  std::vector<double> positions;
};

// Segment index's cells and parametric frame without building its model:
// from the last segment at or before it that refers to nothing earlier
// (found from the STATs' source bytes), forward through the edits and
// inherited frames.  A coded frame is decoded only where a later segment
// of the walk inherits it, or it is index's own.
Resolved resolve(AwcFileReader& file, size_t index) {
  std::vector<ParametricSource> frames(index + 1);
  size_t base = index;
  for (;; --base) {
    CellSource cells;
    sourcesOf(file, base, cells, frames[base]);
    if ((cells == CellSource::Coded && frames[base] == ParametricSource::Coded) || base == 0) break;
  }
  Resolved r;
  for (size_t k = base; k <= index; ++k) {
    StaticPart sp = readStatic(file, k, k > base ? &r.cells : nullptr);
    const bool needed = k == index || frames[k + 1] == ParametricSource::Inherited;
    if (sp.source == ParametricSource::Inherited) {
      r.positions = inheritPositions(sp, r.positions);
    } else if (needed) {
      try {
        TriangleMesh mesh;
        ProgressiveHierarchy hierarchy;
        LevelRings rings;
        buildCoded(sp, int64_t(file.segments()[k].numPoints), mesh, hierarchy, rings, &r.positions);
      } catch (const Error& e) {
        throw Error(file.path() + ": " + sectionName(file, k) + ": " + e.what());
      }
    }
    r.cells = std::move(sp.cells);
  }
  return r;
}

} // namespace

PolygonCells segmentCells(AwcFileReader& file, size_t index) {
  PolygonCells cells;
  const size_t base = codedCellsAtOrBefore(file, index);
  for (size_t k = base; k <= index; ++k) {
    StaticPart sp = readStatic(file, k, k > base ? &cells : nullptr);
    cells = std::move(sp.cells);
  }
  return cells;
}

// The progress fractions are each stage's share of a million-vertex
// start-up (docs/BENCHMARKS.md, "decoder start-up").
std::unique_ptr<DecoderSegment> DecoderSegment::load(AwcFileReader& file, size_t index, const DecoderSegment* previous,
                                                     const Progress& progress) {
  if (progress) progress(0.0, "static part");
  std::unique_ptr<DecoderSegment> s(new DecoderSegment);
  s->index = index;
  const SequenceHeader& h = file.header();
  const SegmentRecord& seg = file.segments()[index];
  const std::string section = sectionName(file, index);
  // The previous segment's cells and frame: from the decoder's copy when it
  // holds that segment (playback), else rebuilt from the file.
  const bool held = previous && previous->index + 1 == index;
  Resolved before;
  if (index > 0 && !held && h.major >= 5) before = resolve(file, index - 1);
  // Held but its cells released: them alone from the file.
  if (index > 0 && held && previous->cellsReleased && h.major >= 5) before.cells = segmentCells(file, index - 1);
  const PolygonCells* previousCells =
      index == 0 ? nullptr : held && !previous->cellsReleased ? &previous->cells : &before.cells;
  StaticPart sp = readStatic(file, index, previousCells);
  try {
    TriangleMesh mesh;
    ProgressiveHierarchy hierarchy;
    LevelRings rings;
    std::vector<double> positions;
    const bool coded = sp.source == ParametricSource::Coded;
    if (progress) progress(0.05, "mesh");
    buildCoded(sp, int64_t(seg.numPoints), mesh, hierarchy, rings, coded ? &positions : nullptr, progress);
    if (!coded) positions = inheritPositions(sp, held ? previous->parametric : before.positions);
    mesh.setPositions(positions.data());
    if (file.hasValueChecksums() &&
        valueChecksum(mesh.positions().data(), mesh.positions().size()) != seg.staticChecksum)
      throw Error(section + ": the decoded parametric frame does not match the index checksum (file corrupted)");
    if (progress) progress(0.7, "wavelet model");
    s->model = makeSequenceModel(std::move(mesh), std::move(hierarchy), rings, h.options.transform, h.options.contexts);
    s->cells = std::move(sp.cells);
    // From here on the decoder reads M_par's positions only (a later
    // segment may inherit them): its triangles and the hierarchy served
    // the model's build (about 60 MB at a million vertices).
    s->parametric = s->model.mesh.positions();
    s->model.mesh = TriangleMesh();
    s->model.hierarchy = ProgressiveHierarchy();
  } catch (const Error& e) {
    const std::string msg = e.what();
    if (msg.rfind(file.path(), 0) == 0) throw;
    throw Error(file.path() + ": " + (msg.rfind("section", 0) == 0 ? msg : section + ": " + msg));
  }
  const SequenceModel& m = s->model;
  if (progress) progress(1.0, "first frame");
  s->references.init(m, s->parametric.data(), file.majorVersion() >= 12);
  const int64_t end = index + 1 < file.segments().size() ? file.segments()[index + 1].firstFrame
                                                         : int64_t(file.frames().size());
  s->structure = PredictionStructure(h.options, seg.firstFrame, end);
  // Playback holds a group's references on the way down its bisection and
  // the two anchors around it (a chain: the last two frames).
  if (s->structure.hierarchical()) {
    size_t depth = 0;
    while ((int64_t(1) << depth) < h.options.groupSize) ++depth;
    s->playbackCapacity = depth + 3;
  }
  s->referenceCapacity = s->playbackCapacity;
  for (const FieldInfo& f : h.fields) {
    FieldChain c;
    c.decoder = FieldDecoder(f, s->fieldTransforms.forField(m.transform, f),
                             f.association == Association::Point ? int64_t(seg.numPoints) : int64_t(seg.numCells),
                             &s->fieldShelf);
    s->fieldChains.push_back(std::move(c));
  }
  return s;
}

const DecoderSegment::FieldChain::Kept* DecoderSegment::FieldChain::nearest(int64_t start, int64_t i, double b) {
  Kept* best = nullptr;
  for (Kept& k : kept)
    if (k.budget == b && k.frame >= start && k.frame <= i && (!best || k.frame > best->frame)) best = &k;
  if (best) best->lastUse = ++clock;
  return best;
}

void DecoderSegment::FieldChain::keep(int64_t j, double b) {
  const uint64_t one = std::max<uint64_t>(1, decoder.memoryBytes());
  const size_t capacity = size_t(std::min<uint64_t>(keptLimit / one, uint64_t(kMaxKept)));
  if (capacity == 0) return;
  for (const Kept& k : kept)
    if (k.frame == j && k.budget == b) return;
  Kept* slot = nullptr;
  if (kept.size() < capacity) {
    slot = &kept.emplace_back();
  } else {
    slot = &*std::min_element(kept.begin(), kept.end(), [](const Kept& x, const Kept& y) { return x.lastUse < y.lastUse; });
  }
  slot->frame = j;
  slot->budget = b;
  slot->lastUse = ++clock;
  slot->state.copyStateFrom(decoder);  // an evicted slot's buffers are reused
}

void DecoderSegment::setReferenceMemory(uint64_t bytes) {
  // A kept reference is the frame's base coordinates and details (doubles).
  const uint64_t one = std::max<uint64_t>(1, sizeof(double) * uint64_t(model.numBase3() + model.numDetail3()));
  const uint64_t held = std::min<uint64_t>(bytes / one, uint64_t(1) << 20);
  referenceCapacity = std::max(playbackCapacity, size_t(held));
  // The arrays' kept states stay unless their room changes: the reader
  // sets the memory again at every step (it cleared them all before).
  const uint64_t limit = bytes / std::max<uint64_t>(1, fieldChains.size());
  for (FieldChain& c : fieldChains) {
    if (c.keptLimit == limit) continue;
    c.keptLimit = limit;
    c.kept.clear();
  }
}

} // namespace awc
