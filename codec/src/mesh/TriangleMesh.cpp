// Triangulation of the user's cells and the checks that make the result a mesh
// the hierarchy can simplify: manifold edges, consistent orientation.
#include "awc/TriangleMesh.h"

#include "awc/Error.h"
#include "mesh/Vec3.h"

#include "memory/HugePages.h"
#include "parallel/WorkPool.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>

namespace awc {
namespace {

uint64_t edgeKey(int32_t a, int32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

double dist2(const double* p, int64_t a, int64_t b) {
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = p[3 * a + k] - p[3 * b + k];
    s += d * d;
  }
  return s;
}

// An undirected edge occurrence: triangle t uses edge (a, b) in direction a->b.
struct EdgeUse {
  uint64_t key;
  int32_t triangle;
  int8_t slot;  // edge slot in the triangle: (slot, slot+1)
};

// The n items item(0..n-1) in one stable order by (bucket, less), in
// linear time where buckets are small: a counting sort by bucketOf (stable,
// so each bucket keeps the items' order), then each bucket by less.  Used
// for sorts keyed by a vertex, where a global sort of millions was slow.
template <class Item, class Make, class BucketOf, class Less>
std::vector<Item> bucketSorted(size_t n, size_t numBuckets, Make item, BucketOf bucketOf, Less less) {
  std::vector<int64_t> start;
  assignLarge(start, numBuckets + 1, int64_t(0));
  for (size_t i = 0; i < n; ++i) ++start[size_t(bucketOf(item(i))) + 1];
  for (size_t b = 0; b < numBuckets; ++b) start[b + 1] += start[b];
  std::vector<int64_t> fill;
  reserveLarge(fill, numBuckets);
  fill.assign(start.begin(), start.end() - 1);
  std::vector<Item> out;
  resizeLarge(out, n);
  for (size_t i = 0; i < n; ++i) {
    const Item x = item(i);
    out[size_t(fill[size_t(bucketOf(x))]++)] = x;
  }
  for (size_t b = 0; b < numBuckets; ++b)
    std::stable_sort(out.begin() + start[b], out.begin() + start[b + 1], less);
  return out;
}

} // namespace

int64_t countUsedVertices(const PolygonCells& cells) {
  const std::vector<int64_t>& c = cells.connectivity;
  int64_t lo = 0, hi = -1;
  for (int64_t x : c) lo = std::min(lo, x), hi = std::max(hi, x);
  // Ids in [0, 64 n): a bitmap of at most 8 n bytes (the ids' own size);
  // anything else (only forged cells) sorted.
  if (lo >= 0 && hi < 64 * int64_t(c.size()) + 64) {
    std::vector<uint64_t> seen;
    assignLarge(seen, size_t(hi / 64 + 1), uint64_t(0));
    int64_t used = 0;
    for (int64_t x : c) {
      uint64_t& word = seen[size_t(x >> 6)];
      const uint64_t bit = uint64_t(1) << (x & 63);
      used += (word & bit) == 0;
      word |= bit;
    }
    return used;
  }
  std::vector<int64_t> ids(c);
  std::sort(ids.begin(), ids.end());
  return int64_t(std::unique(ids.begin(), ids.end()) - ids.begin());
}

TriangleMesh TriangleMesh::fromPolygons(const double* points, int64_t numPoints,
                                        const PolygonCells& cells, const std::vector<uint8_t>* quadSplits) {
  if (numPoints <= 0) throw Error("mesh: no points");
  if (numPoints > int64_t(INT32_MAX / 4)) throw Error("mesh: too many points (" + std::to_string(numPoints) + ")");
  const int64_t numCells = cells.numCells();
  if (numCells <= 0) throw Error("mesh: no polygon cells");
  if (cells.offsets.front() != 0 || cells.offsets.back() != int64_t(cells.connectivity.size()))
    throw Error("mesh: cell offsets do not match the connectivity array");

  TriangleMesh m;
  reserveLarge(m.positions_, size_t(3 * numPoints));
  m.positions_.assign(points, points + 3 * numPoints);
  for (int64_t i = 0; i < 3 * numPoints; ++i)
    if (!std::isfinite(points[i]))
      throw Error("mesh: vertex " + std::to_string(i / 3) + " has a non-finite coordinate");

  // Triangulate: quads along their shorter diagonal (better-shaped triangles
  // for the predictor), larger polygons as a fan from their first vertex.
  std::vector<int32_t> tris;
  std::vector<int64_t> triCell;
  reserveLarge(tris, size_t(numCells) * 6);
  reserveLarge(triCell, size_t(numCells) * 2);
  for (int64_t c = 0; c < numCells; ++c) {
    const int64_t b = cells.offsets[size_t(c)], e = cells.offsets[size_t(c) + 1];
    const int64_t n = e - b;
    if (n < 3)
      throw Error("mesh: cell " + std::to_string(c) + " has " + std::to_string(n) +
                  " vertices; only polygons with at least 3 are supported");
    const int64_t* id = cells.connectivity.data() + b;
    for (int64_t k = 0; k < n; ++k)
      if (id[k] < 0 || id[k] >= numPoints)
        throw Error("mesh: cell " + std::to_string(c) + " refers to vertex " + std::to_string(id[k]) +
                    " but the mesh has " + std::to_string(numPoints) + " points");
    auto emit = [&](int64_t a, int64_t bb, int64_t cc) {
      tris.push_back(int32_t(a));
      tris.push_back(int32_t(bb));
      tris.push_back(int32_t(cc));
      triCell.push_back(c);
    };
    if (n == 4) {
      const size_t k = m.quadSplits_.size();
      if (quadSplits && k >= quadSplits->size()) throw Error("mesh: fewer quad diagonals given than quads");
      const uint8_t split = quadSplits ? (*quadSplits)[k] : uint8_t(dist2(points, id[1], id[3]) < dist2(points, id[0], id[2]));
      m.quadSplits_.push_back(split);
      if (split) {
        emit(id[0], id[1], id[3]);
        emit(id[1], id[2], id[3]);
      } else {
        emit(id[0], id[1], id[2]);
        emit(id[0], id[2], id[3]);
      }
    } else {
      for (int64_t k = 1; k + 1 < n; ++k) emit(id[0], id[k], id[k + 1]);
    }
  }

  // Drop topologically degenerate and repeated triangles from the codec's
  // triangulation; the user's cells are kept untouched elsewhere.
  const int64_t T0 = int64_t(triCell.size());
  std::vector<std::array<int32_t, 3>> sorted;
  resizeLarge(sorted, size_t(T0));
  std::vector<int64_t> order;
  reserveLarge(order, size_t(T0));
  for (int64_t t = 0; t < T0; ++t) {
    const int32_t a = tris[3 * t], b = tris[3 * t + 1], c = tris[3 * t + 2];
    if (a == b || b == c || a == c) {
      ++m.diagnostics_.skippedDegenerateTriangles;
      continue;
    }
    std::array<int32_t, 3> s{a, b, c};
    std::sort(s.begin(), s.end());
    sorted[size_t(t)] = s;
    order.push_back(t);
  }
  // Stable sort by the sorted triple (bucketed by its lowest vertex).
  order = bucketSorted<int64_t>(
      order.size(), size_t(numPoints), [&](size_t i) { return order[i]; },
      [&](int64_t t) { return sorted[size_t(t)][0]; },
      [&](int64_t x, int64_t y) { return sorted[size_t(x)] < sorted[size_t(y)]; });
  std::vector<char> keep;
  assignLarge(keep, size_t(T0), char(0));
  for (size_t i = 0; i < order.size(); ++i) {
    if (i > 0 && sorted[size_t(order[i])] == sorted[size_t(order[i - 1])]) {
      ++m.diagnostics_.skippedDuplicateTriangles;
      continue;
    }
    keep[size_t(order[i])] = 1;
  }
  reserveLarge(m.triangles_, 3 * order.size());
  reserveLarge(m.triangleToCell_, order.size());
  for (int64_t t = 0; t < T0; ++t) {
    if (!keep[size_t(t)]) continue;
    m.triangles_.insert(m.triangles_.end(), tris.begin() + 3 * t, tris.begin() + 3 * t + 3);
    m.triangleToCell_.push_back(triCell[size_t(t)]);
  }
  if (m.triangles_.empty()) throw Error("mesh: every cell is degenerate; nothing to compress");
  m.finalize();
  return m;
}

TriangleMesh TriangleMesh::fromTriangles(const double* points, int64_t numPoints,
                                         const int32_t* triangles, int64_t numTriangles) {
  PolygonCells cells;
  cells.offsets.resize(size_t(numTriangles) + 1);
  cells.connectivity.assign(triangles, triangles + 3 * numTriangles);
  for (int64_t t = 0; t <= numTriangles; ++t) cells.offsets[size_t(t)] = 3 * t;
  return fromPolygons(points, numPoints, cells);
}

void TriangleMesh::setPositions(const double* points) {
  for (size_t i = 0; i < positions_.size(); ++i)
    if (!std::isfinite(points[i]))
      throw Error("mesh: vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
  std::copy(points, points + positions_.size(), positions_.begin());
}

double TriangleMesh::boundingBoxDiagonal() const {
  return awc::boundingBoxDiagonal(positions_.data(), int64_t(positions_.size() / 3));
}

void TriangleMesh::finalize() {
  std::vector<int32_t> across = edgeAdjacency();
  const std::vector<int32_t> triComponent = orientComponents(across);
  classifyVertices(across, triComponent);
}

// Triangle adjacency across each slot (-1: boundary), boundary vertices
// flagged; a non-manifold edge is refused.
std::vector<int32_t> TriangleMesh::edgeAdjacency() {
  const int32_t V = numVertices();
  const int32_t T = numTriangles();
  // Sorting edge uses by (key, triangle) groups the (at most two) triangles
  // of each edge: bucketed by the lower vertex, in triangle order within.
  const std::vector<EdgeUse> uses = bucketSorted<EdgeUse>(
      size_t(T) * 3, size_t(V),
      [&](size_t i) {
        const int32_t t = int32_t(i / 3), s = int32_t(i % 3);
        return EdgeUse{edgeKey(triangles_[size_t(3 * t + s)], triangles_[size_t(3 * t + (s + 1) % 3)]), t, int8_t(s)};
      },
      [](const EdgeUse& u) { return u.key >> 32; }, [](const EdgeUse& a, const EdgeUse& b) { return a.key < b.key; });
  // Triangle adjacency across each slot (-1: boundary).
  std::vector<int32_t> across;
  assignLarge(across, size_t(T) * 3, int32_t(-1));
  assignLarge(flags_, size_t(V), uint8_t(0));
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    const int32_t a = int32_t(uses[i].key >> 32), b = int32_t(uses[i].key & 0xffffffffu);
    if (j - i > 2) {
      std::string cellsText;
      for (size_t k = i; k < j && k < i + 4; ++k)
        cellsText += (k > i ? ", " : "") + std::to_string(triangleToCell_[size_t(uses[k].triangle)]);
      throw Error("mesh: non-manifold edge (" + std::to_string(a) + ", " + std::to_string(b) + ") is shared by " +
                  std::to_string(j - i) + " triangles (cells " + cellsText + ")");
    }
    if (j - i == 2) {
      across[size_t(3 * uses[i].triangle + uses[i].slot)] = uses[i + 1].triangle;
      across[size_t(3 * uses[i + 1].triangle + uses[i + 1].slot)] = uses[i].triangle;
    } else {
      flags_[size_t(a)] |= kBoundary;
      flags_[size_t(b)] |= kBoundary;
    }
    i = j;
  }
  return across;
}

// Orients every component consistently by a breadth-first walk from its
// lowest triangle (across follows the swapped slots); an edge used twice in
// one direction after the walk means the component is not orientable.
// Returns each triangle's component.
std::vector<int32_t> TriangleMesh::orientComponents(std::vector<int32_t>& across) {
  const int32_t T = numTriangles();
  std::vector<int32_t> triComponent;
  assignLarge(triComponent, size_t(T), int32_t(-1));
  std::vector<int32_t> queue;
  reserveLarge(queue, size_t(T));
  int32_t numComponents = 0;
  auto hasDirected = [&](int32_t t, int32_t a, int32_t b) {
    for (int s = 0; s < 3; ++s)
      if (triangles_[3 * t + s] == a && triangles_[3 * t + (s + 1) % 3] == b) return true;
    return false;
  };
  for (int32_t seed = 0; seed < T; ++seed) {
    if (triComponent[size_t(seed)] >= 0) continue;
    const int32_t comp = numComponents++;
    triComponent[size_t(seed)] = comp;
    queue.clear();
    queue.push_back(seed);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int32_t t = queue[q];
      for (int s = 0; s < 3; ++s) {
        const int32_t n = across[size_t(3 * t + s)];
        if (n < 0) continue;
        const int32_t a = triangles_[3 * t + s], b = triangles_[3 * t + (s + 1) % 3];
        if (triComponent[size_t(n)] < 0) {
          triComponent[size_t(n)] = comp;
          // Consistent orientation: the neighbour uses the shared edge b->a.
          if (hasDirected(n, a, b)) {
            std::swap(triangles_[3 * n + 1], triangles_[3 * n + 2]);
            // Slot adjacency follows the swapped vertices: slots 0 and 2 trade.
            std::swap(across[size_t(3 * n)], across[size_t(3 * n + 2)]);
            ++diagnostics_.reorientedTriangles;
          }
          queue.push_back(n);
        } else if (hasDirected(n, a, b)) {
          throw Error("mesh: the surface containing cell " + std::to_string(triangleToCell_[size_t(t)]) +
                      " is not orientable (edge (" + std::to_string(a) + ", " + std::to_string(b) +
                      ") cannot be oriented consistently)");
        }
      }
    }
  }
  diagnostics_.components = numComponents;
  return triComponent;
}

// Per vertex: its component, and whether it is isolated (in no triangle)
// or non-manifold (its triangles form more than one fan: a manifold
// vertex's triangles are connected through edges at that vertex; fans are
// counted with a union-find over its triangles).
void TriangleMesh::classifyVertices(const std::vector<int32_t>& across, const std::vector<int32_t>& triComponent) {
  const int32_t V = numVertices();
  const int32_t T = numTriangles();
  std::vector<int32_t> vtOffsets, vtList;
  assignLarge(vtOffsets, size_t(V) + 1, int32_t(0));
  resizeLarge(vtList, size_t(T) * 3);
  for (int32_t x : triangles_) ++vtOffsets[size_t(x) + 1];
  std::partial_sum(vtOffsets.begin(), vtOffsets.end(), vtOffsets.begin());
  {
    std::vector<int32_t> fill(vtOffsets.begin(), vtOffsets.end() - 1);
    for (int32_t t = 0; t < T; ++t)
      for (int s = 0; s < 3; ++s) vtList[size_t(fill[size_t(triangles_[3 * t + s])]++)] = t;
  }
  assignLarge(component_, size_t(V), int32_t(-1));
  // Each vertex alone (it writes only its own flags and component): in
  // chunks on all threads, the counts added in order.
  constexpr int64_t kGrain = 16384;
  std::vector<std::array<int64_t, 2>> counts(size_t((V + kGrain - 1) / kGrain), {0, 0});
  WorkPool::shared().parallelFor(V, kGrain, [&](int64_t v0, int64_t v1) {
    std::vector<int32_t> parent;
    int64_t isolated = 0, nonManifold = 0;
    for (int32_t v = int32_t(v0); v < int32_t(v1); ++v) {
      const int32_t b = vtOffsets[size_t(v)], e = vtOffsets[size_t(v) + 1];
      if (b == e) {
        flags_[size_t(v)] |= kIsolated;
        ++isolated;
        continue;
      }
      component_[size_t(v)] = triComponent[size_t(vtList[size_t(b)])];
      const int32_t n = e - b;
      parent.resize(size_t(n));
      std::iota(parent.begin(), parent.end(), 0);
      auto find = [&](int32_t x) {
        while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
        return x;
      };
      for (int32_t i = 0; i < n; ++i) {
        const int32_t t = vtList[size_t(b + i)];
        for (int s = 0; s < 3; ++s) {
          const int32_t nb = across[size_t(3 * t + s)];
          // Only the two edges of t that touch v connect fans around v.
          if (nb < 0 || (triangles_[3 * t + s] != v && triangles_[3 * t + (s + 1) % 3] != v)) continue;
          for (int32_t k = 0; k < n; ++k)
            if (vtList[size_t(b + k)] == nb) parent[size_t(find(i))] = find(k);
        }
      }
      int32_t fans = 0;
      for (int32_t i = 0; i < n; ++i) fans += find(i) == i;
      if (fans > 1) {
        flags_[size_t(v)] |= kNonManifold;
        ++nonManifold;
      }
    }
    counts[size_t(v0 / kGrain)] = {isolated, nonManifold};
  });
  for (const auto& c : counts) {
    diagnostics_.isolatedVertices += c[0];
    diagnostics_.nonManifoldVertices += c[1];
  }
  for (uint8_t f : flags_) diagnostics_.boundaryVertices += (f & kBoundary) != 0;
}

} // namespace awc
