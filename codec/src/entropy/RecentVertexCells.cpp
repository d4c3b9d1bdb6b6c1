// The cells of formats 3-8 (FORMAT.md section 4.1, "before 9.0"): each index
// as its place in the move-to-front list of recent vertices, as "the next
// vertex above every one seen", or as a delta to the previous index.  Only
// read now; format 9's coder (CellCoder.cpp) also predicts from the edges the
// earlier cells left open.
#include "entropy/CellCoder.h"

#include "awc/Error.h"
#include "entropy/CellCoding.h"
#include "memory/HugePages.h"

namespace awc {

using namespace cells;

PolygonCells decodeRecentVertexCells(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells,
                                     const std::string& what) {
  constexpr int kNew = kCache;  // the next vertex never seen
  constexpr int kExplicit = kCache + 1;
  RangeDecoder d(data, size);
  AdaptiveModel index[3] = {AdaptiveModel(kCache + 2), AdaptiveModel(kCache + 2), AdaptiveModel(kCache + 2)};
  AdaptiveModel length{34}, sizeClass{12};
  BinaryModel sameSize;
  RecentVertices recent;
  PolygonCells out;
  int64_t maxSeen = -1, prevSize = 3, prev = 0;
  auto corrupt = [&](const char* why) { return Error(what + ": cells " + why); };
  const int64_t most = mostIndices(size);
  reserveCells(out, numCells, most);
  for (int64_t c = 0; c < numCells; ++c) {
    const int64_t cellSize = decodeCellSize(d, sameSize, sizeClass, prevSize, out, most, what);
    for (int64_t k = 0; k < cellSize; ++k) {
      int s = 0;
      if (!d.decode(index[std::min<int64_t>(k, 2)], s)) throw corrupt("truncated");
      int64_t x;
      if (s == kNew) x = maxSeen + 1;
      else if (s == kExplicit) {
        uint64_t v = 0;
        if (!getValue(d, length, v)) throw corrupt("truncated");
        x = prev + unzigzag(v);
      } else {
        if (s >= recent.count) throw corrupt("refer to an unknown recent vertex");
        x = recent.v[s];
      }
      if (x < 0 || x >= numPoints)
        throw Error(what + ": cells refer to vertex " + std::to_string(x) + " of " + std::to_string(numPoints));
      out.connectivity.push_back(x);
      prev = x;
      maxSeen = std::max(maxSeen, x);
      recent.touch(x, s < kCache ? s : recent.find(x));
    }
    out.offsets.push_back(int64_t(out.connectivity.size()));
  }
  return out;
}

} // namespace awc
