#include "blocks/BlockedDecoder.h"

#include "blocks/SpatialPartition.h"
#include "container/ByteStream.h"
#include "container/Crc32.h"
#include "container/FileSystem.h"
#include "parallel/WorkPool.h"
#include "awc/Error.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <sys/stat.h>
#include <unordered_set>

namespace awc {

namespace {

void readAt(FILE* f, uint64_t offset, uint8_t* out, size_t n, const std::string& what) {
  if (std::fseek(f, long(offset), SEEK_SET) != 0 || (n && std::fread(out, 1, n, f) != n))
    throw Error(what + " is truncated");
}

bool relativeBudget(Budget::Kind k) { return k == Budget::RelativeRmse || k == Budget::MaxError; }

// Array j of a block's frame into the user's array (tuples `ids`).
void scatterTuples(const DataArray& in, const std::vector<int64_t>& ids, const std::vector<int64_t>* only,
                   uint8_t* out) {
  const size_t tuple = size_t(in.components) * size_t(valueTypeSize(in.type));
  if (only) {
    for (int64_t local : *only)
      std::memcpy(out + size_t(ids[size_t(local)]) * tuple, in.bytes.data() + size_t(local) * tuple, tuple);
  } else {
    for (size_t local = 0; local < ids.size(); ++local)
      std::memcpy(out + size_t(ids[local]) * tuple, in.bytes.data() + local * tuple, tuple);
  }
}

// Array j of the user's frame, shaped as `in` with `tuples` tuples: where
// its values go, the caller's memory where it gives it (a's bytes left
// empty: the array's description only), else a's own bytes.
uint8_t* arrayMemory(DataArray& a, size_t j, const DataArray& in, int64_t tuples,
                     const Decoder::ArrayDestination* to) {
  a.name = in.name, a.association = in.association, a.type = in.type, a.components = in.components;
  a.tuples = tuples;
  const size_t bytes = size_t(tuples) * size_t(in.components) * size_t(valueTypeSize(in.type));
  if (!to || !*to) {
    a.bytes.resize(bytes);
    return a.bytes.data();
  }
  a.bytes.clear();
  a.bytes.shrink_to_fit();
  uint8_t* memory = static_cast<uint8_t*>((*to)(j, a));
  if (!memory && bytes > 0) throw Error("decoder: no memory given for array '" + a.name + "'");
  return memory;
}

// One array's report of a frame from its blocks' reports: sizes add up,
// bounds and errors are the largest, and it is lossless ('L') only where
// every block's entry is (a block may code an array losslessly that another
// codes lossily: a constant or non-finite share of it).
void mergeReport(FieldReport& r, const FieldReport& q) {
  r.bytesRead += q.bytesRead, r.bytesStored += q.bytesStored;
  r.range = std::max(r.range, q.range);
  r.maxErrorBound = std::max(r.maxErrorBound, q.maxErrorBound);
  r.maxError = std::max(r.maxError, q.maxError), r.rmse = std::max(r.rmse, q.rmse);
  r.drift = r.drift || q.drift;
  const auto lossy = [](char k) { return k == 'W' || k == 'H' || k == 'Q'; };
  if (r.kind != q.kind && !lossy(r.kind) && (lossy(q.kind) || r.kind == 'L')) r.kind = q.kind;
}

} // namespace

bool Decoder::Blocked::isBlocked(const std::string& path) {
  // Anything else goes to the stream reader, which refuses it with its reason.
  uint8_t head[16];
  if (!readFileStart(path, head, 16) || std::memcmp(head, kFileMagic, 8) != 0) return false;
  const uint16_t major = uint16_t(head[8] | (head[9] << 8));
  return major == kBlockedFormat8 || (major >= 9 && major <= kFormatMajor && (head[12] & kHeaderFlagBlocks));
}

Decoder::Blocked::Blocked(const std::string& p) : path(p) {
  requireRegularFile(path);
  file.reset(std::fopen(path.c_str(), "rb"));
  if (!file) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  std::fseek(file.get(), 0, SEEK_END);
  const long end = std::ftell(file.get());
  fileSize = end > 0 ? uint64_t(end) : 0;
  uint8_t head[16], trailer[16];
  readAt(file.get(), 0, head, 16, path + ": file header");
  major = uint16_t(head[8] | (head[9] << 8));
  if (head[10] | head[11] | (head[12] & ~(major >= 9 ? kHeaderFlagBlocks : 0)) | head[13] | head[14] | head[15])
    throw Error(path + ": file header has unknown flags or a newer minor version of format " + std::to_string(major));
  if (fileSize < 16 + 16 + 16) throw Error(path + ": truncated file");
  readAt(file.get(), fileSize - 16, trailer, 16, path + ": trailer");
  if (std::memcmp(trailer + 12, kTrailerMagic, 4) != 0) throw Error(path + ": truncated or unfinished file (no trailer)");
  ByteReader tr(trailer, 16, path + ": trailer");
  const uint64_t at = tr.u64();
  if (tr.u32() != crc32(trailer, 8)) throw Error(path + ": trailer checksum mismatch (file corrupted)");
  if (at < 16 || at > fileSize - 16 - 16) throw Error(path + ": the block table's offset lies outside the file");
  uint8_t sh[12];
  readAt(file.get(), at, sh, 12, path + ": section BLKS");
  ByteReader hr(sh + 4, 8, path);
  const uint64_t len = hr.u64();
  if (std::memcmp(sh, "BLKS", 4) != 0 || len != fileSize - 16 - at - 16)
    throw Error(path + ": no section BLKS where the trailer points (file corrupted)");
  std::vector<uint8_t> payload(static_cast<size_t>(len));
  uint8_t crc[4];
  readAt(file.get(), at + 12, payload.data(), payload.size(), path + ": section BLKS");
  readAt(file.get(), at + 12 + len, crc, 4, path + ": section BLKS");
  ByteReader cr(crc, 4, path);
  if (cr.u32() != crc32(payload.data(), payload.size()))
    throw Error(path + ": section BLKS checksum mismatch (file corrupted)");
  tableBytes = len;
  table = decodeBlockTable(payload.data(), payload.size(), at, path);
  orderBlockPoints(table, major >= 10);

  // Each block a whole stream of its own that agrees with the table and
  // with block 0 on frames, times and arrays.
  for (size_t b = 0; b < size_t(table.numBlocks()); ++b) {
    const std::string name = path + " (spatial block " + std::to_string(b) + ")";
    auto d = std::make_unique<Decoder>();
    d->openStream(path, table.streams[b].offset, table.streams[b].length, name);
    // Format 8 held format 7 streams; format 9 holds its own.
    const uint16_t streamMajor = major == kBlockedFormat8 ? 7 : major;
    if (d->formatVersion() != streamMajor)
      throw Error(name + ": a stream of format " + std::to_string(d->formatVersion()) + " in a file of format " +
                  std::to_string(major) + " (file corrupted)");
    if (d->numSegments() != 1) throw Error(name + ": a block has " + std::to_string(d->numSegments()) + " segments");
    const size_t streamCells = table.cellIds[b].size() + table.haloCellIds[b].size();
    if (d->numPoints() != int64_t(table.pointIds[b].size()) || d->numCells() != int64_t(streamCells))
      throw Error(name + ": " + std::to_string(d->numPoints()) + " points and " + std::to_string(d->numCells()) +
                  " cells, the block table says " + std::to_string(table.pointIds[b].size()) + " and " +
                  std::to_string(streamCells) + " (file corrupted)");
    if (b > 0) {
      const Decoder& first = *blocks.front();
      if (d->times() != first.times()) throw Error(name + ": its time steps differ from block 0's (file corrupted)");
      const auto& f = d->fields();
      const auto& g = first.fields();
      bool same = f.size() == g.size();
      for (size_t k = 0; same && k < f.size(); ++k)
        same = f[k].name == g[k].name && f[k].association == g[k].association && f[k].type == g[k].type &&
               f[k].components == g[k].components;
      if (!same) throw Error(name + ": its arrays differ from block 0's (file corrupted)");
    }
    blockDiagonal.push_back(d->diagonal());
    blocks.push_back(std::move(d));
  }
  if (table.seams.size() != size_t(blocks.front()->numFrames()))
    throw Error(path + ": section BLKS: " + std::to_string(table.seams.size()) + " seam records for " +
                std::to_string(blocks.front()->numFrames()) + " frames (file corrupted)");
  double held = 0;
  for (const std::vector<int64_t>& ids : table.pointIds) held += double(ids.size());
  heldPerPoint = held / double(table.numPoints);
  // The user's options: the blocks' HEADs hold their scaled rates and targets.
  options = blocks.front()->options();
  options.targetError = table.targetError;
  options.bitsPerVertex *= heldPerPoint;
  options.referenceBitsPerVertex *= heldPerPoint;
  options.blocks = int32_t(table.numBlocks());

  owner = pointOwners(table.pointIds, table.haloPointIds, table.numPoints);
  std::vector<int64_t> seamIndex(static_cast<size_t>(table.numPoints), -1);
  for (size_t k = 0; k < table.seamPoints.size(); ++k) seamIndex[size_t(table.seamPoints[k])] = int64_t(k);
  seamsOf.resize(blocks.size());
  ownedLocal.resize(blocks.size());
  haloLocal.resize(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) {
    const std::vector<int64_t>& ids = table.localPointIds[b];
    const std::vector<int64_t>& halo = table.haloPointIds[b];
    haloLocal[b].assign(ids.size(), 0);
    for (size_t local = 0; local < ids.size(); ++local) {
      const int64_t v = ids[local];
      haloLocal[b][local] = std::binary_search(halo.begin(), halo.end(), v);
      if (owner[size_t(v)] == int32_t(b)) ownedLocal[b].push_back(int64_t(local));
      if (seamIndex[size_t(v)] >= 0) seamsOf[b].push_back({int64_t(local), seamIndex[size_t(v)]});
    }
    streamCellIds.push_back(streamCells(table.cellIds[b], table.haloCellIds[b]));
  }
  cellOwner.assign(size_t(table.numCells), 0);
  for (size_t b = 0; b < blocks.size(); ++b)
    for (int64_t c : table.cellIds[b]) cellOwner[size_t(c)] = int32_t(b);
}

void Decoder::Blocked::requireFrame(int64_t i) const {
  const int64_t n = blocks.front()->numFrames();
  if (i < 0 || i >= n)
    throw Error(path + ": no time step " + std::to_string(i) + " (the file has " + std::to_string(n) + ")");
}

Budget Decoder::Blocked::blockBudget(size_t b, const Budget& budget) const {
  Budget out = budget;
  if (relativeBudget(budget.kind) && blockDiagonal[b] > 0) out.value = budget.value * table.diagonal / blockDiagonal[b];
  // Bits per user vertex: the blocks hold seam and halo points twice.
  if (budget.kind == Budget::BitsPerVertex) out.value = budget.value / heldPerPoint;
  return out;
}

void Decoder::Blocked::readSeams(int64_t i) {
  const SeamRecord& r = table.seams[size_t(i)];
  const std::string what = path + ": the seam record of " + describeStep(i, blocks.front()->times()[size_t(i)]);
  seamRecord.resize(r.size);
  readAt(file.get(), r.offset, seamRecord.data(), seamRecord.size(), what);
  if (crc32(seamRecord.data(), seamRecord.size()) != r.crc) throw Error(what + ": checksum mismatch (file corrupted)");
  seamPositions.resize(3 * table.seamPoints.size());
  decodeSeamRecord(seamRecord.data(), seamRecord.size(), table.seamPoints.size(), table.seamBytes,
                   seamPositions.data(), what);
}

void Decoder::Blocked::pool(size_t b, const DecodedFrame& f, double& squares, DecodedFrame& out) const {
  const double scale = blockDiagonal[b] / table.diagonal;
  squares += double(table.pointIds[b].size()) * (f.rmseBound * scale) * (f.rmseBound * scale);
  out.maxErrorBound = std::max(out.maxErrorBound, f.maxErrorBound * scale);
  out.bytesUsed += f.bytesUsed;
  out.drift = out.drift || f.drift;
  out.streamsDecoded += f.streamsDecoded;
}

void Decoder::Blocked::frame(int64_t i, const Budget& budget, DecodedFrame& out, const ArrayDestination* to) {
  const int64_t N = table.numPoints;
  // The blocks are independent streams: one per pool thread (a block's own
  // parallel loops then run on its thread alone), each into its own frame.
  scratchOf.resize(blocks.size());
  WorkPool::shared().parallelFor(int64_t(blocks.size()), 1, [&](int64_t a, int64_t z) {
    for (int64_t b = a; b < z; ++b) blocks[size_t(b)]->frame(i, blockBudget(size_t(b), budget), scratchOf[size_t(b)]);
  });
  out.positions.resize(size_t(3 * N));
  gatherArrays(out, [&](size_t b) {
    const DecodedFrame& f = scratchOf[b];
    const std::vector<int64_t>& ids = table.localPointIds[b];
    for (int64_t local : ownedLocal[b])
      std::memcpy(&out.positions[3 * size_t(ids[size_t(local)])], &f.positions[3 * size_t(local)], 3 * sizeof(double));
  }, to);
  out.maxErrorBound = 0;
  out.bytesUsed = 0;
  out.drift = false;
  out.streamsDecoded = 0;
  double squares = 0;
  for (size_t b = 0; b < blocks.size(); ++b) pool(b, scratchOf[b], squares, out);
  readSeams(i);
  for (size_t k = 0; k < table.seamPoints.size(); ++k)
    std::memcpy(&out.positions[3 * size_t(table.seamPoints[k])], &seamPositions[3 * k], 3 * sizeof(double));
  out.time = scratchOf.front().time;
  out.segment = 0;
  out.bitsPerVertex = 8.0 * out.bytesUsed / double(N);
  // The points are N once each, the blocks' sums count seam points in every
  // block (with their lossy error, where they are exact): an upper bound.
  out.rmseBound = std::sqrt(squares / double(N));
  // The blocks' KG bounds are against their own spreads: none for the whole.
  out.kgBound = INFINITY;
}

void Decoder::Blocked::arrays(int64_t i, DecodedFrame& out, const ArrayDestination* to) {
  scratchOf.resize(blocks.size());
  WorkPool::shared().parallelFor(int64_t(blocks.size()), 1, [&](int64_t a, int64_t z) {
    for (int64_t b = a; b < z; ++b) blocks[size_t(b)]->arrays(i, scratchOf[size_t(b)]);
  });
  gatherArrays(out, [](size_t) {}, to);
  out.time = scratchOf.front().time;
}

void Decoder::Blocked::gatherArrays(DecodedFrame& out, const std::function<void(size_t)>& alsoPerBlock,
                                    const ArrayDestination* to) {
  // Every point has one owner and every cell one block: each tuple of the
  // output is written exactly once, by its block, so the blocks scatter in
  // parallel into arrays that need no clearing (the caller's memory, where
  // it gives it).
  const DecodedFrame& first = scratchOf.front();
  out.arrays.resize(first.arrays.size());
  std::vector<uint8_t*> into(first.arrays.size());
  for (size_t j = 0; j < first.arrays.size(); ++j) {
    const DataArray& in = first.arrays[j];
    into[j] = arrayMemory(out.arrays[j], j, in,
                          in.association == Association::Point ? table.numPoints : table.numCells, to);
  }
  WorkPool::shared().parallelFor(int64_t(blocks.size()), 1, [&](int64_t a, int64_t z) {
    for (size_t b = size_t(a); b < size_t(z); ++b) {
      const DecodedFrame& f = scratchOf[b];
      for (size_t j = 0; j < f.arrays.size() && j < out.arrays.size(); ++j) {
        const DataArray& in = f.arrays[j];
        if (in.association == Association::Point) scatterTuples(in, table.localPointIds[b], &ownedLocal[b], into[j]);
        else scatterTuples(in, table.cellIds[b], nullptr, into[j]);
      }
      alsoPerBlock(b);
    }
  });
  out.fieldReports = first.fieldReports;
  for (size_t b = 1; b < blocks.size(); ++b)
    for (size_t j = 0; j < scratchOf[b].fieldReports.size() && j < out.fieldReports.size(); ++j)
      mergeReport(out.fieldReports[j], scratchOf[b].fieldReports[j]);
}

void Decoder::Blocked::blockFrame(int64_t k, int64_t i, const Budget& budget, DecodedFrame& out) {
  if (k < 0 || k >= table.numBlocks()) throw Error("decoder: no block " + std::to_string(k));
  readSeams(i);
  blockFrameWithSeams(k, i, budget, out);
}

void Decoder::Blocked::blockFrameWithSeams(int64_t k, int64_t i, const Budget& budget, DecodedFrame& out) {
  blocks[size_t(k)]->frame(i, blockBudget(size_t(k), budget), out);
  double squares = 0;
  DecodedFrame pooled;
  pool(size_t(k), out, squares, pooled);
  out.rmseBound = std::sqrt(squares / double(table.pointIds[size_t(k)].size()));
  out.maxErrorBound = pooled.maxErrorBound;
  out.kgBound = INFINITY;
  for (const auto& [local, seam] : seamsOf[size_t(k)])
    std::memcpy(&out.positions[3 * size_t(local)], &seamPositions[3 * size_t(seam)], 3 * sizeof(double));
}

void Decoder::Blocked::buildLayout(int64_t first, int64_t last, int ghostLevels, PieceLayout& layout) {
  // One ghost level is each block's halo, stored with it: nothing of the
  // other blocks is decoded.  More levels are not stored: they come from
  // the blocks they reach (GhostRings.cpp).
  if (ghostLevels > 1) return buildRingLayout(first, last, ghostLevels, layout);
  layout = PieceLayout{};
  const bool ghosts = ghostLevels > 0;
  const auto inPiece = [&](int64_t k) { return k >= first && k < last; };
  for (int64_t k = first; k < last; ++k) {
    const std::vector<int64_t>& ids = table.localPointIds[size_t(k)];
    for (size_t v = 0; v < ids.size(); ++v)
      if (ghosts || !haloLocal[size_t(k)][v]) layout.pointIds.push_back(ids[v]);
  }
  std::sort(layout.pointIds.begin(), layout.pointIds.end());
  layout.pointIds.erase(std::unique(layout.pointIds.begin(), layout.pointIds.end()), layout.pointIds.end());
  std::unordered_set<int64_t> ghostTaken;
  for (int64_t k = first; k < last; ++k) {
    PieceLayout::Part part;
    part.block = k;
    const std::vector<int64_t>& ids = table.localPointIds[size_t(k)];
    part.at.resize(ids.size());
    for (size_t v = 0; v < ids.size(); ++v) part.at[v] = layoutIndex(layout, ids[v]);
    const std::vector<int64_t>& cellIds = streamCellIds[size_t(k)];
    const int64_t own = int64_t(table.cellIds[size_t(k)].size());
    const PolygonCells& c = blocks[size_t(k)]->cells();
    for (int64_t cell = 0; cell < c.numCells(); ++cell) {
      const bool halo = cell >= own;
      // A halo cell another block of this piece owns is that block's cell
      // here; one in the halos of two of the piece's blocks is taken once.
      if (halo && (!ghosts || inPiece(cellOwner[size_t(cellIds[size_t(cell)])]) ||
                   !ghostTaken.insert(cellIds[size_t(cell)]).second))
        continue;
      for (int64_t q = c.offsets[size_t(cell)]; q < c.offsets[size_t(cell) + 1]; ++q)
        layout.cells.connectivity.push_back(part.at[size_t(c.connectivity[size_t(q)])]);
      layout.cells.offsets.push_back(int64_t(layout.cells.connectivity.size()));
      layout.cellIds.push_back(cellIds[size_t(cell)]);
      layout.ghostCell.push_back(halo ? 1 : 0);
      part.cells.push_back(cell);
    }
    layout.parts.push_back(std::move(part));
  }
  if (!ghosts) layout.ghostCell.clear();
  finishLayout(first, last, ghostLevels, layout);
}

int64_t Decoder::Blocked::layoutIndex(const PieceLayout& layout, int64_t id) {
  const auto it = std::lower_bound(layout.pointIds.begin(), layout.pointIds.end(), id);
  return it != layout.pointIds.end() && *it == id ? int64_t(it - layout.pointIds.begin()) : -1;
}

void Decoder::Blocked::finishLayout(int64_t first, int64_t last, int ghostLevels, PieceLayout& layout) const {
  if (ghostLevels > 0) {
    layout.ghostPoint.resize(layout.pointIds.size());
    for (size_t v = 0; v < layout.pointIds.size(); ++v) {
      const int32_t k = owner[size_t(layout.pointIds[v])];
      layout.ghostPoint[v] = k >= first && k < last ? 0 : 1;
    }
  }
  layout.first = first;
  layout.last = last;
  layout.ghostLevels = ghostLevels;
}

void Decoder::Blocked::piece(int64_t first, int64_t last, int ghostLevels, int64_t i, const Budget& budget,
                             PieceLayout& layout, DecodedFrame& out, const ArrayDestination* to) {
  if (first < 0 || last > table.numBlocks() || first >= last)
    throw Error("decoder: no blocks " + std::to_string(first) + " to " + std::to_string(last - 1));
  if (layout.first != first || layout.last != last || layout.ghostLevels != ghostLevels)
    buildLayout(first, last, ghostLevels, layout);
  const size_t n = layout.pointIds.size();
  out.positions.resize(3 * n);
  out.rmseBound = out.maxErrorBound = 0;
  out.kgBound = INFINITY;
  out.bytesUsed = 0;
  out.drift = false;
  out.streamsDecoded = 0;
  DecodedFrame& f = scratch;
  std::vector<uint8_t*> into;  // where each array's tuples go
  size_t cellAt = 0;           // the piece's cells taken so far
  readSeams(i);  // once for all the piece's blocks
  for (size_t p = 0; p < layout.parts.size(); ++p) {
    const PieceLayout::Part& part = layout.parts[p];
    blockFrameWithSeams(part.block, i, budget, f);  // seam points exact: any block's copy is the one
    const std::vector<int64_t>& at = part.at;
    for (size_t v = 0; v < at.size(); ++v)
      if (at[v] >= 0) std::memcpy(&out.positions[3 * size_t(at[v])], &f.positions[3 * v], 3 * sizeof(double));
    if (p == 0) {
      // The piece's arrays: its points' tuples, and its cells' in the
      // parts' order (the caller's memory, where it gives it).
      size_t cells = 0;
      for (const PieceLayout::Part& q : layout.parts) cells += q.cells.size();
      out.arrays.resize(f.arrays.size());
      out.fieldReports = f.fieldReports;
      into.assign(f.arrays.size(), nullptr);
      for (size_t j = 0; j < f.arrays.size(); ++j) {
        const DataArray& in = f.arrays[j];
        into[j] = arrayMemory(out.arrays[j], j, in, int64_t(in.association == Association::Point ? n : cells), to);
      }
      cellAt = 0;
    }
    for (size_t j = 0; j < f.arrays.size() && j < out.arrays.size(); ++j) {
      const DataArray& in = f.arrays[j];
      const size_t tuple = size_t(in.components) * size_t(valueTypeSize(in.type));
      if (in.association == Association::Point) {
        for (size_t v = 0; v < at.size(); ++v)
          if (at[v] >= 0) std::memcpy(into[j] + size_t(at[v]) * tuple, &in.bytes[v * tuple], tuple);
      } else {
        for (size_t k = 0; k < part.cells.size(); ++k)
          std::memcpy(into[j] + (cellAt + k) * tuple, &in.bytes[size_t(part.cells[k]) * tuple], tuple);
      }
      if (p > 0) mergeReport(out.fieldReports[j], f.fieldReports[j]);
    }
    // Each block's bounds hold for its points: the largest holds for all.
    out.rmseBound = std::max(out.rmseBound, f.rmseBound);
    out.maxErrorBound = std::max(out.maxErrorBound, f.maxErrorBound);
    out.bytesUsed += f.bytesUsed;
    out.drift = out.drift || f.drift;
    out.streamsDecoded += f.streamsDecoded;
    out.time = f.time;
    cellAt += part.cells.size();
  }
  out.bitsPerVertex = n > 0 ? 8.0 * out.bytesUsed / double(n) : 0.0;
}

const PolygonCells& Decoder::Blocked::userCells() {
  if (cellsReady) return cells;
  std::vector<int64_t> size(size_t(table.numCells) + 1, 0);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const PolygonCells& c = blocks[b]->cells();
    for (size_t j = 0; j < table.cellIds[b].size(); ++j)
      size[size_t(table.cellIds[b][j]) + 1] = c.offsets[j + 1] - c.offsets[j];
  }
  for (size_t c = 0; c < size_t(table.numCells); ++c) size[c + 1] += size[c];
  cells.offsets = size;
  cells.connectivity.assign(size_t(size.back()), 0);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const PolygonCells& c = blocks[b]->cells();
    const std::vector<int64_t>& ids = table.localPointIds[b];
    for (size_t j = 0; j < table.cellIds[b].size(); ++j) {
      int64_t at = cells.offsets[size_t(table.cellIds[b][j])];
      for (int64_t q = c.offsets[j]; q < c.offsets[j + 1]; ++q) cells.connectivity[size_t(at++)] = ids[size_t(c.connectivity[size_t(q)])];
    }
  }
  cellsReady = true;
  return cells;
}

FieldReport Decoder::Blocked::storedField(int64_t i, size_t k) const {
  FieldReport r = blocks.front()->storedField(i, k);
  for (size_t b = 1; b < blocks.size(); ++b) {
    mergeReport(r, blocks[b]->storedField(i, k));
  }
  return r;
}

} // namespace awc
