#include "entropy/CellCoder.h"
#include "container/FormatConstants.h"

#include "awc/Error.h"
#include "entropy/RangeCoder.h"
#include "memory/HugePages.h"

#include <algorithm>

namespace awc {
namespace {

constexpr int kCache = format::kCellCache;
constexpr int kNew = kCache;         // the next vertex never seen
constexpr int kExplicit = kCache + 1;
constexpr int64_t kMaxCellSize = format::kMaxCellSize;

int bitLength(uint64_t x) { return x ? 64 - __builtin_clzll(x) : 0; }

// Move-to-front list of recent vertices.
struct RecentVertices {
  int64_t v[kCache];
  int count = 0;
  int find(int64_t x) const {
    for (int i = 0; i < count; ++i)
      if (v[i] == x) return i;
    return -1;
  }
  void touch(int64_t x, int at) {
    if (at < 0) {
      at = std::min(count, kCache - 1);
      if (count < kCache) ++count;
    }
    for (int i = at; i > 0; --i) v[i] = v[i - 1];
    v[0] = x;
  }
};

struct Models {
  AdaptiveModel index[3] = {AdaptiveModel(kCache + 2), AdaptiveModel(kCache + 2), AdaptiveModel(kCache + 2)};
  AdaptiveModel length{34};
  AdaptiveModel sizeClass{12};
  BinaryModel sameSize;
};

// Explicit non-negative value: bit length, then the bits below the top one.
void putValue(RangeEncoder& e, AdaptiveModel& m, uint64_t x) {
  const int len = bitLength(x);
  e.encode(m, len);
  for (int done = len - 1; done > 0;) {
    const int chunk = std::min(done, 24);
    e.encodeBypass(uint32_t((x >> (done - chunk)) & ((1u << chunk) - 1)), chunk);
    done -= chunk;
  }
}

bool getValue(RangeDecoder& d, AdaptiveModel& m, uint64_t& x) {
  int len = 0;
  if (!d.decode(m, len)) return false;
  x = len ? 1 : 0;
  for (int done = len - 1; done > 0;) {
    const int chunk = std::min(done, 24);
    uint32_t bits = 0;
    if (!d.decodeBypass(chunk, bits)) return false;
    x = (x << chunk) | bits;
    done -= chunk;
  }
  return true;
}

} // namespace

std::vector<uint8_t> encodeCells(const PolygonCells& cells) {
  RangeEncoder e;
  Models m;
  RecentVertices recent;
  int64_t maxSeen = -1, prevSize = 3, prev = 0;
  for (int64_t c = 0; c < cells.numCells(); ++c) {
    const int64_t b = cells.offsets[size_t(c)], size = cells.offsets[size_t(c) + 1] - b;
    e.encodeBit(m.sameSize, size != prevSize);
    if (size != prevSize) putValue(e, m.sizeClass, uint64_t(size));
    prevSize = size;
    for (int64_t k = 0; k < size; ++k) {
      const int64_t x = cells.connectivity[size_t(b + k)];
      AdaptiveModel& im = m.index[std::min<int64_t>(k, 2)];
      const int at = recent.find(x);
      if (x == maxSeen + 1) e.encode(im, kNew);
      else if (at >= 0) e.encode(im, at);
      else {
        // Explicit: zig-zag delta to the previous index (meshes often list
        // cells in vertex order, so the delta is small).
        e.encode(im, kExplicit);
        const int64_t delta = x - prev;
        putValue(e, m.length, (uint64_t(delta) << 1) ^ uint64_t(delta >> 63));
      }
      prev = x;
      maxSeen = std::max(maxSeen, x);
      recent.touch(x, at);
    }
  }
  e.finish();
  return e.bytes();
}

PolygonCells decodeCells(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells,
                         const std::string& what) {
  RangeDecoder d(data, size);
  Models m;
  RecentVertices recent;
  PolygonCells cells;
  int64_t maxSeen = -1, prevSize = 3, prev = 0;
  auto corrupt = [&](const char* why) { return Error(what + ": cells " + why); };
  // Room for triangles, within what the data can hold (see below): no
  // growing copies of a million-cell mesh's arrays.
  const int64_t most = int64_t(std::min<uint64_t>(uint64_t(size) * 8 * 64 + 4096, uint64_t(INT64_MAX / 4)));
  const int64_t room = std::clamp<int64_t>(numCells, 0, most);
  reserveLarge(cells.offsets, size_t(room) + 1);
  reserveLarge(cells.connectivity, size_t(std::min(3 * room, most)));
  for (int64_t c = 0; c < numCells; ++c) {
    int changed = 0;
    if (!d.decodeBit(m.sameSize, changed)) throw corrupt("truncated");
    int64_t cellSize = prevSize;
    if (changed) {
      uint64_t v = 0;
      if (!getValue(d, m.sizeClass, v)) throw corrupt("truncated");
      if (v < 3 || v > uint64_t(kMaxCellSize)) throw corrupt("have an impossible cell size");
      cellSize = int64_t(v);
    }
    prevSize = cellSize;
    // An index costs far more than 1/64 bit in any real mesh: bounds what
    // corrupt data can make the decoder allocate.
    if (int64_t(cells.connectivity.size()) + cellSize > int64_t(size) * 8 * 64 + 4096)
      throw corrupt("are larger than their data");
    for (int64_t k = 0; k < cellSize; ++k) {
      int s = 0;
      if (!d.decode(m.index[std::min<int64_t>(k, 2)], s)) throw corrupt("truncated");
      int64_t x;
      if (s == kNew) x = maxSeen + 1;
      else if (s == kExplicit) {
        uint64_t v = 0;
        if (!getValue(d, m.length, v)) throw corrupt("truncated");
        x = prev + (int64_t(v >> 1) ^ -int64_t(v & 1));
      } else {
        if (s >= recent.count) throw corrupt("refer to an unknown recent vertex");
        x = recent.v[s];
      }
      if (x < 0 || x >= numPoints)
        throw Error(what + ": cells refer to vertex " + std::to_string(x) + " of " + std::to_string(numPoints));
      cells.connectivity.push_back(x);
      prev = x;
      maxSeen = std::max(maxSeen, x);
      recent.touch(x, s < kCache ? s : recent.find(x));
    }
    cells.offsets.push_back(int64_t(cells.connectivity.size()));
  }
  return cells;
}

} // namespace awc
