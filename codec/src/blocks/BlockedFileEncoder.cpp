// BlockedFileEncoder: the side of a blocked file that holds the whole mesh.
// It cuts the mesh once (SpatialPartition.h), plans each block's coding
// (rates per user vertex, targets in the whole mesh's unit, the arrays'
// RMSE factors), hands each block its share of every frame, stores the
// exact seams, and at the end puts the blocks' streams, the seam records
// and BLKS into the one file (BlockTable.h).
#include "awc/BlockedEncoding.h"

#include "blocks/BlockMessages.h"
#include "blocks/BlockTable.h"
#include "blocks/SpatialPartition.h"
#include "container/AwcFile.h"
#include "container/Crc32.h"
#include "container/FileSystem.h"
#include "mesh/Vec3.h"
#include "parallel/WorkPool.h"
#include "sequence/EncoderChecks.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>

namespace awc {

namespace {

bool relativeTarget(RateMode m) {
  return m == RateMode::RelativeRmse || m == RateMode::MaxError || m == RateMode::SequenceRmse;
}

} // namespace

std::string blockStreamPath(const std::string& target, int block) {
  return resolveTarget(target) + ".tmp." + std::to_string(::getpid()) + ".block" + std::to_string(block);
}

struct BlockedFileEncoder::Impl {
  std::string path;
  SpatialPartition part;
  BlockTable table;
  std::vector<std::vector<int64_t>> streamCellIds;  // per block: its own cells, then its halo's
  std::vector<std::string> streamPaths;
  std::vector<double> blockDiagonal;
  std::vector<std::vector<uint8_t>> openings;  // until taken
  std::vector<std::vector<uint8_t>> seamRecords;
  std::vector<double> seam;
  EncoderStats stats;
  std::vector<FieldInfo> fields;  // as declared, with their codings
  int64_t frames = 0;
  double lastTime = 0;
  bool finished = false;

  void removeStreams() {
    for (const std::string& p : streamPaths) std::remove(p.c_str());
  }
  const EncoderStats& combine(const std::vector<EncoderStats>& blocks, uint64_t fileBytes);
};

BlockedFileEncoder::BlockedFileEncoder(const std::string& target, const double* firstFrame, int64_t numPoints,
                                       const PolygonCells& cells, const EncoderOptions& o,
                                       const std::vector<FieldInfo>& fields, int blocks)
    : impl_(new Impl) {
  Impl& s = *impl_;
  s.path = target;
  validateOptions(o);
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
  if (blocks < 2 || blocks > kMaxBlocks)
    throw Error("spatial blocks: " + std::to_string(blocks) + " blocks (2 to " + std::to_string(kMaxBlocks) + ")");
  if (cells.numCells() < blocks)
    throw Error("spatial blocks: " + std::to_string(blocks) + " blocks of a mesh of " + std::to_string(cells.numCells()) +
                " cells (at most one block per cell)");
  s.part = partitionCells(firstFrame, numPoints, cells, blocks);
  const SpatialPartition& part = s.part;
  BlockTable& table = s.table;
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
    s.streamCellIds.push_back(streamCells(part.cellIds[b], part.haloCellIds[b]));
  table.seamPoints = part.seamPoints;
  // Format 10: each block's points in its stream are its own cells' points
  // first, then those only its halo uses (BlockTable.h says why).
  orderBlockPoints(table, true);

  // Rates are per user vertex: the blocks hold seam and halo points twice,
  // so each block's rate is scaled by the user's points over the points the
  // blocks hold, and the file's geometry stays within bitsPerVertex x N.
  double held = 0;
  for (const std::vector<int64_t>& ids : part.pointIds) held += double(ids.size());
  const double rateScale = double(numPoints) / held;
  // An RMSE target holds over what a reader takes from each block -- the
  // points it owns (pointOwners, the decoder's choice) and its own cells --
  // not over all the block codes (its halo and seam copies too).  Each
  // block's RMSE bound is tightened by sqrt(owned / coded): even with all
  // of a block's error on what it owns, the whole array meets the target
  // (the encoder fuzzer found a cell array 2.5 % over it without).  Max
  // bounds hold value by value and need nothing.
  std::vector<double> owned(size_t(blocks), 0.0);
  for (int32_t b : pointOwners(part.pointIds, part.haloPointIds, numPoints))
    if (b >= 0) owned[size_t(b)] += 1;
  std::vector<FieldInfo> coded = fields;
  for (FieldInfo& f : coded) f.coding = codingFor(o, f);
  s.fields = coded;
  std::vector<BlockOpening> plans(static_cast<size_t>(blocks));
  for (int b = 0; b < blocks; ++b) {
    BlockOpening& p = plans[size_t(b)];
    p.block = b;
    p.options = o;
    p.options.blocks = 1;
    p.options.groupSize = resolvedGroupSize(o);
    p.options.bitsPerVertex = o.bitsPerVertex * rateScale;
    p.options.referenceBitsPerVertex = o.referenceBitsPerVertex * rateScale;
    s.blockDiagonal.push_back(boundingBoxDiagonal(firstFrame, part.pointIds[size_t(b)]));
    if (relativeTarget(o.rateMode) && s.blockDiagonal.back() > 0)
      p.options.targetError = o.targetError * table.diagonal / s.blockDiagonal.back();
    p.fields = coded;
    p.pointRmseFactor = std::sqrt(owned[size_t(b)] / double(std::max<size_t>(1, part.pointIds[size_t(b)].size())));
    p.cellRmseFactor = std::sqrt(double(part.cellIds[size_t(b)].size()) /
                                 double(std::max<size_t>(1, s.streamCellIds[size_t(b)].size())));
    s.streamPaths.push_back(blockStreamPath(target, b));
  }
  s.openings.resize(size_t(blocks));
  WorkPool::shared().parallelFor(int64_t(blocks), 1, [&](int64_t a, int64_t z) {
    for (size_t b = size_t(a); b < size_t(z); ++b) {
      BlockOpening& p = plans[b];
      const std::vector<int64_t>& ids = table.localPointIds[b];
      p.positions.resize(3 * ids.size());
      copyPoints(firstFrame, ids, p.positions.data());
      p.cells = blockCells(cells, s.streamCellIds[b], ids, numPoints);
      s.openings[b] = encodeBlockOpening(p);
      p = BlockOpening{};
    }
  });
}

BlockedFileEncoder::~BlockedFileEncoder() {
  if (!impl_->finished) impl_->removeStreams();
}

int BlockedFileEncoder::numBlocks() const { return int(impl_->part.pointIds.size()); }

int64_t BlockedFileEncoder::frames() const { return impl_->frames; }

const std::string& BlockedFileEncoder::streamPath(int block) const { return impl_->streamPaths.at(size_t(block)); }

std::vector<uint8_t> BlockedFileEncoder::openingMessage(int block) {
  std::vector<uint8_t>& m = impl_->openings.at(size_t(block));
  if (m.empty()) throw Error("spatial blocks: block " + std::to_string(block) + "'s opening was taken already");
  return std::move(m);
}

void BlockedFileEncoder::addFrame(double time, const double* X, const std::vector<DataArray>& arrays) {
  Impl& s = *impl_;
  if (s.finished) throw Error("encoder: addFrame() needs an open encoder");
  // The frame is checked whole, as the one-stream encoder checks it, before
  // anything is recorded: a refused frame leaves the file and every block's
  // encoder as they were (a block's own check would come after this side
  // had counted the frame, and name the block's points).
  const std::string where = describeStep(s.frames, time);
  checkFrameTime(time, s.frames > 0 ? &s.lastTime : nullptr, where);
  std::vector<const DataArray*> found;
  checkFrameArrays(s.fields, arrays, s.table.numPoints, s.table.numCells, s.frames == 0, true, where, found);
  checkCoordinates(X, s.table.numPoints, where);
  const std::vector<int64_t>& seamPoints = s.part.seamPoints;
  s.seam.resize(3 * seamPoints.size());
  for (size_t k = 0; k < seamPoints.size(); ++k)
    std::memcpy(&s.seam[3 * k], &X[3 * seamPoints[k]], 3 * sizeof(double));
  s.seamRecords.push_back(encodeSeamRecord(s.seam.data(), seamPoints.size(), s.table.seamBytes));
  ++s.frames;
  s.lastTime = time;
}

std::vector<uint8_t> BlockedFileEncoder::frameMessage(int block, double time, const double* X,
                                                      const std::vector<DataArray>& arrays) const {
  const Impl& s = *impl_;
  return encodeBlockFrame(block, time, X, s.table.localPointIds.at(size_t(block)), arrays,
                          s.streamCellIds[size_t(block)]);
}

void BlockedFileEncoder::frameShare(int block, const double* X, const std::vector<DataArray>& arrays,
                                    std::vector<double>& positions, std::vector<DataArray>& share) const {
  const Impl& s = *impl_;
  const std::vector<int64_t>& ids = s.table.localPointIds.at(size_t(block));
  positions.resize(3 * ids.size());
  copyPoints(X, ids, positions.data());
  share.resize(arrays.size());
  for (size_t j = 0; j < arrays.size(); ++j) {
    const DataArray& a = arrays[j];
    const std::vector<int64_t>& tuples = a.association == Association::Point ? ids : s.streamCellIds[size_t(block)];
    DataArray& out = share[j];
    out.name = a.name;
    out.association = a.association;
    out.type = a.type;
    out.components = a.components;
    out.tuples = int64_t(tuples.size());
    out.bytes.resize(tuples.size() * size_t(a.components) * size_t(valueTypeSize(a.type)));
    copyTuples(a, tuples, out.bytes.data());
  }
}

const EncoderStats& BlockedFileEncoder::finish(const std::vector<std::vector<uint8_t>>& statsMessages) {
  Impl& s = *impl_;
  if (s.finished) throw Error("encoder: finish() needs an open encoder");
  if (s.frames == 0) throw Error("encoder: no frames were added");
  const size_t K = s.streamPaths.size();
  if (statsMessages.size() != K)
    throw Error("spatial blocks: " + std::to_string(statsMessages.size()) + " blocks' figures for " +
                std::to_string(K) + " blocks");
  std::vector<EncoderStats> blockStats(K);
  std::vector<bool> seen(K, false);
  for (size_t k = 0; k < K; ++k) {
    int block = -1;
    EncoderStats st = decodeBlockStats(statsMessages[k], block);
    if (block < 0 || size_t(block) >= K || seen[size_t(block)])
      throw Error("spatial blocks: figures of block " + std::to_string(block) + " of " + std::to_string(K) +
                  (block >= 0 && size_t(block) < K ? " twice" : ""));
    seen[size_t(block)] = true;
    if (st.frames.size() != size_t(s.frames))
      throw Error("spatial block " + std::to_string(block) + " holds " + std::to_string(st.frames.size()) +
                  " frames, the file " + std::to_string(s.frames));
    blockStats[size_t(block)] = std::move(st);
  }

  AwcFileWriter writer(s.path, kHeaderFlagBlocks);
  std::vector<uint8_t> chunk(size_t(1) << 20);
  for (size_t b = 0; b < K; ++b) {
    FILE* f = std::fopen(s.streamPaths[b].c_str(), "rb");
    if (!f)
      throw Error(s.path + ": cannot read back spatial block " + std::to_string(b) + " (" + std::strerror(errno) + ")");
    BlockStream stream;
    stream.offset = writer.bytesWritten();
    size_t n;
    while ((n = std::fread(chunk.data(), 1, chunk.size(), f)) > 0) writer.writeRaw(chunk.data(), n);
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) throw Error(s.path + ": cannot read back spatial block " + std::to_string(b));
    stream.length = writer.bytesWritten() - stream.offset;
    if (stream.length != blockStats[b].fileBytes)
      throw Error(s.path + ": spatial block " + std::to_string(b) + "'s stream has " + std::to_string(stream.length) +
                  " bytes, its encoder wrote " + std::to_string(blockStats[b].fileBytes));
    s.table.streams.push_back(stream);
  }
  for (const std::vector<uint8_t>& r : s.seamRecords) {
    SeamRecord seam;
    seam.offset = writer.writeRaw(r.data(), r.size());
    seam.size = uint32_t(r.size());
    seam.crc = crc32(r.data(), r.size());
    s.table.seams.push_back(seam);
  }
  writer.finish(encodeBlockTable(s.table), "BLKS");
  s.finished = true;
  s.removeStreams();
  return s.combine(blockStats, writer.bytesWritten());
}

// The whole mesh's figures from the blocks': sizes add up, errors in units
// of the whole diagonal (an RMSE over every point, each counted once, is at
// most the blocks' pooled RMSE: seam points are exact).
const EncoderStats& BlockedFileEncoder::Impl::combine(const std::vector<EncoderStats>& blockStats,
                                                      uint64_t fileBytes) {
  const double D = table.diagonal, N = double(table.numPoints);
  stats = EncoderStats{};
  stats.fileBytes = fileBytes;
  stats.numPoints = table.numPoints;
  stats.diagonal = D;
  EncodedSegmentStats segment;
  segment.numPoints = table.numPoints;
  segment.numCells = table.numCells;
  segment.diagonal = D;
  for (const EncoderStats& s : blockStats) {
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
  const EncoderStats& first = blockStats[0];
  stats.frames = first.frames;
  stats.fields = first.fields;
  for (size_t i = 0; i < stats.frames.size(); ++i) {
    EncodedFrameStats& f = stats.frames[i];
    double squares = 0, worst = 0, kg = 0;
    uint64_t bytes = 0;
    for (size_t b = 0; b < blockStats.size(); ++b) {
      const EncodedFrameStats& g = blockStats[b].frames[i];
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
    for (size_t b = 1; b < blockStats.size(); ++b) {
      if (k >= blockStats[b].fields.size()) break;
      const EncodedFieldStats& g = blockStats[b].fields[k];
      stats.fields[k].bytes += g.bytes;
      stats.fields[k].maxError = std::max(stats.fields[k].maxError, g.maxError);
      stats.fields[k].maxBound = std::max(stats.fields[k].maxBound, g.maxBound);
    }
  }
  return stats;
}

} // namespace awc
