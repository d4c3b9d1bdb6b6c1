#include "blocks/BlockTable.h"

#include "blocks/SpatialPartition.h"
#include "container/ByteStream.h"
#include "entropy/Zstd.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace awc {

namespace {

constexpr uint64_t kMaxPoints = uint64_t(1) << 30;
constexpr uint64_t kMaxCells = uint64_t(1) << 32;

void putIds(ByteWriter& w, const std::vector<int64_t>& ids) {
  int64_t previous = -1;
  for (int64_t v : ids) {
    w.varint(uint64_t(v - previous - 1));  // increasing: gaps
    previous = v;
  }
}

std::vector<int64_t> getIds(ByteReader& r, uint64_t count, uint64_t limit, const char* what) {
  std::vector<int64_t> ids(static_cast<size_t>(count));
  uint64_t next = 0;
  for (uint64_t k = 0; k < count; ++k) {
    const uint64_t v = next + r.varint(limit, what);
    if (v >= limit) throw Error(r.what() + ": " + what + " " + std::to_string(v) + " out of range");
    ids[size_t(k)] = int64_t(v);
    next = v + 1;
  }
  return ids;
}

} // namespace

std::vector<uint8_t> encodeBlockTable(const BlockTable& t) {
  ByteWriter w;
  w.varint(uint64_t(t.numBlocks()));
  w.varint(uint64_t(t.numPoints));
  w.varint(uint64_t(t.numCells));
  w.f64(t.diagonal);
  w.f64(t.targetError);
  w.u8(t.seamBytes);
  for (size_t k = 0; k < t.streams.size(); ++k) {
    w.u64(t.streams[k].offset);
    w.u64(t.streams[k].length);
    w.varint(t.pointIds[k].size());
    w.varint(t.cellIds[k].size());
    w.varint(t.haloCellIds[k].size());
    w.varint(t.haloPointIds[k].size());
  }
  ByteWriter ids;
  for (size_t k = 0; k < t.streams.size(); ++k) {
    putIds(ids, t.pointIds[k]);
    putIds(ids, t.cellIds[k]);
    putIds(ids, t.haloCellIds[k]);
    putIds(ids, t.haloPointIds[k]);
  }
  const std::vector<uint8_t> packed = zstdPack(ids.bytes());
  w.varint(packed.size());
  w.raw(packed.data(), packed.size());
  w.varint(t.seams.size());
  for (const SeamRecord& s : t.seams) {
    w.u64(s.offset);
    w.u32(s.size);
    w.u32(s.crc);
  }
  return w.bytes();
}

BlockTable decodeBlockTable(const uint8_t* data, size_t size, uint64_t tableOffset,
                            const std::string& what) {
  ByteReader r(data, size, what + ": section BLKS");
  BlockTable t;
  const uint64_t k = r.varint(kMaxBlocks, "block count");
  if (k < 2) throw Error(r.what() + ": " + std::to_string(k) + " blocks (a blocked file has 2 or more)");
  t.numPoints = int64_t(r.varint(kMaxPoints, "point count"));
  t.numCells = int64_t(r.varint(kMaxCells, "cell count"));
  if (t.numPoints == 0 || t.numCells == 0) throw Error(r.what() + ": an empty mesh");
  t.diagonal = r.finite("diagonal");
  if (!(t.diagonal > 0)) throw Error(r.what() + ": diagonal " + formatNumber(t.diagonal) + " is not positive");
  t.targetError = r.finite("target error");
  t.seamBytes = r.u8();
  if (t.seamBytes != 4 && t.seamBytes != 8)
    throw Error(r.what() + ": " + std::to_string(t.seamBytes) + " bytes per seam coordinate (4 or 8)");
  t.streams.resize(size_t(k));
  std::vector<uint64_t> numPoints(static_cast<size_t>(k)), numCells(static_cast<size_t>(k));
  std::vector<uint64_t> numHaloCells(static_cast<size_t>(k)), numHaloPoints(static_cast<size_t>(k));
  uint64_t streamEnd = 16, totalPoints = 0, totalCells = 0, totalHalo = 0;
  for (size_t b = 0; b < size_t(k); ++b) {
    BlockStream& s = t.streams[b];
    s.offset = r.u64();
    s.length = r.u64();
    // In order, after the file header, before BLKS, not overlapping.
    if (s.offset < streamEnd || s.length < 32 || s.length > tableOffset || s.offset > tableOffset - s.length)
      throw Error(r.what() + ": block " + std::to_string(b) + "'s stream lies outside the file (file corrupted)");
    streamEnd = s.offset + s.length;
    numPoints[b] = r.varint(uint64_t(t.numPoints), "block point count");
    numCells[b] = r.varint(uint64_t(t.numCells), "block cell count");
    numHaloCells[b] = r.varint(uint64_t(t.numCells), "halo cell count");
    numHaloPoints[b] = r.varint(numPoints[b], "halo point count");
    if (numPoints[b] == 0 || numCells[b] == 0)
      throw Error(r.what() + ": block " + std::to_string(b) + " is empty (file corrupted)");
    totalPoints += numPoints[b];
    totalCells += numCells[b];
    totalHalo += numHaloCells[b];
  }
  // Every cell in one block; a point at most in every block (seams): the
  // counts bound what the id lists may allocate.
  if (totalCells != uint64_t(t.numCells))
    throw Error(r.what() + ": the blocks hold " + std::to_string(totalCells) + " cells, the mesh " +
                std::to_string(t.numCells) + " (file corrupted)");
  if (totalPoints > 4 * uint64_t(t.numPoints) + uint64_t(k) * 1024 || totalHalo > 4 * uint64_t(t.numCells) + uint64_t(k) * 1024)
    throw Error(r.what() + ": the blocks hold " + std::to_string(totalPoints) + " points and " +
                std::to_string(totalHalo) + " halo cells for " + std::to_string(t.numPoints) + " points and " +
                std::to_string(t.numCells) + " cells (file corrupted)");
  const uint64_t packedSize = r.varint(r.remaining(), "id list length");
  const std::vector<uint8_t> raw = zstdUnpack(r.raw(size_t(packedSize)), size_t(packedSize),
                                              size_t(5 * (2 * totalPoints + totalCells + totalHalo)), r.what() + ": id lists");
  ByteReader ids(raw.data(), raw.size(), r.what() + ": id lists");
  std::vector<uint8_t> cellSeen(static_cast<size_t>(t.numCells), 0), pointSeen(static_cast<size_t>(t.numPoints), 0);
  for (size_t b = 0; b < size_t(k); ++b) {
    t.pointIds.push_back(getIds(ids, numPoints[b], uint64_t(t.numPoints), "point id"));
    t.cellIds.push_back(getIds(ids, numCells[b], uint64_t(t.numCells), "cell id"));
    t.haloCellIds.push_back(getIds(ids, numHaloCells[b], uint64_t(t.numCells), "halo cell id"));
    t.haloPointIds.push_back(getIds(ids, numHaloPoints[b], uint64_t(t.numPoints), "halo point id"));
    const std::vector<int64_t>& points = t.pointIds.back();
    const std::vector<int64_t>& own = t.cellIds.back();
    const std::vector<int64_t>& haloPoints = t.haloPointIds.back();
    for (int64_t c : own) {
      if (cellSeen[size_t(c)]) throw Error(r.what() + ": cell " + std::to_string(c) + " is in two blocks (file corrupted)");
      cellSeen[size_t(c)] = 1;
    }
    for (int64_t c : t.haloCellIds.back())
      if (std::binary_search(own.begin(), own.end(), c))
        throw Error(r.what() + ": cell " + std::to_string(c) + " is block " + std::to_string(b) + "'s own and its halo's (file corrupted)");
    // A point is owned by a block whose own cells use it: not a halo point there.
    size_t h = 0;
    for (int64_t v : points) {
      while (h < haloPoints.size() && haloPoints[h] < v) ++h;
      const bool haloOnly = h < haloPoints.size() && haloPoints[h] == v;
      if (!haloOnly) pointSeen[size_t(v)] = 1;
    }
    for (int64_t v : haloPoints)
      if (!std::binary_search(points.begin(), points.end(), v))
        throw Error(r.what() + ": halo point " + std::to_string(v) + " is not one of block " + std::to_string(b) + "'s points (file corrupted)");
  }
  if (ids.remaining() != 0) throw Error(r.what() + ": id lists have trailing bytes (file corrupted)");
  for (int64_t v = 0; v < t.numPoints; ++v)
    if (!pointSeen[size_t(v)]) throw Error(r.what() + ": point " + std::to_string(v) + " is no block's own (file corrupted)");
  t.seamPoints = seamPointsOf(t.pointIds, t.numPoints);
  const uint64_t frames = r.varint(r.remaining() / 16, "seam record count");
  t.seams.resize(size_t(frames));
  for (SeamRecord& s : t.seams) {
    s.offset = r.u64();
    s.size = r.u32();
    s.crc = r.u32();
    if (s.offset < streamEnd || s.size > tableOffset || s.offset > tableOffset - s.size)
      throw Error(r.what() + ": a seam record lies outside the file (file corrupted)");
  }
  if (r.remaining() != 0) throw Error(r.what() + ": trailing bytes (file corrupted)");
  return t;
}

std::vector<uint8_t> encodeSeamRecord(const double* positions, size_t numSeamPoints, uint8_t seamBytes) {
  const size_t n = 3 * numSeamPoints;
  std::vector<uint8_t> shuffled(n * seamBytes);
  for (size_t i = 0; i < n; ++i) {
    uint8_t bytes[8];
    if (seamBytes == 4) {
      const float f = float(positions[i]);
      std::memcpy(bytes, &f, 4);
    } else {
      std::memcpy(bytes, &positions[i], 8);
    }
    for (size_t b = 0; b < seamBytes; ++b) shuffled[b * n + i] = bytes[b];
  }
  return zstdPack(shuffled);
}

void decodeSeamRecord(const uint8_t* data, size_t size, size_t numSeamPoints, uint8_t seamBytes, double* positions,
                      const std::string& what) {
  const size_t n = 3 * numSeamPoints;
  const std::vector<uint8_t> shuffled = zstdUnpack(data, size, n * seamBytes, what);
  if (shuffled.size() != n * seamBytes)
    throw Error(what + ": " + std::to_string(shuffled.size()) + " bytes for " + std::to_string(numSeamPoints) +
                " seam points (file corrupted)");
  for (size_t i = 0; i < n; ++i) {
    uint8_t bytes[8];
    for (size_t b = 0; b < seamBytes; ++b) bytes[b] = shuffled[b * n + i];
    if (seamBytes == 4) {
      float f;
      std::memcpy(&f, bytes, 4);
      positions[i] = double(f);
    } else {
      std::memcpy(&positions[i], bytes, 8);
    }
    if (!std::isfinite(positions[i])) throw Error(what + ": a seam coordinate is not finite (file corrupted)");
  }
}

void orderBlockPoints(BlockTable& t, bool ownPointsFirst) {
  t.ownPointsFirst = ownPointsFirst;
  t.localPointIds.assign(t.pointIds.size(), {});
  for (size_t b = 0; b < t.pointIds.size(); ++b) {
    std::vector<int64_t>& out = t.localPointIds[b];
    if (!ownPointsFirst) {
      out = t.pointIds[b];
      continue;
    }
    const std::vector<int64_t>& halo = t.haloPointIds[b];
    out.reserve(t.pointIds[b].size());
    size_t h = 0;  // both increase: one merge
    for (int64_t v : t.pointIds[b]) {
      while (h < halo.size() && halo[h] < v) ++h;
      if (!(h < halo.size() && halo[h] == v)) out.push_back(v);
    }
    out.insert(out.end(), halo.begin(), halo.end());
  }
}

int64_t localPointIndex(const BlockTable& t, size_t b, int64_t p) {
  const std::vector<int64_t>& ids = t.pointIds[b];
  const int64_t rank = int64_t(std::lower_bound(ids.begin(), ids.end(), p) - ids.begin());
  if (!t.ownPointsFirst) return rank;
  const std::vector<int64_t>& halo = t.haloPointIds[b];
  const auto h = std::lower_bound(halo.begin(), halo.end(), p);
  const int64_t below = int64_t(h - halo.begin());
  if (h != halo.end() && *h == p) return int64_t(ids.size() - halo.size()) + below;
  return rank - below;
}

} // namespace awc
