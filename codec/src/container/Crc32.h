// CRC-32 (IEEE, reflected) of the file's sections: cheap enough to check on
// every read, strong enough to tell a corrupted section from a good one.
#pragma once

#include <cstddef>
#include <cstdint>

namespace awc {

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);
// The CRC of A followed by B from crc32(A), crc32(B) and B's length (as
// zlib's crc32_combine): a reader that checked the parts of a frame it
// needed can tie the frame's section CRC to the index without reading the
// parts it skipped.
uint32_t crc32Combine(uint32_t crcA, uint32_t crcB, uint64_t lengthB);

} // namespace awc
