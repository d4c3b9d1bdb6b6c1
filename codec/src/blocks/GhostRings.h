// GhostRings: ghost levels beyond the one a blocked file stores.  Each
// block's stream codes its halo, the other blocks' cells that share a point
// with its own: ParaView's first ghost level, read without decoding any
// other block.  A second level and more are the cells that share a point
// with the levels inside them; they lie in other blocks, which are decoded
// for them (DESIGN.md, "Spatial blocks").
#pragma once

#include "awc/TriangleMesh.h"
#include "blocks/BlockTable.h"

#include <cstdint>
#include <functional>
#include <vector>

namespace awc {

// Per block, the indices (into the block's own cells, increasing) of the
// cells within `levels` rings of the own cells of blocks [first, last), not
// counting those; empty for the blocks of the piece.  blockCells(b) is block
// b's stream cells (own cells first, in table.cellIds[b]'s order, then its
// halo), in its local point indices (table.pointIds[b]).  Only the blocks the
// rings reach are asked for.
std::vector<std::vector<int64_t>> ghostRings(const BlockTable& table, int64_t first, int64_t last, int levels,
                                             const std::function<const PolygonCells&(size_t)>& blockCells);

} // namespace awc
