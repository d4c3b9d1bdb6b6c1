#include "entropy/Zstd.h"

#include "container/ByteStream.h"
#include "awc/Error.h"

#include <zstd.h>

namespace awc {

std::vector<uint8_t> zstdCompress(const uint8_t* data, size_t size, int level) {
  std::vector<uint8_t> out(ZSTD_compressBound(size));
  const size_t n = ZSTD_compress(out.data(), out.size(), data, size, level);
  if (ZSTD_isError(n)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::vector<uint8_t> zstdPack(const std::vector<uint8_t>& raw, int level) {
  ByteWriter w;
  w.varint(raw.size());
  const auto z = zstdCompress(raw.data(), raw.size(), level);
  w.raw(z.data(), z.size());
  return std::move(w.bytes());
}

std::vector<uint8_t> zstdUnpack(const uint8_t* data, size_t size, size_t maxRawSize, const std::string& what) {
  ByteReader r(data, size, what);
  const size_t rawSize = size_t(r.varint(maxRawSize, "decoded size"));
  const size_t used = size - r.remaining();
  std::vector<uint8_t> raw(rawSize);
  if (rawSize == 0) return raw;
  const size_t n = ZSTD_decompress(raw.data(), raw.size(), data + used, size - used);
  if (ZSTD_isError(n) || n != rawSize) throw Error(what + ": corrupted compressed data");
  return raw;
}

} // namespace awc
