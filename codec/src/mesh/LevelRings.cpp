#include "mesh/LevelRings.h"

#include "awc/ProgressiveHierarchy.h"
#include "memory/HugePages.h"
#include "mesh/LevelMesh.h"
#include "parallel/WorkPool.h"

#include <algorithm>

namespace awc {

namespace {

// LevelMesh::opposite's count and its choice of the vertex other than v
// (the parametric coder's), and whether the two triangles are a hinge (one
// runs a -> b, the other b -> a: the stencil's test).
void acrossEdge(const LevelMesh& level, int32_t v, int32_t a, int32_t b, int32_t& across, uint8_t& hinge) {
  int32_t o[2] = {-1, -1}, count = 0, forward = 0, backward = 0;
  for (int32_t t : level.trianglesOf(a)) {
    const auto& tr = level.triangle(t);
    const int s = tr[0] == a ? 0 : (tr[1] == a ? 1 : 2);
    const bool runs = tr[size_t((s + 1) % 3)] == b, back = tr[size_t((s + 2) % 3)] == b;
    if (!runs && !back) continue;
    if (count < 2) o[count] = tr[size_t((s + (runs ? 2 : 1)) % 3)];
    ++count, forward += runs, backward += back;
  }
  across = -1;
  hinge = 0;
  if (count != 2) return;
  across = o[0] == v ? o[1] : o[0];
  hinge = forward == 1 && backward == 1;
}

// The boundary neighbour of boundary vertex c other than notThis, or -1
// where there is not exactly one.
int32_t otherBoundaryNeighbour(const LevelMesh& level, int32_t c, int32_t notThis) {
  thread_local std::vector<int32_t> nb;
  level.sortedNeighbours(c, nb);
  int32_t found = -1, count = 0;
  for (int32_t x : nb) {
    int32_t o[2];
    if (x != notThis && level.opposite(c, x, o) == 1) found = x, ++count;
  }
  return count == 1 ? found : -1;
}

} // namespace

std::array<int32_t, 3> LevelRings::triangle(size_t i, int32_t v, int32_t code) const {
  const int32_t r0 = offsets[i], n = ringSize(i);
  const int32_t k = code >> 2, s = code & 3;
  std::array<int32_t, 3> t;
  t[size_t(s)] = v;
  t[size_t((s + 1) % 3)] = ring[size_t(r0 + k)];
  t[size_t((s + 2) % 3)] = ring[size_t(r0 + (k + 1) % n)];
  return t;
}

void LevelRings::reserve(size_t collapses) {
  const size_t entries = 7 * collapses;
  reserveLarge(offsets, collapses + 1);
  reserveLarge(flags, collapses);
  reserveLarge(boundaryEnds, collapses);
  reserveLarge(ring, entries);
  reserveLarge(across, entries);
  reserveLarge(hinge, entries);
  reserveLarge(triangleCode, entries);
}

void LevelRings::recordCollapse(const LevelMesh& level, int32_t v) {
  thread_local std::vector<int32_t> r;
  bool open = false;
  const bool fan = level.orderedRing(v, r, open);
  recordCollapse(level, v, r, fan, open);
}

void LevelRings::recordCollapse(const LevelMesh& level, int32_t v, const std::vector<int32_t>& r, bool fan,
                                bool open) {
  const size_t r0 = ring.size(), n = r.size();
  ring.insert(ring.end(), r.begin(), r.end());
  across.resize(r0 + n, -1);
  hinge.resize(r0 + n, 0);
  triangleCode.resize(r0 + n, -1);
  for (size_t k = 0; k + (open ? 1 : 0) < n; ++k)
    acrossEdge(level, v, r[k], r[(k + 1) % n], across[r0 + k], hinge[r0 + k]);
  if (fan) {
    // v's triangles are exactly (v, r[k], r[k+1]): find each one's k.
    size_t t = 0;
    for (int32_t id : level.trianglesOf(v)) {
      const auto& tr = level.triangle(id);
      const int s = tr[0] == v ? 0 : (tr[1] == v ? 1 : 2);
      const int32_t a = tr[size_t((s + 1) % 3)];
      size_t k = 0;
      while (k < n && r[k] != a) ++k;
      if (t < n) triangleCode[r0 + t] = int32_t(k << 2) | s;
      ++t;
    }
  }
  offsets.push_back(int32_t(ring.size()));
  flags.push_back(uint8_t((fan ? kManifold : 0) | (open ? kBoundary : 0)));
  std::array<int32_t, 2> ends{-1, -1};
  if (open && n >= 2) {
    ends[0] = otherBoundaryNeighbour(level, r.front(), v);
    ends[1] = otherBoundaryNeighbour(level, r.back(), v);
  }
  boundaryEnds.push_back(ends);
}

void LevelRings::clearCollapses() {
  offsets.assign(1, 0);
  ring.clear();
  across.clear();
  hinge.clear();
  triangleCode.clear();
  flags.clear();
  boundaryEnds.clear();
}

void LevelRings::append(const LevelRings& part) {
  const int32_t base = offsets.back();
  ring.insert(ring.end(), part.ring.begin(), part.ring.end());
  across.insert(across.end(), part.across.begin(), part.across.end());
  hinge.insert(hinge.end(), part.hinge.begin(), part.hinge.end());
  triangleCode.insert(triangleCode.end(), part.triangleCode.begin(), part.triangleCode.end());
  for (size_t i = 1; i < part.offsets.size(); ++i) offsets.push_back(base + part.offsets[i]);
  flags.insert(flags.end(), part.flags.begin(), part.flags.end());
  boundaryEnds.insert(boundaryEnds.end(), part.boundaryEnds.begin(), part.boundaryEnds.end());
}

void LevelRings::recordBase(const LevelMesh& level, const std::vector<int32_t>& baseVertices) {
  for (int32_t v : baseVertices) {
    for (int32_t t : level.trianglesOf(v)) baseTriangles.push_back(level.triangle(t));
    baseTriangleOffsets.push_back(int32_t(baseTriangles.size()));
  }
}

void LevelRings::recordBatch(const LevelMesh& level, const Collapse* batch, size_t n, std::vector<LevelRings>& parts) {
  WorkPool& pool = WorkPool::shared();
  if (n < size_t(kParallelBatch) || pool.threads() == 1) {
    for (size_t k = 0; k < n; ++k) recordCollapse(level, batch[k].vertex);
    return;
  }
  const int64_t runs = (int64_t(n) + kRun - 1) / kRun;
  if (parts.size() < size_t(runs)) parts.resize(size_t(runs));
  pool.parallelFor(
      runs, 1,
      [&](int64_t first, int64_t last) {
        for (int64_t run = first; run < last; ++run) {
          LevelRings& part = parts[size_t(run)];
          part.clearCollapses();
          for (int64_t k = run * kRun; k < std::min<int64_t>(int64_t(n), (run + 1) * kRun); ++k) {
            level.prefetchAhead(k, int64_t(n), [&](int64_t j) { return batch[size_t(j)].vertex; });
            part.recordCollapse(level, batch[size_t(k)].vertex);
          }
        }
      },
      WorkPool::Split::ByThread);
  for (int64_t run = 0; run < runs; ++run) append(parts[size_t(run)]);
}

LevelRings LevelRings::build(const TriangleMesh& mesh, const ProgressiveHierarchy& hierarchy) {
  LevelRings rings;
  rings.reserve(hierarchy.collapses().size());
  std::vector<LevelRings> parts;
  hierarchy.replay(mesh, [&](int32_t b, const LevelMesh& level) {
    if (b == hierarchy.numBatches()) {
      rings.recordBase(level, hierarchy.baseVertices());
      return;
    }
    const int32_t i0 = hierarchy.batchOffsets()[size_t(b)], i1 = hierarchy.batchOffsets()[size_t(b) + 1];
    rings.recordBatch(level, hierarchy.collapses().data() + i0, size_t(i1 - i0), parts);
  });
  return rings;
}

} // namespace awc
