#include "blocks/BlockedEncoder.h"

#include "container/AwcFile.h"
#include "container/Crc32.h"
#include "container/FileSystem.h"
#include "mesh/Vec3.h"
#include "parallel/WorkPool.h"
#include "sequence/EncoderImpl.h"
#include "awc/Error.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>

namespace awc {

namespace {

bool relativeTarget(RateMode m) {
  return m == RateMode::RelativeRmse || m == RateMode::MaxError || m == RateMode::SequenceRmse;
}

// The tuples `ids` of `a` (a block's share of a user array).
DataArray subset(const DataArray& a, const std::vector<int64_t>& ids) {
  DataArray out;
  out.name = a.name;
  out.association = a.association;
  out.type = a.type;
  out.components = a.components;
  out.tuples = int64_t(ids.size());
  const size_t tuple = size_t(a.components) * size_t(valueTypeSize(a.type));
  out.bytes.resize(ids.size() * tuple);
  for (size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] >= a.tuples) throw Error("arrays: " + quoteName(a.name) + " has " + std::to_string(a.tuples) + " tuples");
    std::memcpy(out.bytes.data() + k * tuple, a.bytes.data() + size_t(ids[k]) * tuple, tuple);
  }
  return out;
}

} // namespace

Encoder::Blocked::Blocked(const std::string& target, const double* firstFrame, int64_t numPoints,
                          const PolygonCells& cells, const EncoderOptions& o, const std::vector<FieldInfo>& fields,
                          int blocks)
    : path(target), options(o) {
  // The cut reads every cell and coordinate before any block's encoder can
  // check them: the one-stream encoder's checks, first, in its words.
  if (numPoints <= 0) throw Error("mesh: no points");
  if (numPoints > int64_t(INT32_MAX / 4)) throw Error("mesh: too many points (" + std::to_string(numPoints) + ")");
  if (cells.offsets.empty() || cells.offsets.front() != 0 || cells.offsets.back() != int64_t(cells.connectivity.size()))
    throw Error("mesh: cell offsets do not match the connectivity array");
  for (int64_t c = 0; c < cells.numCells(); ++c)
    if (cells.offsets[size_t(c) + 1] - cells.offsets[size_t(c)] < 3)
      throw Error("mesh: cell " + std::to_string(c) + " has " +
                  std::to_string(cells.offsets[size_t(c) + 1] - cells.offsets[size_t(c)]) +
                  " vertices; only polygons with at least 3 are supported");
  for (int64_t v : cells.connectivity)
    if (v < 0 || v >= numPoints)
      throw Error("mesh: a cell refers to vertex " + std::to_string(v) + ", outside 0.." + std::to_string(numPoints - 1));
  for (int64_t i = 0; i < 3 * numPoints; ++i)
    if (!std::isfinite(firstFrame[i]))
      throw Error("mesh: vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
  if (cells.numCells() < blocks)
    throw Error("spatial blocks: " + std::to_string(blocks) + " blocks of a mesh of " + std::to_string(cells.numCells()) +
                " cells (at most one block per cell)");
  part = partitionCells(firstFrame, numPoints, cells, blocks);
  table.numPoints = numPoints;
  table.numCells = cells.numCells();
  table.diagonal = boundingBoxDiagonal(firstFrame, numPoints);
  if (!(table.diagonal > 0) || !std::isfinite(table.diagonal))
    throw Error("first frame: the points have no extent (bounding-box diagonal " + formatNumber(table.diagonal) + ")");
  table.targetError = o.targetError;
  table.seamBytes = o.float32Points ? 4 : 8;
  table.pointIds = part.pointIds;
  table.cellIds = part.cellIds;
  table.haloCellIds = part.haloCellIds;
  table.haloPointIds = part.haloPointIds;
  for (size_t b = 0; b < part.cellIds.size(); ++b)
    streamCellIds.push_back(streamCells(part.cellIds[b], part.haloCellIds[b]));
  table.seamPoints = part.seamPoints;

  // Beside the target, named after this process, so that a killed write's
  // streams are recognisable.
  const std::string base = resolveTarget(target) + ".tmp." + std::to_string(::getpid()) + ".block";
  // Rates are per user vertex: the blocks hold seam and halo points twice,
  // so each block's rate is scaled by the user's points over the points the
  // blocks hold, and the file's geometry stays within bitsPerVertex x N.
  double held = 0;
  for (const std::vector<int64_t>& ids : part.pointIds) held += double(ids.size());
  const double rateScale = double(numPoints) / held;
  try {
    for (int b = 0; b < blocks; ++b) {
      EncoderOptions blockOptions = o;
      blockOptions.blocks = 1;
      blockOptions.bitsPerVertex = o.bitsPerVertex * rateScale;
      blockOptions.referenceBitsPerVertex = o.referenceBitsPerVertex * rateScale;
      blockDiagonal.push_back(boundingBoxDiagonal(firstFrame, part.pointIds[size_t(b)]));
      if (relativeTarget(o.rateMode) && blockDiagonal.back() > 0)
        blockOptions.targetError = o.targetError * table.diagonal / blockDiagonal.back();
      innerPaths.push_back(base + std::to_string(b));
      inner.emplace_back(new Encoder);
      innerOptions.push_back(blockOptions);
    }
    // The blocks are independent encoders: their hierarchies build side by
    // side (each encoder's output does not depend on its threads).
    forEachBlock([&](size_t b, std::vector<double>& scratch) {
      const std::vector<int64_t>& ids = part.pointIds[b];
      scratch.resize(3 * ids.size());
      for (size_t k = 0; k < ids.size(); ++k) std::memcpy(&scratch[3 * k], &firstFrame[3 * ids[k]], 3 * sizeof(double));
      inner[b]->open(innerPaths[b], scratch.data(), int64_t(ids.size()),
                     blockCells(cells, streamCellIds[b], ids, numPoints), innerOptions[b], fields);
    });
    // An RMSE target holds over what a reader takes from each block -- the
    // points it owns (pointOwners, the decoder's choice) and its own cells --
    // not over all the block codes (its halo and seam copies too).  Each
    // block's RMSE bound is tightened by sqrt(owned / coded): even with all
    // of a block's error on what it owns, the whole array meets the target
    // (the encoder fuzzer found a cell array 2.5 % over it without).  Max
    // bounds hold value by value and need nothing.
    std::vector<double> owned(inner.size(), 0.0);
    for (int32_t b : pointOwners(part.pointIds, part.haloPointIds, numPoints))
      if (b >= 0) owned[size_t(b)] += 1;
    for (size_t b = 0; b < inner.size(); ++b) {
      const double pointFactor = std::sqrt(owned[b] / double(std::max<size_t>(1, part.pointIds[b].size())));
      const double cellFactor =
        std::sqrt(double(part.cellIds[b].size()) / double(std::max<size_t>(1, streamCellIds[b].size())));
      std::vector<FieldEncoder>& encoders = inner[b]->impl_->fieldEncoders;
      for (size_t k = 0; k < encoders.size() && k < fields.size(); ++k)
        encoders[k].setRmseFactor(fields[k].association == Association::Point ? pointFactor : cellFactor);
    }
  } catch (...) {
    removeStreams();
    throw;
  }
}

void Encoder::Blocked::forEachBlock(const std::function<void(size_t, std::vector<double>&)>& fn) {
  std::vector<std::string> errors(inner.size());
  scratchOf.resize(inner.size());
  WorkPool::shared().parallelFor(int64_t(inner.size()), 1, [&](int64_t a, int64_t z) {
    for (size_t b = size_t(a); b < size_t(z); ++b) {
      try {
        fn(b, scratchOf[b]);
      } catch (const std::exception& e) {
        errors[b] = "spatial block " + std::to_string(b) + " of " + std::to_string(inner.size()) + ": " + e.what();
      }
    }
  });
  for (const std::string& e : errors)
    if (!e.empty()) throw Error(e);
}

Encoder::Blocked::~Blocked() {
  if (!finished) removeStreams();
}

void Encoder::Blocked::removeStreams() {
  inner.clear();  // an unfinished encoder removes its own temporary
  for (const std::string& p : innerPaths) std::remove(p.c_str());
}

void Encoder::Blocked::addFrame(double time, const double* X, const std::vector<DataArray>& arrays) {
  if (finished) throw Error("encoder: addFrame() needs an open encoder");
  // What the blocks take of each array must be the whole array: a count the
  // one-stream encoder would refuse is refused here, before it is cut.
  for (const DataArray& a : arrays) {
    const int64_t expected = a.association == Association::Point ? table.numPoints : table.numCells;
    if (a.tuples != expected || a.components < 1 ||
        a.bytes.size() != size_t(a.tuples) * size_t(a.components) * size_t(valueTypeSize(a.type)))
      throw Error(describeStep(frames, time) + ": array " + quoteName(a.name) + " has " + std::to_string(a.tuples) +
                  " tuples, the mesh " + std::to_string(expected) + (a.association == Association::Point ? " points" : " cells"));
  }
  forEachBlock([&](size_t b, std::vector<double>& scratch) {
    const std::vector<int64_t>& ids = part.pointIds[b];
    scratch.resize(3 * ids.size());
    for (size_t k = 0; k < ids.size(); ++k) std::memcpy(&scratch[3 * k], &X[3 * ids[k]], 3 * sizeof(double));
    std::vector<DataArray> share;
    for (const DataArray& a : arrays)
      share.push_back(subset(a, a.association == Association::Point ? ids : streamCellIds[b]));
    inner[b]->addFrame(time, scratch.data(), share);
  });
  seam.resize(3 * part.seamPoints.size());
  for (size_t k = 0; k < part.seamPoints.size(); ++k)
    std::memcpy(&seam[3 * k], &X[3 * part.seamPoints[k]], 3 * sizeof(double));
  seamRecords.push_back(encodeSeamRecord(seam.data(), part.seamPoints.size(), table.seamBytes));
  ++frames;
}

const EncoderStats& Encoder::Blocked::finish() {
  if (finished) throw Error("encoder: finish() needs an open encoder");
  if (frames == 0) throw Error("encoder: no frames were added");
  std::vector<const EncoderStats*> blockStats;
  for (size_t b = 0; b < inner.size(); ++b) blockStats.push_back(&inner[b]->finish());

  AwcFileWriter writer(path, kHeaderFlagBlocks);
  std::vector<uint8_t> chunk(size_t(1) << 20);
  for (size_t b = 0; b < inner.size(); ++b) {
    FILE* f = std::fopen(innerPaths[b].c_str(), "rb");
    if (!f) throw Error(path + ": cannot read back spatial block " + std::to_string(b) + " (" + std::strerror(errno) + ")");
    BlockStream s;
    s.offset = writer.bytesWritten();
    size_t n;
    while ((n = std::fread(chunk.data(), 1, chunk.size(), f)) > 0) writer.writeRaw(chunk.data(), n);
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) throw Error(path + ": cannot read back spatial block " + std::to_string(b));
    s.length = writer.bytesWritten() - s.offset;
    table.streams.push_back(s);
  }
  for (const std::vector<uint8_t>& r : seamRecords) {
    SeamRecord s;
    s.offset = writer.writeRaw(r.data(), r.size());
    s.size = uint32_t(r.size());
    s.crc = crc32(r.data(), r.size());
    table.seams.push_back(s);
  }
  writer.finish(encodeBlockTable(table), "BLKS");
  finished = true;
  for (const std::string& p : innerPaths) std::remove(p.c_str());

  // The whole mesh's figures from the blocks': sizes add up, errors in
  // units of the whole diagonal (an RMSE over every point, each counted
  // once, is at most the blocks' pooled RMSE: seam points are exact).
  const double D = table.diagonal, N = double(table.numPoints);
  stats = EncoderStats{};
  stats.fileBytes = writer.bytesWritten();
  stats.numPoints = table.numPoints;
  stats.diagonal = D;
  EncodedSegmentStats segment;
  segment.numPoints = table.numPoints;
  segment.numCells = table.numCells;
  segment.diagonal = D;
  for (size_t b = 0; b < inner.size(); ++b) {
    const EncoderStats& s = *blockStats[b];
    segment.staticBytes += s.staticBytes;
    segment.connectivityBytes += s.connectivityBytes;
    segment.parametricGeometryBytes += s.parametricGeometryBytes;
    segment.hierarchyBytes += s.hierarchyBytes;
    segment.baseVertices += s.baseVertices;
    segment.levels = std::max(segment.levels, s.levels);
  }
  // One segment: the file's static figures are its.
  stats.staticBytes = segment.staticBytes;
  stats.connectivityBytes = segment.connectivityBytes;
  stats.parametricGeometryBytes = segment.parametricGeometryBytes;
  stats.hierarchyBytes = segment.hierarchyBytes;
  stats.baseVertices = segment.baseVertices;
  stats.levels = segment.levels;
  stats.segments.push_back(segment);
  const EncoderStats& first = *blockStats[0];
  stats.frames = first.frames;
  stats.fields = first.fields;
  for (size_t i = 0; i < stats.frames.size(); ++i) {
    EncodedFrameStats& f = stats.frames[i];
    double squares = 0, worst = 0, kg = 0;
    uint64_t bytes = 0;
    for (size_t b = 0; b < inner.size(); ++b) {
      const EncodedFrameStats& g = blockStats[b]->frames[i];
      const double scale = blockDiagonal[b] / D, n = double(part.pointIds[b].size());
      squares += n * (g.rmse * scale) * (g.rmse * scale);
      worst = std::max(worst, g.maxError * scale);
      kg = std::max(kg, g.kg);
      bytes += g.geometryBytes;
    }
    f.geometryBytes = uint32_t(std::min<uint64_t>(bytes, UINT32_MAX));
    f.rmse = std::sqrt(squares / N);
    f.maxError = worst;
    f.kg = kg;
  }
  for (size_t k = 0; k < stats.fields.size(); ++k) {
    for (size_t b = 1; b < inner.size(); ++b) {
      const EncodedFieldStats& g = blockStats[b]->fields[k];
      stats.fields[k].bytes += g.bytes;
      stats.fields[k].maxError = std::max(stats.fields[k].maxError, g.maxError);
      stats.fields[k].maxBound = std::max(stats.fields[k].maxBound, g.maxBound);
    }
  }
  inner.clear();
  return stats;
}

} // namespace awc
