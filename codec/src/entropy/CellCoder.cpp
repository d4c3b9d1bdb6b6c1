#include "entropy/CellCoder.h"

#include "awc/Error.h"
#include "entropy/CellCoding.h"
#include "memory/HugePages.h"

#include <cstdlib>

namespace awc {
namespace {

using namespace cells;

// Symbols of an index (FORMAT.md section 4.1): a candidate the open edges
// offer, a recent vertex, the lowest vertex not used yet, the previous index
// plus one, or an explicit delta.
constexpr int kCandidates = format::kCellCandidates;
constexpr int kRecent = kCandidates;            // .. kRecent + kCache - 1
constexpr int kLowest = kCandidates + kCache;   // the lowest vertex no cell used yet
constexpr int kExplicit = kLowest + 1;
constexpr int kNext = kLowest + 2;              // the previous index + 1
constexpr int kSymbols = kLowest + 3;
// Open half-edges remembered per vertex and direction, most recent first.
constexpr int kSlots = format::kCellOpenEdges;

// A zero-filled table from calloc: the kernel's zero pages, committed only
// where written.  The per-point tables are sized by the point count a file
// claims before any cell is decoded; so a forged count costs what the cells
// actually touch, as the cells themselves do, and one no memory can hold is
// refused instead of faulted in.
template <class T>
class ZeroedTable {
public:
  ZeroedTable(size_t n, bool hugePages, const std::string& what)
      : p_(n ? static_cast<T*>(std::calloc(n, sizeof(T))) : nullptr) {
    if (n && !p_) throw Error(what + ": cells: no memory for the tables of their points (file corrupted?)");
    if (hugePages) adviseHugePages(p_, n * sizeof(T));
  }
  ~ZeroedTable() { std::free(p_); }
  ZeroedTable(const ZeroedTable&) = delete;
  ZeroedTable& operator=(const ZeroedTable&) = delete;
  T* data() { return p_; }
  const T* data() const { return p_; }

private:
  T* p_;
};

// The half-edges of the cells so far that no later cell has matched yet (in
// a consistently oriented manifold, the edge a neighbour across it will use
// reversed).  Per vertex, the kSlots most recent sources of open half-edges
// into it and targets of those out of it, as vertex + 1 (0: empty); older
// ones drop out, the same way on both sides.
class OpenEdges {
public:
  OpenEdges(int64_t numPoints, bool hugePages, const std::string& what)
      : in_(size_t(kSlots) * size_t(numPoints), hugePages, what),
        out_(size_t(kSlots) * size_t(numPoints), hugePages, what) {}
  const uint32_t* into(int64_t v) const { return in_.data() + size_t(kSlots) * size_t(v); }
  const uint32_t* outOf(int64_t v) const { return out_.data() + size_t(kSlots) * size_t(v); }

  // Each edge u -> w of the cell closes the open w -> u, or opens u -> w.
  void add(const int64_t* cell, int64_t n) {
    for (int64_t k = 0; k < n; ++k) {
      const int64_t u = cell[k], w = cell[k + 1 < n ? k + 1 : 0];
      if (remove(slots(in_, u), uint32_t(w + 1))) {
        remove(slots(out_, w), uint32_t(u + 1));
      } else {
        push(slots(in_, w), uint32_t(u + 1));
        push(slots(out_, u), uint32_t(w + 1));
      }
    }
  }

private:
  static uint32_t* slots(ZeroedTable<uint32_t>& t, int64_t v) { return t.data() + size_t(kSlots) * size_t(v); }
  static void push(uint32_t* s, uint32_t x) {
    int at = kSlots - 1;
    for (int i = 0; i < kSlots; ++i)
      if (s[i] == x) {
        at = i;
        break;
      }
    for (int i = at; i > 0; --i) s[i] = s[i - 1];
    s[0] = x;
  }
  static bool remove(uint32_t* s, uint32_t x) {
    for (int i = 0; i < kSlots; ++i)
      if (s[i] == x) {
        for (int j = i; j + 1 < kSlots; ++j) s[j] = s[j + 1];
        s[kSlots - 1] = 0;
        return true;
      }
    return false;
  }
  ZeroedTable<uint32_t> in_, out_;
};

// The vertices the open edges offer for index k of a cell of n vertices:
// those with an open edge into the previous index (the cell would close
// it); for the last index, first those that also close the edge back to
// the first vertex, then the rest of both sets.
int candidates(const OpenEdges& open, const int64_t* cell, int64_t k, int64_t n, int32_t (&c)[kCandidates]) {
  if (k == 0) return 0;
  const uint32_t* into = open.into(cell[k - 1]);  // vertex + 1, 0: empty
  int count = 0;
  auto add = [&](uint32_t slot) {
    if (slot == 0 || count == kCandidates) return;
    const int32_t y = int32_t(slot - 1);
    for (int i = 0; i < count; ++i)
      if (c[i] == y) return;
    c[count++] = y;
  };
  if (k + 1 < n) {
    for (int i = 0; i < kSlots; ++i) add(into[i]);
    return count;
  }
  const uint32_t* back = open.outOf(cell[0]);
  auto closesBack = [&](uint32_t slot) {
    for (int i = 0; i < kSlots; ++i)
      if (back[i] == slot) return true;
    return false;
  };
  for (int i = 0; i < kSlots; ++i)
    if (into[i] != 0 && closesBack(into[i])) add(into[i]);
  for (int i = 0; i < kSlots; ++i) add(into[i]);
  for (int i = 0; i < kSlots; ++i) add(back[i]);
  return count;
}

struct Models {
  // [min(k, 2)][min(candidates, 2)]
  AdaptiveModel index[3][3] = {{AdaptiveModel(kSymbols), AdaptiveModel(kSymbols), AdaptiveModel(kSymbols)},
                               {AdaptiveModel(kSymbols), AdaptiveModel(kSymbols), AdaptiveModel(kSymbols)},
                               {AdaptiveModel(kSymbols), AdaptiveModel(kSymbols), AdaptiveModel(kSymbols)}};
  AdaptiveModel length[3] = {AdaptiveModel(34), AdaptiveModel(34), AdaptiveModel(34)};
  AdaptiveModel sizeClass{12};
  BinaryModel sameSize;
};

// What the coder tracks besides the open edges, the same on both sides.
struct State {
  RecentVertices recent;
  ZeroedTable<uint8_t> used;  // per vertex: in a cell already
  int64_t numPoints;
  int64_t lowest = 0;         // the lowest vertex not used yet
  int64_t prev = 0;           // the previous index
  int64_t firstOfPrevious = 0;  // the previous cell's first index
  State(int64_t n, bool hugePages, const std::string& what) : used(size_t(n), hugePages, what), numPoints(n) {}
  void take(int64_t x, int recentAt) {
    prev = x;
    used.data()[x] = 1;
    while (lowest < numPoints && used.data()[lowest]) ++lowest;
    recent.touch(x, recentAt);
  }
};

} // namespace

std::vector<uint8_t> encodeCells(const PolygonCells& cells) {
  int64_t numPoints = 0;
  for (int64_t x : cells.connectivity) {
    if (x < 0 || x >= (int64_t(1) << 31) - 1) throw Error("cells: vertex index " + std::to_string(x) + " out of range");
    numPoints = std::max(numPoints, x + 1);
  }
  RangeEncoder e;
  Models m;
  OpenEdges open(numPoints, true, "encoder");
  State st(numPoints, true, "encoder");
  int64_t prevSize = 3;
  for (int64_t c = 0; c < cells.numCells(); ++c) {
    const int64_t b = cells.offsets[size_t(c)], size = cells.offsets[size_t(c) + 1] - b;
    const int64_t* cell = &cells.connectivity[size_t(b)];
    e.encodeBit(m.sameSize, size != prevSize);
    if (size != prevSize) putValue(e, m.sizeClass, uint64_t(size));
    prevSize = size;
    for (int64_t k = 0; k < size; ++k) {
      const int64_t x = cell[k];
      int32_t cand[kCandidates];
      const int n = candidates(open, cell, k, size, cand);
      AdaptiveModel& im = m.index[std::min<int64_t>(k, 2)][std::min(n, 2)];
      int symbol = -1;
      for (int i = 0; i < n && symbol < 0; ++i)
        if (cand[i] == x) symbol = i;
      const int at = st.recent.find(x);
      if (symbol >= 0) e.encode(im, symbol);
      else if (x == st.lowest) e.encode(im, kLowest);
      else if (at >= 0) e.encode(im, kRecent + at);
      else if (x == st.prev + 1) e.encode(im, kNext);
      else {
        e.encode(im, kExplicit);
        putValue(e, m.length[std::min<int64_t>(k, 2)], zigzag(x - (k == 0 ? st.firstOfPrevious : st.prev)));
      }
      st.take(x, at);
    }
    open.add(cell, size);
    if (size > 0) st.firstOfPrevious = cell[0];
  }
  e.finish();
  return e.bytes();
}

PolygonCells decodeCells(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells,
                         const std::string& what) {
  auto corrupt = [&](const std::string& why) { return Error(what + ": cells " + why); };
  const int64_t most = mostIndices(size);
  // Every point is in a cell (within maxPointsFor), so the data bounds the
  // point count too, before the per-point tables are allocated.
  if (numPoints < 0 || numPoints > maxPointsFor(most) || numPoints >= (int64_t(1) << 31) - 1)
    throw corrupt("cannot use " + std::to_string(numPoints) + " points (file corrupted)");
  // Huge pages only for a point count real cells of this size have (a few
  // bits a point; 64 points a byte is far beyond any surface): advice
  // commits 2 MiB wherever a forged file touches.
  const bool plausible = numPoints <= 64 * int64_t(size) + (int64_t(1) << 20);
  RangeDecoder d(data, size);
  Models m;
  OpenEdges open(numPoints, plausible, what);
  State st(numPoints, plausible, what);
  PolygonCells out;
  reserveCells(out, numCells, most);
  int64_t prevSize = 3;
  for (int64_t c = 0; c < numCells; ++c) {
    const int64_t cellSize = decodeCellSize(d, m.sameSize, m.sizeClass, prevSize, out, most, what);
    const size_t b = out.connectivity.size();
    out.connectivity.resize(b + size_t(cellSize));
    int64_t* cell = &out.connectivity[b];
    for (int64_t k = 0; k < cellSize; ++k) {
      int32_t cand[kCandidates];
      const int n = candidates(open, cell, k, cellSize, cand);
      int s = 0;
      if (!d.decode(m.index[std::min<int64_t>(k, 2)][std::min(n, 2)], s)) throw corrupt("truncated");
      int64_t x;
      int at = -1;
      if (s < kCandidates) {
        if (s >= n) throw corrupt("refer to an edge that is not open");
        x = cand[s];
      } else if (s < kLowest) {
        at = s - kRecent;
        if (at >= st.recent.count) throw corrupt("refer to an unknown recent vertex");
        x = st.recent.v[at];
      } else if (s == kLowest) {
        x = st.lowest;
      } else if (s == kNext) {
        x = st.prev + 1;
      } else {
        uint64_t v = 0;
        if (!getValue(d, m.length[std::min<int64_t>(k, 2)], v)) throw corrupt("truncated");
        x = (k == 0 ? st.firstOfPrevious : st.prev) + unzigzag(v);
      }
      if (x < 0 || x >= numPoints)
        throw Error(what + ": cells refer to vertex " + std::to_string(x) + " of " + std::to_string(numPoints));
      if (at < 0) at = st.recent.find(x);
      cell[k] = x;
      st.take(x, at);
    }
    open.add(cell, cellSize);
    st.firstOfPrevious = cell[0];
    out.offsets.push_back(int64_t(out.connectivity.size()));
  }
  return out;
}

} // namespace awc
