// CRC-32 (IEEE, reflected) of the file's sections: cheap enough to check on
// every read, strong enough to tell a corrupted section from a good one.
#pragma once

#include <cstddef>
#include <cstdint>

namespace awc {

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

} // namespace awc
