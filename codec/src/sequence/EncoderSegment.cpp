// Encoder::Impl's segments: a segment's static part from its parametric
// frame (the quantizer's grid, the hierarchy, the cells) and the encoder's
// state for it, committed only once everything that can refuse the mesh
// has run.
#include "sequence/EncoderImpl.h"
#include "mesh/LevelRings.h"

#include <algorithm>
#include <cmath>

namespace awc {

// The coarsest grid the error target allows M_par (format 11): its
// rounding is what an I-frame predicted from M_par's details cannot
// predict, and where it exceeds the target every I-frame codes it as noise
// (chicken crossing at RMSE 1e-4 on 13 bits: its first frame 5.2 bits per
// vertex, on 14 bits 0.02).  Rounding to a step h moves a vertex by h / 2
// RMS (at most sqrt(3) h / 2): a step of 0.7 x an RMSE target keeps it at
// 0.35 of the target, 0.3 x a max-error target at a quarter of it.  Of the
// factors measured (0.5, 0.7, 1) 0.7 gave the smallest files on all five
// benchmark sequences (docs/BENCHMARKS.md); again with format 13's scales
// (0.6 the same files, 0.85 the ball +1.3 %, 1 chicken +13.7 %).  Fixed rates and KG targets
// leave the grid to the mesh's edges.
double Encoder::Impl::largestParametricStep(const SegmentRecord& seg) const {
  const double unit = segments.empty() ? seg.diagonal : diagonal();  // every target's unit: frame 0's diagonal
  const double e = options.targetError * unit;
  switch (options.rateMode) {
  case RateMode::RelativeRmse:
  case RateMode::SequenceRmse:
    return 0.7 * e;
  case RateMode::MaxError:
    return 0.3 * e;
  default:
    return 0;
  }
}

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
  // The parametric frame's coordinates are refused as a frame's are: open()
  // and startSegment() take it apart from the frames (the encoder fuzzer's
  // series opened on 1e150 and then coded a sane first frame against it,
  // writing an infinite error the reader refused).
  checkCoordinates(firstFrame, numPoints, where);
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
    sp.quantizer = ParametricQuantizer::fit(
      firstFrame, numPoints, o.parametricBits ? o.parametricBits : automaticParametricBits(mesh, largestParametricStep(seg)));
    q = sp.quantizer.quantize(firstFrame, numPoints);
    mesh.setPositions(sp.quantizer.dequantize(q).data());
  }
  LevelRings rings;
  ProgressiveHierarchy hierarchy = ProgressiveHierarchy::build(mesh, o.hierarchy, &rings);
  sp.cells = cells;
  sp.quadSplits = mesh.quadSplits();
  if (!inherits) sp.geometry = encodeParametricGeometry(q, hierarchy, rings, sp.quantizer.bits);
  sp.hierarchyRecord = hierarchy.serialize();
  StaticPartSizes sizes;
  // The cells as an edit of the previous segment's where that is smaller
  // (a tear changes a few in place): a segment costs what changed.
  std::vector<uint8_t> stat = encodeStaticPart(sp, sizes, segments.empty() ? nullptr : &this->cells);
  SequenceModel built = makeSequenceModel(std::move(mesh), std::move(hierarchy), rings, o.transform, o.contexts);

  // Nothing above changed the encoder: a mesh refused there leaves it as
  // it was (Encoder.h).  From here on the segment is the current one.
  quantizer = sp.quantizer;
  this->cells = cells;
  model = std::move(built);
  seg.staticChecksum = valueChecksum(model.mesh.positions().data(), model.mesh.positions().size());
  V = numPoints;
  numCells = cells.numCells();
  segmentFirst = seg.firstFrame;
  std::fill(std::begin(lastTargetBytes), std::end(lastTargetBytes), 0);
  const size_t nb = model.numBase3(), nd = model.numDetail3(), n = model.numCoefficients();
  refs.init(model, model.mesh.positions().data(), true);
  base.assign(nb, 0), det.assign(nd, 0);
  recBase.assign(nb, 0), recDet.assign(nd, 0), coef.assign(n, 0), values.assign(n, 0);
  positions.assign(3 * size_t(numPoints), 0);
  // The arrays start over on the new mesh: nothing refers to the previous
  // segment's values.
  fieldTransforms = FieldTransformSet{};
  fieldEncoders.clear();
  for (const FieldInfo& f : header.fields)
    fieldEncoders.emplace_back(f, fieldTransforms.forField(model.transform, f),
                               f.association == Association::Point ? numPoints : numCells, &fieldEncoderShelf,
                               &fieldModelShelf);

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

} // namespace awc
