// libFuzzer target: any bytes, given to the decoder as an .awc file, end in
// frames or in an awc::Error -- never a crash, a hang, a sanitizer report or
// an unbounded allocation.
#include "awc/Decoder.h"
#include "awc/Error.h"

#include "container/Crc32.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

// Rewrites every section's CRC (and the trailer's) so that mutations reach
// the section parsers instead of stopping at the checksum.
void repairChecksums(std::vector<uint8_t>& b) {
  size_t at = 16;
  while (at + 12 <= b.size()) {
    uint64_t len = 0;
    for (int k = 0; k < 8; ++k) len |= uint64_t(b[at + 4 + size_t(k)]) << (8 * k);
    if (len > b.size() - at - 12 || b.size() - at - 12 - len < 4) break;
    const uint32_t crc = awc::crc32(b.data() + at + 12, size_t(len));
    for (int k = 0; k < 4; ++k) b[at + 12 + size_t(len) + size_t(k)] = uint8_t(crc >> (8 * k));
    at += 16 + size_t(len);
  }
  if (b.size() >= 32) {
    const uint32_t crc = awc::crc32(b.data() + b.size() - 16, 8);
    for (int k = 0; k < 4; ++k) b[b.size() - 8 + size_t(k)] = uint8_t(crc >> (8 * k));
  }
}

void decodeFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return;
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  try {
    awc::Decoder d;
    d.open(path);
    // What `awc info` reads of every segment (its static part's pieces from
    // their length prefixes) before anything is decoded.
    for (int64_t k = 0; k < d.numSegments(); ++k) (void)d.segment(k);
    const int64_t frames = std::min<int64_t>(d.numFrames(), 6);
    for (int64_t i = 0; i < frames; ++i) {
      for (const awc::Budget& b : {awc::Budget{}, awc::Budget{awc::Budget::BitsPerVertex, 1.0},
                                   awc::Budget{awc::Budget::RelativeRmse, 1e-3}}) {
        const awc::DecodedFrame fr = d.frame(i, b);
        for (double x : fr.positions)
          if (!std::isfinite(x)) __builtin_trap();  // a decoder must never output NaN
      }
    }
    (void)d.cells();
    // The arrays again, alone, with the lossy point arrays read at one bit
    // per value (truncated streams, drifting chains).
    for (size_t k = 0; k < d.fields().size(); ++k) d.setFieldBudget(k, 1.0);
    awc::DecodedFrame fr;
    for (int64_t i = frames - 1; i >= 0; --i) d.arrays(i, fr);
  } catch (const awc::Error&) {
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/awc-fuzz-" + std::to_string(::getpid()) + ".awc";
  std::vector<uint8_t> bytes(data, data + size);
  decodeFile(path, bytes);
  repairChecksums(bytes);
  decodeFile(path, bytes);
  return 0;
}
