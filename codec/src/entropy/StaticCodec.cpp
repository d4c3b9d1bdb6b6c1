#include "entropy/StaticCodec.h"

#include "container/ByteStream.h"
#include "entropy/CellCoder.h"
#include "entropy/Zstd.h"
#include "awc/Error.h"

namespace awc {

int valueTypeSize(ValueType t) {
  switch (t) {
  case ValueType::Int8:
  case ValueType::UInt8: return 1;
  case ValueType::Int16:
  case ValueType::UInt16: return 2;
  case ValueType::Int32:
  case ValueType::UInt32:
  case ValueType::Float32: return 4;
  case ValueType::Int64:
  case ValueType::UInt64:
  case ValueType::Float64: return 8;
  }
  return 0;
}

void writeCells(ByteWriter& w, const PolygonCells& cells) {
  const auto bytes = encodeCells(cells);
  w.varint(bytes.size());
  w.raw(bytes.data(), bytes.size());
}

PolygonCells readCells(ByteReader& r, int64_t numPoints, int64_t numCells, uint16_t major) {
  const size_t n = size_t(r.varint(r.remaining(), "cells size"));
  const uint8_t* data = r.raw(n);
  return major >= 9 ? decodeCells(data, n, numPoints, numCells, r.what())
                    : decodeRecentVertexCells(data, n, numPoints, numCells, r.what());
}

void writeBits(ByteWriter& w, const std::vector<uint8_t>& bits) {
  std::vector<uint8_t> packed((bits.size() + 7) / 8, 0);
  for (size_t i = 0; i < bits.size(); ++i)
    if (bits[i]) packed[i / 8] |= uint8_t(1u << (i % 8));
  w.varint(bits.size());
  const auto z = zstdPack(packed);
  w.varint(z.size());
  w.raw(z.data(), z.size());
}

std::vector<uint8_t> readBits(ByteReader& r, size_t maxCount) {
  const size_t count = size_t(r.varint(maxCount, "bit count"));
  const size_t n = size_t(r.varint(r.remaining(), "bits size"));
  const auto packed = zstdUnpack(r.raw(n), n, (count + 7) / 8, r.what() + ": bits");
  if (packed.size() != (count + 7) / 8) throw Error(r.what() + ": bit array size mismatch");
  std::vector<uint8_t> bits(count);
  for (size_t i = 0; i < count; ++i) bits[i] = (packed[i / 8] >> (i % 8)) & 1u;
  return bits;
}

void validateArray(const DataArray& a, int64_t numPoints, int64_t numCells, const std::string& where) {
  if (uint8_t(a.association) > uint8_t(Association::Cell) || uint8_t(a.type) > uint8_t(ValueType::Float64))
    throw Error(where + ": array " + quoteName(a.name) + " has an unknown association or value type");
  const int64_t expect = a.association == Association::Point ? numPoints : numCells;
  if (a.name.empty()) throw Error(where + ": an array has no name");
  if (a.components < 1 || a.components > 1024)
    throw Error(where + ": array " + quoteName(a.name) + " has " + std::to_string(a.components) + " components");
  if (a.tuples != expect)
    throw Error(where + ": array " + quoteName(a.name) + " has " + std::to_string(a.tuples) + " tuples, expected " +
                std::to_string(expect));
  if (int64_t(a.bytes.size()) != a.tuples * a.components * valueTypeSize(a.type))
    throw Error(where + ": array " + quoteName(a.name) + " byte size does not match its shape");
}

std::vector<uint8_t> shuffleZstd(const std::vector<uint8_t>& values, size_t size) {
  const size_t count = values.size() / size;
  std::vector<uint8_t> shuffled(values.size());
  for (size_t i = 0; i < count; ++i)
    for (size_t k = 0; k < size; ++k) shuffled[k * count + i] = values[i * size + k];
  return zstdPack(shuffled, 3);
}

std::vector<uint8_t> unshuffleZstd(const uint8_t* data, size_t n, size_t bytes, size_t size, const std::string& what) {
  const auto shuffled = zstdUnpack(data, n, bytes, what);
  if (shuffled.size() != bytes) throw Error(what + ": lossless values have the wrong size (file corrupted)");
  const size_t count = bytes / size;
  std::vector<uint8_t> values(bytes);
  for (size_t i = 0; i < count; ++i)
    for (size_t k = 0; k < size; ++k) values[i * size + k] = shuffled[k * count + i];
  return values;
}

} // namespace awc
