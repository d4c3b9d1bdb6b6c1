#include "mesh/LevelMesh.h"

#include "awc/ProgressiveHierarchy.h"
#include "memory/HugePages.h"
#include "parallel/WorkPool.h"

#include <algorithm>

namespace awc {

LevelMesh::LevelMesh(const TriangleMesh& mesh) {
  const int32_t V = mesh.numVertices(), T = mesh.numTriangles();
  const auto& tri = mesh.triangles();
  resizeLarge(triangles_, size_t(T));
  assignLarge(triangleAlive_, size_t(T), uint8_t(1));
  assignLarge(count_, size_t(V), 0);
  for (int32_t t = 0; t < 3 * T; ++t) ++count_[size_t(tri[size_t(t)])];
  // Room for a few more than now: a collapse onto u adds v's triangles.
  resizeLarge(start_, size_t(V));
  resizeLarge(capacity_, size_t(V));
  int64_t at = 0;
  for (int32_t v = 0; v < V; ++v) {
    start_[size_t(v)] = at;
    capacity_[size_t(v)] = count_[size_t(v)] + 4;
    at += capacity_[size_t(v)];
  }
  // Lists that outgrow their room move to the end: reserved address space,
  // so that the pool is not copied as it grows.
  reserveLarge(pool_, 2 * size_t(at));
  pool_.resize(size_t(at));
  std::fill(count_.begin(), count_.end(), 0);
  for (int32_t t = 0; t < T; ++t) {
    triangles_[size_t(t)] = {tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]};
    for (int s = 0; s < 3; ++s) {
      const int32_t v = tri[3 * t + s];
      pool_[size_t(start_[size_t(v)] + count_[size_t(v)]++)] = t;
    }
  }
  assignLarge(alive_, size_t(V), uint8_t(1));
  aliveCount_ = V;
}

void LevelMesh::grow(int32_t v, int32_t room) {
  const size_t k = size_t(v);
  const int64_t from = start_[k];
  start_[k] = int64_t(pool_.size());
  capacity_[k] = std::max(2 * capacity_[k] + 4, room);
  pool_.resize(pool_.size() + size_t(capacity_[k]));
  std::copy(pool_.begin() + from, pool_.begin() + from + count_[k], pool_.begin() + start_[k]);
}

void LevelMesh::remove(int32_t v, int32_t t) {
  // Keeps the order: the rings and stencils read the lists in this order.
  int32_t* p = pool_.data() + start_[size_t(v)];
  const int32_t n = count_[size_t(v)];
  int32_t k = 0;
  while (k < n && p[k] != t) ++k;
  for (; k + 1 < n; ++k) p[k] = p[k + 1];
  if (k < n) --count_[size_t(v)];
}

bool LevelMesh::orderedRing(int32_t v, std::vector<int32_t>& ring, bool& boundary) const {
  const auto& ts = trianglesOf(v);
  const size_t n = ts.size();
  ring.clear();
  if (n == 0) return false;
  // For triangle (v, a, b) in its orientation, b follows a around v.
  thread_local std::vector<std::array<int32_t, 2>> link;
  link.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& t = triangles_[size_t(ts[i])];
    const int s = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
    link[i] = {t[size_t((s + 1) % 3)], t[size_t((s + 2) % 3)]};
  }
  auto findFrom = [&](int32_t a) -> int32_t {
    for (size_t i = 0; i < n; ++i)
      if (link[i][0] == a) return int32_t(i);
    return -1;
  };
  // A chain start is a vertex that never follows another one.
  int32_t start = -1;
  for (size_t i = 0; i < n && start < 0; ++i) {
    bool isFollower = false;
    for (size_t k = 0; k < n; ++k) isFollower |= link[k][1] == link[i][0];
    if (!isFollower) start = int32_t(i);
  }
  boundary = start >= 0;
  int32_t cur = boundary ? start : 0;
  ring.push_back(link[size_t(cur)][0]);
  for (size_t steps = 0; steps < n; ++steps) {
    const int32_t next = link[size_t(cur)][1];
    if (!boundary && steps + 1 == n) {
      if (next != ring.front()) return false;
      break;
    }
    ring.push_back(next);
    if (boundary && steps + 1 == n) break;
    cur = findFrom(next);
    if (cur < 0) return false;
  }
  // One fan: every triangle visited, no neighbour repeated.
  const size_t expect = boundary ? n + 1 : n;
  if (ring.size() != expect) return false;
  thread_local std::vector<int32_t> sorted;
  sorted.assign(ring.begin(), ring.end());
  std::sort(sorted.begin(), sorted.end());
  return std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
}

void LevelMesh::sortedNeighbours(int32_t v, std::vector<int32_t>& out) const {
  out.clear();
  for (int32_t t : trianglesOf(v))
    for (int32_t x : triangles_[size_t(t)])
      if (x != v) out.push_back(x);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

int32_t LevelMesh::opposite(int32_t a, int32_t b, int32_t out[2]) const {
  int32_t count = 0;
  for (int32_t t : trianglesOf(a)) {
    const auto& tr = triangles_[size_t(t)];
    if (tr[0] != b && tr[1] != b && tr[2] != b) continue;
    const int32_t o = tr[0] != a && tr[0] != b ? tr[0] : (tr[1] != a && tr[1] != b ? tr[1] : tr[2]);
    if (count < 2) out[count] = o;
    ++count;
  }
  return count;
}

bool LevelMesh::isBoundaryVertex(int32_t v) const {
  // v is on the boundary iff some edge at v has a single triangle: some
  // neighbour appears in only one of v's triangles (none repeats a vertex).
  thread_local std::vector<int32_t> others;
  others.clear();
  for (int32_t t : trianglesOf(v))
    for (int32_t x : triangles_[size_t(t)])
      if (x != v) others.push_back(x);
  std::sort(others.begin(), others.end());
  for (size_t i = 0; i < others.size();) {
    size_t j = i + 1;
    while (j < others.size() && others[j] == others[i]) ++j;
    if (j - i == 1) return true;
    i = j;
  }
  return false;
}

void LevelMesh::collapse(int32_t v, int32_t u) {
  makeRoom(v, u);
  collapseInPlace(v, u);
  --aliveCount_;
}

void LevelMesh::makeRoom(int32_t v, int32_t u) {
  const int32_t room = count_[size_t(u)] + count_[size_t(v)] - 2;
  if (room > capacity_[size_t(u)]) grow(u, room);
}

void LevelMesh::collapseInPlace(int32_t v, int32_t u) {
  // The triangles v shares with u go first, then the others join u's list:
  // removing only ever takes triangles u's list held before, so the lists
  // end as they would with the triangles taken in their order, and u's
  // never holds more than it ends with, count(u) + count(v) - 2 at most (v
  // and u share a triangle or two: makeRoom).  Nothing moves, so v's list
  // is read in place (remove() changes only the lists of v's neighbours).
  const Triangles own = trianglesOf(v);
  auto hasU = [&](const std::array<int32_t, 3>& tr) { return tr[0] == u || tr[1] == u || tr[2] == u; };
  for (int32_t t : own) {
    const auto& tr = triangles_[size_t(t)];
    if (!hasU(tr)) continue;
    triangleAlive_[size_t(t)] = 0;
    for (int32_t x : tr)
      if (x != v) remove(x, t);
  }
  for (int32_t t : own) {
    auto& tr = triangles_[size_t(t)];
    if (hasU(tr)) continue;
    for (auto& x : tr)
      if (x == v) x = u;
    pool_[size_t(start_[size_t(u)] + count_[size_t(u)]++)] = t;
  }
  count_[size_t(v)] = 0;
  alive_[size_t(v)] = 0;
}

void LevelMesh::collapseBatch(const Collapse* batch, size_t n) {
  WorkPool& pool = WorkPool::shared();
  if (n < kParallelBatch || pool.threads() == 1) {
    for (size_t k = 0; k < n; ++k) collapse(batch[k].vertex, batch[k].target);
    return;
  }
  // Room first, in order (a list that grows moves to the pool's end).
  // Then the collapses on all threads, each writing only its own ring's
  // lists and v's triangles, which no other collapse of the batch touches.
  for (size_t k = 0; k < n; ++k) makeRoom(batch[k].vertex, batch[k].target);
  pool.parallelFor(
      int64_t(n), 1024,
      [&](int64_t first, int64_t last) {
        for (int64_t k = first; k < last; ++k) {
          prefetchAhead(k, last, [&](int64_t j) { return batch[size_t(j)].vertex; });
          collapseInPlace(batch[size_t(k)].vertex, batch[size_t(k)].target);
        }
      },
      WorkPool::Split::ByThread);
  aliveCount_ -= int32_t(n);
}

bool LevelMesh::listsWithinTheirRoom() const {
  std::vector<std::pair<int64_t, int64_t>> slots;  // [start, start + capacity) of every list
  for (size_t v = 0; v < start_.size(); ++v) {
    if (count_[v] > capacity_[v] || start_[v] + capacity_[v] > int64_t(pool_.size())) return false;
    slots.emplace_back(start_[v], start_[v] + capacity_[v]);
  }
  std::sort(slots.begin(), slots.end());
  for (size_t k = 1; k < slots.size(); ++k)
    if (slots[k].first < slots[k - 1].second) return false;
  return true;
}

bool LevelMesh::isManifold() const {
  std::vector<int32_t> ring;
  for (int32_t v = 0; v < numVertices(); ++v) {
    if (!alive(v) || trianglesOf(v).empty()) continue;
    bool boundary = false;
    if (!orderedRing(v, ring, boundary)) return false;
    // Edge (v, x) used by at most two triangles, in opposite directions.
    for (int32_t x : ring) {
      int32_t forward = 0, backward = 0;
      for (int32_t t : trianglesOf(v)) {
        const auto& tr = triangles_[size_t(t)];
        for (int s = 0; s < 3; ++s) {
          forward += tr[size_t(s)] == v && tr[size_t((s + 1) % 3)] == x;
          backward += tr[size_t(s)] == x && tr[size_t((s + 1) % 3)] == v;
        }
      }
      if (forward > 1 || backward > 1) return false;
    }
  }
  return true;
}

} // namespace awc

namespace awc {

bool LevelMesh::canCollapse(int32_t v, int32_t u, const char** reason) const {
  thread_local std::vector<int32_t> nv;
  sortedNeighbours(v, nv);
  return canCollapse(v, u, nv, isBoundaryVertex(v), reason);
}

bool LevelMesh::canCollapse(int32_t v, int32_t u, const std::vector<int32_t>& nv, bool vBoundary,
                            const char** reason) const {
  auto fail = [&](const char* why) {
    if (reason) *reason = why;
    return false;
  };
  if (v == u || !alive(v) || !alive(u)) return fail("vertex not in the mesh");
  int32_t opp[2];
  const int32_t nOpp = opposite(v, u, opp);
  if (nOpp == 0) return fail("target is not a neighbour");
  if (nOpp > 2) return fail("non-manifold edge");
  if (vBoundary && nOpp != 1) return fail("boundary vertex must collapse along the boundary");
  if (!vBoundary && nOpp != 2) return fail("interior vertex on a boundary edge");
  if (vBoundary && trianglesOf(v).size() < 2) return fail("boundary ear is kept");
  // Link condition: the common neighbours of v and u are exactly the vertices
  // opposite to the edge (plus the virtual boundary vertex, which both have
  // only when the edge itself is a boundary edge: handled by the rules above).
  thread_local std::vector<int32_t> nu;
  sortedNeighbours(u, nu);
  int32_t common = 0;
  for (size_t i = 0, j = 0; i < nv.size() && j < nu.size();) {
    if (nv[i] < nu[j]) ++i;
    else if (nu[j] < nv[i]) ++j;
    else {
      if (nv[i] != opp[0] && (nOpp < 2 || nv[i] != opp[1])) return fail("link condition");
      ++common, ++i, ++j;
    }
  }
  if (common != nOpp) return fail("link condition");
  return true;
}

} // namespace awc
