// zstd helpers for the lossless parts of the file; decompression is bounded
// by a caller-given limit so a corrupted size cannot allocate without bound.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace awc {

std::vector<uint8_t> zstdCompress(const uint8_t* data, size_t size, int level = 19);
// Input: a varint raw size followed by a zstd frame (what zstdPack writes).
std::vector<uint8_t> zstdPack(const std::vector<uint8_t>& raw, int level = 19);
std::vector<uint8_t> zstdUnpack(const uint8_t* data, size_t size, size_t maxRawSize, const std::string& what);

} // namespace awc
