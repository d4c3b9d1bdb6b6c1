// A mesh piece as bytes: what a rank sends the rank that merges (the
// writer under MPI).  Bulk arrays travel as they are in memory; every count
// is checked against the bytes before anything is allocated by it, and
// mergePieces() checks what the piece means.
#include "awc/MeshPieces.h"

#include "container/ArrayBytes.h"
#include "container/ByteStream.h"
#include "awc/Error.h"

namespace awc {

std::vector<uint8_t> encodeMeshPiece(const MeshPiece& p) {
  size_t size = 64 + 8 * (p.positions.size() + p.cells.offsets.size() + p.cells.connectivity.size() +
                          p.globalPointIds.size() + p.globalCellIds.size()) + p.ghostPoint.size();
  for (const DataArray& a : p.arrays) size += 32 + a.name.size() + a.bytes.size();
  ByteWriter w;
  w.bytes().reserve(size);
  writeRawVector(w, p.positions);
  writeRawVector(w, p.cells.offsets);
  writeRawVector(w, p.cells.connectivity);
  writeRawVector(w, p.globalPointIds);
  writeRawVector(w, p.globalCellIds);
  writeRawVector(w, p.ghostPoint);
  w.varint(p.arrays.size());
  for (const DataArray& a : p.arrays) encodeDataArray(w, a);
  return std::move(w.bytes());
}

MeshPiece decodeMeshPiece(const uint8_t* data, size_t size) {
  ByteReader r(data, size, "a mesh piece from another rank");
  MeshPiece p;
  p.positions = readRawVector<double>(r, "positions");
  p.cells.offsets = readRawVector<int64_t>(r, "cell offsets");
  p.cells.connectivity = readRawVector<int64_t>(r, "cells");
  p.globalPointIds = readRawVector<int64_t>(r, "global point ids");
  p.globalCellIds = readRawVector<int64_t>(r, "global cell ids");
  p.ghostPoint = readRawVector<uint8_t>(r, "ghost point flags");
  const size_t numArrays = size_t(r.varint(4096, "array count"));
  for (size_t k = 0; k < numArrays; ++k) p.arrays.push_back(decodeDataArray(r));
  if (r.remaining() != 0) throw Error(r.what() + ": " + std::to_string(r.remaining()) + " bytes too many");
  return p;
}

} // namespace awc
