// LevelRings: what the later stages need of each removed vertex's level,
// recorded in the one replay of the hierarchy that validates its record.
//
// The parametric-frame coder and the wavelet transform both read, for every
// collapse v -> u, the mesh of the level on which v is removed: its ordered
// one-ring, the vertex across each ring edge, the boundary neighbours of the
// ring's two ends and the order of v's triangles.  Replaying the collapses
// on a LevelMesh for each of them (and once more to validate) was most of a
// million-vertex file's start-up; the replay now runs once and the stages
// read these flat arrays.  They hold exactly what the LevelMesh queries
// returned, so the stages compute the same bits as before.
#pragma once

#include "mesh/LevelMesh.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace awc {

struct Collapse;
class ProgressiveHierarchy;
class TriangleMesh;

struct LevelRings {
  // Per collapse i (the hierarchy's order: batch 0 first), entries
  // [offsets[i], offsets[i+1]) of the per-ring-vertex arrays.
  std::vector<int32_t> offsets{0};
  // v's one-ring as LevelMesh::orderedRing returns it (counter-clockwise;
  // open on the boundary, from one boundary neighbour to the other).
  std::vector<int32_t> ring;
  // Per ring edge k (ring[k], ring[k+1], closing for a closed ring): the
  // vertex opposite to it in the triangle other than v's, where the edge
  // has exactly two triangles; else -1 (and -1 after an open ring's last).
  std::vector<int32_t> across;
  // Per ring edge: 1 where the two triangles run the edge in opposite
  // directions (a hinge: a second difference across it is defined).
  std::vector<uint8_t> hinge;
  // Per triangle of v at its level, in the level's order: k << 2 | s, where
  // the triangle is (v, ring[k], ring[k+1]) with v at slot s (the slots
  // keep the triangle's stored vertex order, which the areas depend on).
  std::vector<int32_t> triangleCode;
  // Per collapse: kManifold (the ring is one fan), kBoundary.
  std::vector<uint8_t> flags;
  // Per collapse, boundary only: the other boundary neighbour of ring's
  // first and of its last vertex (-1 where not exactly one).
  std::vector<std::array<int32_t, 2>> boundaryEnds;
  // The base mesh's triangles of each base vertex (the hierarchy's base
  // order), as stored at the base level.
  std::vector<int32_t> baseTriangleOffsets{0};
  std::vector<std::array<int32_t, 3>> baseTriangles;

  static constexpr uint8_t kManifold = 1, kBoundary = 2;
  // A batch of at least kParallelBatch collapses is recorded (by a record's
  // replay also checked) on all threads, in runs of kRun collapses, each
  // into a part appended in order: the same arrays as one thread's.  A
  // million-vertex hierarchy's first batches hold about a quarter of its
  // vertices, its last ones a few.
  static constexpr int32_t kParallelBatch = int32_t(LevelMesh::kParallelBatch);
#ifdef AWC_FUZZ_THRESHOLDS
  static constexpr int64_t kRun = 2;
#else
  static constexpr int64_t kRun = 2048;
#endif

  size_t numCollapses() const { return flags.size(); }
  int32_t ringSize(size_t i) const { return offsets[i + 1] - offsets[i]; }
  bool manifold(size_t i) const { return flags[i] & kManifold; }
  bool boundary(size_t i) const { return flags[i] & kBoundary; }
  // Triangle t of collapse i (removed vertex v) in its stored vertex order.
  std::array<int32_t, 3> triangle(size_t i, int32_t v, int32_t code) const;

  // Room for this many collapses (about 6 ring vertices each, the mean
  // valence), so that a million-vertex record does not regrow the arrays.
  void reserve(size_t collapses);
  // Appends the next collapse, of removed vertex v, on the level before
  // its batch is applied.
  void recordCollapse(const LevelMesh& level, int32_t v);
  // The same where the caller has v's ordered ring from
  // LevelMesh::orderedRing (its result `fan` and its `open`).
  void recordCollapse(const LevelMesh& level, int32_t v, const std::vector<int32_t>& r, bool fan, bool open);
  // Empties the per-collapse arrays (keeping their room): a part that one
  // thread records a run of a batch's collapses into.
  void clearCollapses();
  // Appends the collapses `part` recorded, after this one's.
  void append(const LevelRings& part);
  // Appends a batch's collapses (in the hierarchy's order) on the level
  // before it is applied: a batch of kParallelBatch or more in runs of kRun
  // on all threads, recorded into `parts` and appended in order (the same
  // arrays).  `parts` is scratch the caller keeps between batches.
  void recordBatch(const LevelMesh& level, const Collapse* batch, size_t n, std::vector<LevelRings>& parts);
  // Records the base vertices' triangles on the base level.
  void recordBase(const LevelMesh& level, const std::vector<int32_t>& baseVertices);
  // One replay of a built hierarchy (the encoder records them while it
  // builds the hierarchy, the decoder gets them from
  // ProgressiveHierarchy::deserialize).
  static LevelRings build(const TriangleMesh& mesh, const ProgressiveHierarchy& hierarchy);
};

} // namespace awc
