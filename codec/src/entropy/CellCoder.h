// Lossless coding of the user's cells exactly as given (order of cells and of
// vertices in each cell kept), with the range coder.  Format 9: an index is
// predicted first from the edges earlier cells left open (a neighbour across
// an edge uses it reversed, so the vertex that closes one is likely next),
// then sent as its place in a short move-to-front list of recent vertices,
// as the lowest vertex no cell used yet, as the previous index plus one, or,
// rarely, as a delta; cell sizes as "same as the previous cell".
#pragma once

#include "awc/TriangleMesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace awc {

std::vector<uint8_t> encodeCells(const PolygonCells& cells);
// Throws awc::Error (what + ": ...") for corrupt data or an index >= numPoints.
PolygonCells decodeCells(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells,
                         const std::string& what);
// Formats 3-8 (RecentVertexCells.cpp): recent vertices and deltas alone.
PolygonCells decodeRecentVertexCells(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells,
                                     const std::string& what);

} // namespace awc
