// Lossless coding of the user's cells exactly as given (order of cells and of
// vertices in each cell kept), with the range coder.  Consecutive cells of a
// mesh share vertices, so each index is sent as its position in a short
// move-to-front list of recently used vertices, as "the next vertex not seen
// yet", or, rarely, explicitly; cell sizes as "same as the previous cell".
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

} // namespace awc
