// What both cell coders share (CellCoder.cpp, format 9; RecentVertexCells.cpp,
// formats 3-8): the move-to-front list of recent vertices and the bound on
// what a stream can hold (explicit values: LengthCodedValue.h).
#pragma once

#include "awc/Error.h"
#include "awc/TriangleMesh.h"
#include "container/FormatConstants.h"
#include "entropy/LengthCodedValue.h"
#include "entropy/RangeCoder.h"
#include "memory/HugePages.h"

#include <algorithm>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <string>

namespace awc::cells {

constexpr int kCache = format::kCellCache;
constexpr int64_t kMaxCellSize = format::kMaxCellSize;

inline uint64_t zigzag(int64_t d) { return (uint64_t(d) << 1) ^ uint64_t(d >> 63); }
inline int64_t unzigzag(uint64_t u) { return int64_t(u >> 1) ^ -int64_t(u & 1); }

// An index costs far more than 1/64 bit in any real mesh: bounds what corrupt
// data can make a decoder allocate.
inline int64_t mostIndices(size_t streamBytes) {
  return int64_t(std::min<uint64_t>(uint64_t(streamBytes) * 8 * 64 + 4096, uint64_t(INT64_MAX / 4)));
}

// Move-to-front list of recent vertices.  Both coders bound vertex ids
// below 2^31 - 1 before they reach it, so 32-bit entries hold them.
struct RecentVertices {
  int32_t v[kCache] = {};
  int count = 0;
  // All kCache entries compared at once, without an early exit: where x
  // sits is unpredictable, and the early exit's loop ran at 0.18 or 0.42 s
  // for a million-vertex file's cells depending on how a build happened to
  // lay it out.
  int find(int64_t x) const {
    static_assert(kCache <= 32, "one bit per entry");
    const int32_t y = int32_t(x);
    uint32_t hits = 0;
#if defined(__SSE2__)
    static_assert(kCache % 16 == 0, "16 entries a step");
    const __m128i key = _mm_set1_epi32(y);
    auto eq = [&](int i) { return _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(v + i)), key); };
    for (int i = 0; i < kCache; i += 16) {
      const __m128i lo = _mm_packs_epi32(eq(i), eq(i + 4)), hi = _mm_packs_epi32(eq(i + 8), eq(i + 12));
      hits |= uint32_t(_mm_movemask_epi8(_mm_packs_epi16(lo, hi))) << i;
    }
#else
    for (int i = 0; i < kCache; ++i) hits |= uint32_t(v[i] == y) << i;
#endif
    hits &= count == 32 ? ~0u : (1u << count) - 1;
    return hits ? __builtin_ctz(hits) : -1;
  }
  void touch(int64_t x, int at) {
    if (at < 0) {
      at = std::min(count, kCache - 1);
      if (count < kCache) ++count;
    }
    for (int i = at; i > 0; --i) v[i] = v[i - 1];
    v[0] = int32_t(x);
  }
};


// A cell's size, as both decoders read it: a bit "differs from the previous
// cell's", then its value from sizeClass (3 .. kMaxCellSize).  The size once
// the cell fits what the data can hold (`most` indices in all), or throws
// awc::Error what + ": cells ...".
inline int64_t decodeCellSize(RangeDecoder& d, BinaryModel& sameSize, AdaptiveModel& sizeClass, int64_t& prevSize,
                              const PolygonCells& out, int64_t most, const std::string& what) {
  int changed = 0;
  if (!d.decodeBit(sameSize, changed)) throw Error(what + ": cells truncated");
  if (changed) {
    uint64_t v = 0;
    if (!getValue(d, sizeClass, v)) throw Error(what + ": cells truncated");
    if (v < 3 || v > uint64_t(kMaxCellSize)) throw Error(what + ": cells have an impossible cell size");
    prevSize = int64_t(v);
  }
  if (int64_t(out.connectivity.size()) + prevSize > most) throw Error(what + ": cells are larger than their data");
  return prevSize;
}

// Room for numCells triangles, within what the data can hold (`most`
// indices): no growing copies of a million-cell mesh's arrays, and no more
// than the data allows whatever count a file claims.
inline void reserveCells(PolygonCells& out, int64_t numCells, int64_t most) {
  const int64_t room = std::clamp<int64_t>(numCells, 0, most);
  reserveLarge(out.offsets, size_t(room) + 1);
  reserveLarge(out.connectivity, size_t(std::min(3 * room, most)));
}

} // namespace awc::cells
