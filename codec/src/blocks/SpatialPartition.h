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
// Seam points are those two or more blocks hold; their owner is the first.
#pragma once

#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace awc {

struct SpatialPartition {
  std::vector<std::vector<int64_t>> pointIds;  // per block: user point indices, increasing
  std::vector<std::vector<int64_t>> cellIds;   // per block: user cell indices, increasing
  std::vector<int64_t> seamPoints;             // user indices held by >= 2 blocks, increasing
  int64_t numBlocks() const { return int64_t(pointIds.size()); }
};

// positions: 3 per point.  blocks >= 1.
SpatialPartition partitionCells(const double* positions, int64_t numPoints, const PolygonCells& cells, int blocks);

// The seam points of the blocks whose ids are given (the blocks' union).
std::vector<int64_t> seamPointsOf(const std::vector<std::vector<int64_t>>& pointIds, int64_t numPoints);

// A block's cells on its own points (cellIds and pointIds from a partition).
PolygonCells blockCells(const PolygonCells& cells, const std::vector<int64_t>& cellIds,
                        const std::vector<int64_t>& pointIds, int64_t numPoints);

} // namespace awc
