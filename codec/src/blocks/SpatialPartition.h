// SpatialPartition: the user's cells cut into K spatial blocks, and what
// each block holds.
//
// Recursive coordinate bisection of the cells' centroids in the first
// frame: the cells are split along the longest axis of their bounding box
// at the point that gives each side its share of blocks, until every part
// is one block.  Blocks are compact and about equal in cells, which is what
// a parallel reader wants (equal work, short seams).  A block's points are
// the points its cells use, in increasing user index (so a block's order is
// the user's order restricted to it); points in no cell go to block 0.
//
// Each block also holds a halo: the other blocks' cells that share a point
// with its own (one ring), so that a parallel reader has the ghost cells
// ParaView asks for without decoding the neighbours.  A block's points are
// those of its own and its halo cells; haloPointIds are the ones only its
// halo uses.  Seam points are those two or more blocks hold (the halo's
// points among them, so ghost copies are exact); a point's owner is the
// first block whose own cells use it.
#pragma once

#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace awc {

struct SpatialPartition {
  std::vector<std::vector<int64_t>> pointIds;      // per block: user point indices, increasing (halo's included)
  std::vector<std::vector<int64_t>> cellIds;       // per block: its own cells' user indices, increasing
  std::vector<std::vector<int64_t>> haloCellIds;   // per block: its halo cells' user indices, increasing
  std::vector<std::vector<int64_t>> haloPointIds;  // per block: the points only its halo uses, increasing
  std::vector<int64_t> seamPoints;             // user indices held by >= 2 blocks, increasing
  int64_t numBlocks() const { return int64_t(pointIds.size()); }
};

// positions: 3 per point.  blocks >= 1.
SpatialPartition partitionCells(const double* positions, int64_t numPoints, const PolygonCells& cells, int blocks);

// The seam points of the blocks whose ids are given (the blocks' union).
std::vector<int64_t> seamPointsOf(const std::vector<std::vector<int64_t>>& pointIds, int64_t numPoints);

// Per user point, the block a reader takes it from: the first block whose
// own cells use it (a halo's copy never owns it); -1 for a point no block's
// own cells use.  pointIds and haloPointIds as in SpatialPartition.
std::vector<int32_t> pointOwners(const std::vector<std::vector<int64_t>>& pointIds,
                                 const std::vector<std::vector<int64_t>>& haloPointIds, int64_t numPoints);

// A block's cells on its own points (cellIds and pointIds from a partition).
PolygonCells blockCells(const PolygonCells& cells, const std::vector<int64_t>& cellIds,
                        const std::vector<int64_t>& pointIds, int64_t numPoints);
// A block's stream cells: its own, then its halo's.
std::vector<int64_t> streamCells(const std::vector<int64_t>& own, const std::vector<int64_t>& halo);

} // namespace awc
