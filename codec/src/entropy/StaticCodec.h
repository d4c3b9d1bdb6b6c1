// Lossless coding of the static part's pieces: the user's cells exactly as
// given, the quad diagonals chosen for the triangulation, and data arrays
// (byte-shuffled zstd).  Every decoder validates counts against limits the
// caller knows (point and cell counts) before it allocates.
#pragma once

#include "awc/DataArray.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace awc {

class ByteReader;
class ByteWriter;

void writeCells(ByteWriter& w, const PolygonCells& cells);
// major: the stream's format version (its cells coder).
PolygonCells readCells(ByteReader& r, int64_t numPoints, int64_t numCells, uint16_t major);

void writeBits(ByteWriter& w, const std::vector<uint8_t>& bits);
std::vector<uint8_t> readBits(ByteReader& r, size_t maxCount);

// Lossless array values: byte k of every value together (exponents and high
// bytes of floats line up), then zstd.  unshuffleZstd refuses anything but
// exactly `bytes` bytes of output.
std::vector<uint8_t> shuffleZstd(const std::vector<uint8_t>& values, size_t typeSize);
std::vector<uint8_t> unshuffleZstd(const uint8_t* data, size_t size, size_t bytes, size_t typeSize,
                                   const std::string& what);

// Checks an array the user hands in before it is written.
void validateArray(const DataArray& a, int64_t numPoints, int64_t numCells, const std::string& where);

} // namespace awc
