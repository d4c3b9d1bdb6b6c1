#include "StaticCodec.h"

#include "ByteStream.h"
#include "CellCoder.h"
#include "Zstd.h"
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

PolygonCells readCells(ByteReader& r, int64_t numPoints, int64_t numCells) {
  const size_t n = size_t(r.varint(r.remaining(), "cells size"));
  return decodeCells(r.raw(n), n, numPoints, numCells, r.what());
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
  const int64_t expect = a.association == Association::Point ? numPoints : numCells;
  if (a.name.empty()) throw Error(where + ": an array has no name");
  if (a.components < 1 || a.components > 1024)
    throw Error(where + ": array '" + a.name + "' has " + std::to_string(a.components) + " components");
  if (a.tuples != expect)
    throw Error(where + ": array '" + a.name + "' has " + std::to_string(a.tuples) + " tuples, expected " +
                std::to_string(expect));
  if (int64_t(a.bytes.size()) != a.tuples * a.components * valueTypeSize(a.type))
    throw Error(where + ": array '" + a.name + "' byte size does not match its shape");
}

void writeArrays(ByteWriter& w, const std::vector<DataArray>& arrays) {
  w.varint(arrays.size());
  for (const DataArray& a : arrays) {
    w.string(a.name);
    w.u8(uint8_t(a.association));
    w.u8(uint8_t(a.type));
    w.varint(uint64_t(a.components));
    w.varint(uint64_t(a.tuples));
    // Byte shuffle: byte k of every value together, so exponents and high
    // bytes of floats line up for zstd.
    const size_t size = size_t(valueTypeSize(a.type)), count = a.bytes.size() / size;
    std::vector<uint8_t> shuffled(a.bytes.size());
    for (size_t i = 0; i < count; ++i)
      for (size_t k = 0; k < size; ++k) shuffled[k * count + i] = a.bytes[i * size + k];
    const auto z = zstdPack(shuffled, 3);
    w.varint(z.size());
    w.raw(z.data(), z.size());
  }
}

std::vector<DataArray> readArrays(ByteReader& r, int64_t numPoints, int64_t numCells) {
  const size_t n = size_t(r.varint(1 << 16, "array count"));
  std::vector<DataArray> arrays;
  for (size_t k = 0; k < n; ++k) {
    DataArray a;
    a.name = r.string();
    const uint8_t assoc = r.u8(), type = r.u8();
    if (assoc > 1 || type > uint8_t(ValueType::Float64)) throw Error(r.what() + ": array with unknown type");
    a.association = Association(assoc);
    a.type = ValueType(type);
    a.components = int32_t(r.varint(1024, "array components"));
    const int64_t limit = a.association == Association::Point ? numPoints : numCells;
    a.tuples = int64_t(r.varint(uint64_t(limit), "array tuples"));
    const size_t bytes = size_t(a.tuples) * size_t(a.components) * size_t(valueTypeSize(a.type));
    const size_t zn = size_t(r.varint(r.remaining(), "array size"));
    const auto shuffled = zstdUnpack(r.raw(zn), zn, bytes, r.what() + ": array '" + a.name + "'");
    if (shuffled.size() != bytes) throw Error(r.what() + ": array '" + a.name + "' has the wrong size");
    const size_t size = size_t(valueTypeSize(a.type)), count = bytes / size;
    a.bytes.resize(bytes);
    for (size_t i = 0; i < count; ++i)
      for (size_t kk = 0; kk < size; ++kk) a.bytes[i * size + kk] = shuffled[kk * count + i];
    validateArray(a, numPoints, numCells, r.what());
    arrays.push_back(std::move(a));
  }
  return arrays;
}

} // namespace awc
