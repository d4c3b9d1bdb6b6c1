// A mesh piece as bytes: what a rank sends the rank that merges (the
// writer under MPI).  Bulk arrays travel as they are in memory; every count
// is checked against the bytes before anything is allocated by it, and
// mergePieces() checks what the piece means.
#include "awc/MeshPieces.h"

#include "container/ByteStream.h"
#include "awc/Error.h"

#include <cstring>

namespace awc {

namespace {

constexpr const char* kWhat = "a mesh piece from another rank";

template <class T>
void writeVector(ByteWriter& w, const std::vector<T>& v) {
  w.varint(v.size());
  w.raw(reinterpret_cast<const uint8_t*>(v.data()), v.size() * sizeof(T));
}

template <class T>
std::vector<T> readVector(ByteReader& r) {
  std::vector<T> v(size_t(r.varint(r.remaining() / sizeof(T), "count")));
  std::memcpy(v.data(), r.raw(v.size() * sizeof(T)), v.size() * sizeof(T));
  return v;
}

} // namespace

std::vector<uint8_t> encodeMeshPiece(const MeshPiece& p) {
  size_t size = 64 + 8 * (p.positions.size() + p.cells.offsets.size() + p.cells.connectivity.size() +
                          p.globalPointIds.size() + p.globalCellIds.size()) + p.ghostPoint.size();
  for (const DataArray& a : p.arrays) size += 32 + a.name.size() + a.bytes.size();
  ByteWriter w;
  w.bytes().reserve(size);
  writeVector(w, p.positions);
  writeVector(w, p.cells.offsets);
  writeVector(w, p.cells.connectivity);
  writeVector(w, p.globalPointIds);
  writeVector(w, p.globalCellIds);
  writeVector(w, p.ghostPoint);
  w.varint(p.arrays.size());
  for (const DataArray& a : p.arrays) {
    w.string(a.name);
    w.u8(uint8_t(a.association));
    w.u8(uint8_t(a.type));
    w.varint(uint64_t(a.components));
    w.varint(uint64_t(a.tuples));
    writeVector(w, a.bytes);
  }
  return std::move(w.bytes());
}

MeshPiece decodeMeshPiece(const uint8_t* data, size_t size) {
  ByteReader r(data, size, kWhat);
  MeshPiece p;
  p.positions = readVector<double>(r);
  p.cells.offsets = readVector<int64_t>(r);
  p.cells.connectivity = readVector<int64_t>(r);
  p.globalPointIds = readVector<int64_t>(r);
  p.globalCellIds = readVector<int64_t>(r);
  p.ghostPoint = readVector<uint8_t>(r);
  const size_t numArrays = size_t(r.varint(4096, "array count"));
  for (size_t k = 0; k < numArrays; ++k) {
    DataArray a;
    a.name = r.string();
    const uint8_t association = r.u8(), type = r.u8();
    if (association > 1 || type > uint8_t(ValueType::Float64))
      throw Error(std::string(kWhat) + ": array " + quoteName(a.name) + " of an unknown kind");
    a.association = Association(association);
    a.type = ValueType(type);
    a.components = int32_t(r.varint(1024, "array components"));
    a.tuples = int64_t(r.varint(uint64_t(INT64_MAX), "tuples"));
    a.bytes = readVector<uint8_t>(r);
    if (a.components < 1 || a.bytes.size() != size_t(a.tuples) * size_t(a.components) * size_t(valueTypeSize(a.type)))
      throw Error(std::string(kWhat) + ": array " + quoteName(a.name) + " has " + std::to_string(a.bytes.size()) +
                  " bytes for " + std::to_string(a.tuples) + " tuples");
    p.arrays.push_back(std::move(a));
  }
  if (r.remaining() != 0) throw Error(std::string(kWhat) + ": " + std::to_string(r.remaining()) + " bytes too many");
  return p;
}

} // namespace awc
