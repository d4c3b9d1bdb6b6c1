#include "blocks/SpatialPartition.h"

#include <algorithm>
#include <array>
#include <limits>

namespace awc {

namespace {

struct Centroid {
  std::array<double, 3> x;
  int64_t cell;
};

// Splits [begin, end) into `blocks` parts, writing each cell's block.
void bisect(std::vector<Centroid>& c, size_t begin, size_t end, int firstBlock, int blocks, std::vector<int32_t>& blockOf) {
  if (blocks <= 1 || end - begin <= 1) {
    for (size_t k = begin; k < end; ++k) blockOf[size_t(c[k].cell)] = firstBlock;
    return;
  }
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (size_t k = begin; k < end; ++k)
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[k].x[a]), hi[a] = std::max(hi[a], c[k].x[a]);
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  const int left = blocks / 2;
  const size_t mid = begin + (end - begin) * size_t(left) / size_t(blocks);
  // Ties broken by cell index: the same input always gives the same blocks.
  std::nth_element(c.begin() + long(begin), c.begin() + long(mid), c.begin() + long(end),
                   [axis](const Centroid& a, const Centroid& b) {
                     return a.x[size_t(axis)] != b.x[size_t(axis)] ? a.x[size_t(axis)] < b.x[size_t(axis)]
                                                                   : a.cell < b.cell;
                   });
  bisect(c, begin, mid, firstBlock, left, blockOf);
  bisect(c, mid, end, firstBlock + left, blocks - left, blockOf);
}

} // namespace

std::vector<int64_t> seamPointsOf(const std::vector<std::vector<int64_t>>& pointIds, int64_t numPoints) {
  std::vector<uint8_t> count(static_cast<size_t>(numPoints), 0);
  for (const std::vector<int64_t>& ids : pointIds)
    for (int64_t v : ids) count[size_t(v)] = uint8_t(std::min(2, count[size_t(v)] + 1));
  std::vector<int64_t> seam;
  for (int64_t v = 0; v < numPoints; ++v)
    if (count[size_t(v)] >= 2) seam.push_back(v);
  return seam;
}

std::vector<int32_t> pointOwners(const std::vector<std::vector<int64_t>>& pointIds,
                                 const std::vector<std::vector<int64_t>>& haloPointIds, int64_t numPoints) {
  std::vector<int32_t> owner(static_cast<size_t>(numPoints), -1);
  for (size_t b = 0; b < pointIds.size(); ++b) {
    const std::vector<int64_t>& halo = haloPointIds[b];
    size_t h = 0;  // both lists increase: one merge
    for (int64_t v : pointIds[b]) {
      while (h < halo.size() && halo[h] < v) ++h;
      if (!(h < halo.size() && halo[h] == v) && owner[size_t(v)] < 0) owner[size_t(v)] = int32_t(b);
    }
  }
  return owner;
}

SpatialPartition partitionCells(const double* positions, int64_t numPoints, const PolygonCells& cells, int blocks) {
  const int64_t numCells = cells.numCells();
  std::vector<Centroid> c(static_cast<size_t>(numCells));
  for (int64_t k = 0; k < numCells; ++k) {
    std::array<double, 3> sum = {0, 0, 0};
    const int64_t b = cells.offsets[size_t(k)], e = cells.offsets[size_t(k) + 1];
    for (int64_t j = b; j < e; ++j)
      for (int a = 0; a < 3; ++a) sum[size_t(a)] += positions[3 * cells.connectivity[size_t(j)] + a];
    for (int a = 0; a < 3; ++a) sum[size_t(a)] /= double(std::max<int64_t>(1, e - b));
    c[size_t(k)] = {sum, k};
  }
  std::vector<int32_t> blockOf(static_cast<size_t>(numCells), 0);
  bisect(c, 0, c.size(), 0, blocks, blockOf);

  SpatialPartition p;
  p.pointIds.resize(size_t(blocks));
  p.cellIds.resize(size_t(blocks));
  p.haloCellIds.resize(size_t(blocks));
  p.haloPointIds.resize(size_t(blocks));
  for (int64_t k = 0; k < numCells; ++k) p.cellIds[size_t(blockOf[size_t(k)])].push_back(k);
  std::vector<uint8_t> used(static_cast<size_t>(numPoints), 0);
  for (int64_t v : cells.connectivity) used[size_t(v)] = 1;
  // Each block's own points (mark[v] == b + 1 while block b is visited).
  std::vector<int32_t> mark(static_cast<size_t>(numPoints), 0);
  for (int b = 0; b < blocks; ++b)
    for (int64_t k : p.cellIds[size_t(b)])
      for (int64_t j = cells.offsets[size_t(k)]; j < cells.offsets[size_t(k) + 1]; ++j) {
        const int64_t v = cells.connectivity[size_t(j)];
        if (mark[size_t(v)] != b + 1) mark[size_t(v)] = b + 1, p.pointIds[size_t(b)].push_back(v);
      }
  // The blocks whose own cells use each point (CSR; most points have one).
  std::vector<int64_t> start(static_cast<size_t>(numPoints) + 1, 0);
  for (const std::vector<int64_t>& ids : p.pointIds)
    for (int64_t v : ids) ++start[size_t(v) + 1];
  for (size_t v = 0; v < size_t(numPoints); ++v) start[v + 1] += start[v];
  std::vector<int32_t> users(static_cast<size_t>(start.back()));
  std::vector<int64_t> fill(start.begin(), start.end() - 1);
  for (int b = 0; b < blocks; ++b)
    for (int64_t v : p.pointIds[size_t(b)]) users[size_t(fill[size_t(v)]++)] = b;
  const auto usedBy = [&](int64_t v, int b) {
    return std::find(users.begin() + start[size_t(v)], users.begin() + start[size_t(v) + 1], b) !=
           users.begin() + start[size_t(v) + 1];
  };
  // Halos: a cell is in the halo of every other block that uses one of its
  // points, visited in cell order (so each halo is increasing).
  if (blocks > 1) {
    std::vector<int64_t> lastCell(static_cast<size_t>(blocks), -1);
    for (int64_t k = 0; k < numCells; ++k)
      for (int64_t j = cells.offsets[size_t(k)]; j < cells.offsets[size_t(k) + 1]; ++j) {
        const int64_t v = cells.connectivity[size_t(j)];
        for (int64_t u = start[size_t(v)]; u < start[size_t(v) + 1]; ++u) {
          const int b = users[size_t(u)];
          if (b == blockOf[size_t(k)] || lastCell[size_t(b)] == k) continue;
          lastCell[size_t(b)] = k;
          p.haloCellIds[size_t(b)].push_back(k);
        }
      }
  }
  std::vector<int32_t> halo(static_cast<size_t>(numPoints), 0);  // halo[v] == b + 1: block b's halo has v
  for (int b = 0; b < blocks; ++b) {
    std::vector<int64_t>& ids = p.pointIds[size_t(b)];
    for (int64_t k : p.haloCellIds[size_t(b)])
      for (int64_t j = cells.offsets[size_t(k)]; j < cells.offsets[size_t(k) + 1]; ++j) {
        const int64_t v = cells.connectivity[size_t(j)];
        if (halo[size_t(v)] != b + 1 && !usedBy(v, b)) {
          halo[size_t(v)] = b + 1;
          p.haloPointIds[size_t(b)].push_back(v);
        }
      }
    if (b == 0)
      for (int64_t v = 0; v < numPoints; ++v)
        if (!used[size_t(v)]) ids.push_back(v);  // points in no cell: block 0 keeps them
    std::sort(p.haloPointIds[size_t(b)].begin(), p.haloPointIds[size_t(b)].end());
    ids.insert(ids.end(), p.haloPointIds[size_t(b)].begin(), p.haloPointIds[size_t(b)].end());
    std::sort(ids.begin(), ids.end());
  }
  p.seamPoints = seamPointsOf(p.pointIds, numPoints);
  return p;
}

std::vector<int64_t> streamCells(const std::vector<int64_t>& own, const std::vector<int64_t>& halo) {
  std::vector<int64_t> all = own;
  all.insert(all.end(), halo.begin(), halo.end());
  return all;
}

PolygonCells blockCells(const PolygonCells& cells, const std::vector<int64_t>& cellIds,
                        const std::vector<int64_t>& pointIds, int64_t numPoints) {
  std::vector<int64_t> local(static_cast<size_t>(numPoints), -1);
  for (size_t k = 0; k < pointIds.size(); ++k) local[size_t(pointIds[k])] = int64_t(k);
  PolygonCells out;
  for (int64_t c : cellIds) {
    for (int64_t j = cells.offsets[size_t(c)]; j < cells.offsets[size_t(c) + 1]; ++j)
      out.connectivity.push_back(local[size_t(cells.connectivity[size_t(j)])]);
    out.offsets.push_back(int64_t(out.connectivity.size()));
  }
  return out;
}

} // namespace awc
