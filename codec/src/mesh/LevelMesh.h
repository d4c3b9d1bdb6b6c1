// LevelMesh: the connectivity of one level S_n of the hierarchy, changed in
// place by half-edge collapses.  Used by simplification, by replaying a stored
// hierarchy, and by the stencil builder, which reads each level before its
// batch is collapsed.  Only the construction stage uses it; the per-frame path
// works on the flat arrays the transform precomputes from it.
#pragma once

#include "awc/TriangleMesh.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace awc {

struct Collapse;

class LevelMesh {
public:
  // A vertex's triangles: a view into the mesh's pool, valid until the
  // next collapse.
  struct Triangles {
    const int32_t* first;
    const int32_t* last;
    const int32_t* begin() const { return first; }
    const int32_t* end() const { return last; }
    size_t size() const { return size_t(last - first); }
    bool empty() const { return first == last; }
    int32_t operator[](size_t k) const { return first[k]; }
  };

  explicit LevelMesh(const TriangleMesh& mesh);

  int32_t numVertices() const { return int32_t(start_.size()); }
  bool alive(int32_t v) const { return alive_[size_t(v)] != 0; }
  int32_t aliveVertexCount() const { return aliveCount_; }
  const std::array<int32_t, 3>& triangle(int32_t t) const { return triangles_[size_t(t)]; }
  Triangles trianglesOf(int32_t v) const {
    const int32_t* p = pool_.data() + start_[size_t(v)];
    return {p, p + count_[size_t(v)]};
  }

  // The one-ring of v in counter-clockwise order (the triangles' orientation).
  // Closed ring: every neighbour once, ring[k], ring[k+1] and v form a triangle.
  // Open ring (v on the boundary): a chain from one boundary neighbour to the
  // other.  Returns false if v's triangles do not form one fan.
  bool orderedRing(int32_t v, std::vector<int32_t>& ring, bool& boundary) const;
  // Cache hints for a loop over vertices vertexAt(0 .. end - 1), at k: the
  // list of the vertex 16 ahead, the triangles of the one 8 ahead (whose
  // list the hint 8 steps before brought in).  The loops over a batch wait
  // on these loads, far apart on the coarse levels.
  template <class VertexAt>
  void prefetchAhead(int64_t k, int64_t end, VertexAt vertexAt) const {
    if (k + 16 < end) __builtin_prefetch(pool_.data() + start_[size_t(vertexAt(k + 16))]);
    if (k + 8 < end)
      for (int32_t t : trianglesOf(vertexAt(k + 8))) __builtin_prefetch(&triangles_[size_t(t)]);
  }
  // Neighbours of v in ascending order.
  void sortedNeighbours(int32_t v, std::vector<int32_t>& out) const;
  bool isBoundaryVertex(int32_t v) const;
  // Vertices opposite to edge (a, b) in its triangles; returns their count.
  int32_t opposite(int32_t a, int32_t b, int32_t out[2]) const;

  // Topological validity of the half-edge collapse v -> u: u is a neighbour,
  // the link condition holds (with a virtual vertex joined to the boundary,
  // so boundaries stay manifold), a boundary vertex moves only along its
  // boundary edge, and boundary "ears" (one triangle) are kept.  On false,
  // *reason names the rule that failed.
  bool canCollapse(int32_t v, int32_t u, const char** reason = nullptr) const;
  // The same test where v's neighbours (ascending) and whether v is on the
  // boundary are known (the simplifier has them from v's ordered ring, the
  // record check from reading the target).
  bool canCollapse(int32_t v, int32_t u, const std::vector<int32_t>& neighboursOfV, bool vBoundary,
                   const char** reason = nullptr) const;

  // Half-edge collapse v -> u: triangles with both disappear, the others
  // replace v by u.  The caller has checked validity.
  void collapse(int32_t v, int32_t u);
  // A batch of the hierarchy's collapses, which touch disjoint closed
  // one-rings (each v and its neighbours belong to one collapse): the same
  // mesh, lists in the same order, as collapsing them one by one; a batch
  // of kParallelBatch or more on all threads (WorkPool::shared()).
  void collapseBatch(const Collapse* batch, size_t n);
  // The size from which a batch's work goes to all threads (its collapses
  // here, its checks and rings in the record's replay and LevelRings).
  // The fuzzers' build (AWC_FUZZ_THRESHOLDS) lowers this and the other
  // parallel thresholds (LevelRings::kRun, WaveletTransform's), so that
  // their small meshes reach the parallel paths too.
#ifdef AWC_FUZZ_THRESHOLDS
  static constexpr size_t kParallelBatch = 4;
#else
  static constexpr size_t kParallelBatch = 4096;
#endif

  // Every edge in at most two triangles with opposite directions, and every
  // alive vertex's triangles one fan.  Used by tests and record validation.
  bool isManifold() const;
  // Every list within its slots and no two lists' slots overlapping: what
  // a collapse that outgrew its room without moving would break.  Tests.
  bool listsWithinTheirRoom() const;

private:
  std::vector<std::array<int32_t, 3>> triangles_;
  std::vector<uint8_t> triangleAlive_;
  // Each vertex's triangles (in the order they joined it) in one pool:
  // count_[v] of capacity_[v] slots from start_[v].  A list that outgrows
  // its slots moves to the pool's end with twice the room, so a million
  // vertices cost no million allocations.
  std::vector<int32_t> pool_;
  std::vector<int64_t> start_;
  std::vector<int32_t> count_, capacity_;
  // Moves v's list to the pool's end with room for at least `room`.
  void grow(int32_t v, int32_t room);
  // Room in u's list for what the collapse v -> u leaves in it.
  void makeRoom(int32_t v, int32_t u);
  // The collapse v -> u once u's list has its room (nothing moves).
  void collapseInPlace(int32_t v, int32_t u);
  void remove(int32_t v, int32_t t);
  std::vector<uint8_t> alive_;
  int32_t aliveCount_ = 0;
};

} // namespace awc
