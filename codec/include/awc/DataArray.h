// DataArray: a point or cell data array as the codec carries it -- raw
// little-endian values with a VTK-like type, kept losslessly (byte-shuffled
// zstd in the file).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace awc {

enum class ValueType : uint8_t { Int8 = 0, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
enum class Association : uint8_t { Point = 0, Cell = 1 };

int valueTypeSize(ValueType t);

struct DataArray {
  std::string name;
  Association association = Association::Point;
  ValueType type = ValueType::Float32;
  int32_t components = 1;
  int64_t tuples = 0;
  std::vector<uint8_t> bytes;  // tuples * components * valueTypeSize(type)
  bool operator==(const DataArray& o) const {
    return name == o.name && association == o.association && type == o.type && components == o.components &&
           tuples == o.tuples && bytes == o.bytes;
  }
};

} // namespace awc
