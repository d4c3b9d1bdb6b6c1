#include "container/ArrayBytes.h"

#include "awc/Error.h"

#include <limits>

namespace awc {

void encodeArrayShape(ByteWriter& w, const DataArray& a, int64_t tuples) {
  w.string(a.name);
  w.u8(uint8_t(a.association));
  w.u8(uint8_t(a.type));
  w.varint(uint64_t(a.components));
  w.varint(uint64_t(tuples));
}

void encodeDataArray(ByteWriter& w, const DataArray& a) {
  encodeArrayShape(w, a, a.tuples);
  writeRawVector(w, a.bytes);
}

DataArray decodeDataArray(ByteReader& r) {
  DataArray a;
  a.name = r.string();
  const uint8_t association = r.u8(), type = r.u8();
  if (association > 1 || type > uint8_t(ValueType::Float64))
    throw Error(r.what() + ": array " + quoteName(a.name) + " of an unknown kind");
  a.association = Association(association);
  a.type = ValueType(type);
  a.components = int32_t(r.varint(1024, "array components"));
  a.tuples = int64_t(r.varint(uint64_t(std::numeric_limits<int64_t>::max()), "tuples"));
  a.bytes = readRawVector<uint8_t>(r, "array bytes");
  if (a.components < 1 || a.bytes.size() / size_t(a.components) / size_t(valueTypeSize(a.type)) != size_t(a.tuples) ||
      a.bytes.size() % (size_t(a.components) * size_t(valueTypeSize(a.type))) != 0)
    throw Error(r.what() + ": array " + quoteName(a.name) + " has " + std::to_string(a.bytes.size()) + " bytes for " +
                std::to_string(a.tuples) + " tuples");
  return a;
}

} // namespace awc
