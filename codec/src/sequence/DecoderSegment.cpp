#include "sequence/DecoderSegment.h"

#include "container/StaticPart.h"
#include "container/ValueChecksum.h"
#include "entropy/StaticCodec.h"
#include "transform/ParametricGeometry.h"
#include "awc/Error.h"

#include <string>

namespace awc {

std::unique_ptr<DecoderSegment> DecoderSegment::load(AwcFileReader& file, size_t index) {
  std::unique_ptr<DecoderSegment> s(new DecoderSegment);
  s->index = index;
  const SequenceHeader& h = file.header();
  const SegmentRecord& seg = file.segments()[index];
  // Messages name the section, and the segment when the file has several.
  const std::string section =
      file.segments().size() > 1 ? "section STAT of segment " + std::to_string(index) : std::string("section STAT");
  std::vector<uint8_t> bytes;
  file.readStaticPart(index, bytes);
  try {
    StaticPart sp = decodeStaticPart(bytes.data(), bytes.size(), int64_t(seg.numPoints), int64_t(seg.numCells));
    if (sp.quantizer.bits != h.options.parametricBits)
      throw Error(section + ": parametric frame quantized to " + std::to_string(sp.quantizer.bits) +
                  " bits, HEAD says " + std::to_string(h.options.parametricBits) + " (file corrupted)");
    const int64_t used = countUsedVertices(sp.cells);
    if (int64_t(seg.numPoints) > maxPointsFor(used))
      throw Error(section + ": " + std::to_string(seg.numPoints) + " points but the cells use only " +
                  std::to_string(used) + " (file corrupted)");
    // Connectivity first (positions come from the coded parametric frame,
    // which the hierarchy orders).
    std::vector<double> zeros(3 * size_t(seg.numPoints), 0.0);
    TriangleMesh mesh = TriangleMesh::fromPolygons(zeros.data(), int64_t(seg.numPoints), sp.cells, &sp.quadSplits);
    ProgressiveHierarchy hierarchy =
        ProgressiveHierarchy::deserialize(sp.hierarchyRecord.data(), sp.hierarchyRecord.size(), mesh);
    const std::vector<int64_t> q =
        decodeParametricGeometry(sp.geometry.data(), sp.geometry.size(), mesh, hierarchy, sp.quantizer.bits);
    mesh.setPositions(sp.quantizer.dequantize(q).data());
    if (file.hasValueChecksums() &&
        valueChecksum(mesh.positions().data(), mesh.positions().size()) != seg.staticChecksum)
      throw Error(section + ": the decoded parametric frame does not match the index checksum (file corrupted)");
    s->model = makeSequenceModel(std::move(mesh), std::move(hierarchy), h.options.transform, h.options.contexts);
    s->cells = std::move(sp.cells);
  } catch (const Error& e) {
    const std::string msg = e.what();
    throw Error(file.path() + ": " + (msg.rfind("section", 0) == 0 ? msg : section + ": " + msg));
  }
  const SequenceModel& m = s->model;
  s->chain.init(m);
  s->base.assign(m.numBase3(), 0);
  s->det.assign(m.numDetail3(), 0);
  s->values.assign(m.numCoefficients(), 0);
  s->chainValues = s->values;
  for (const FieldInfo& f : h.fields) {
    FieldChain c;
    c.decoder = FieldDecoder(f, s->fieldTransforms.forField(m.transform, f),
                             f.association == Association::Point ? int64_t(seg.numPoints) : int64_t(seg.numCells));
    s->fieldChains.push_back(std::move(c));
  }
  return s;
}

} // namespace awc
