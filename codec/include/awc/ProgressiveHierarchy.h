// ProgressiveHierarchy: the progressive-mesh hierarchy L(M_par) of the paper,
// as batches ("levels") of half-edge collapses v -> u on the parametric mesh.
//
// Built once per sequence by simplification (memoryless quadric priority,
// per-level edge-length cap, link condition, no normal flip, boundary kept);
// stored in the file as a compact record and rebuilt from that record by
// replaying the collapses, never by simplifying again, so encoder and decoder
// agree exactly.  Within one batch the closed one-rings of the removed
// vertices are pairwise disjoint, which makes every removed vertex's
// prediction stencil free of other vertices of the same batch: synthesis of a
// batch is order-free and runs in parallel.
#pragma once

#include "awc/TriangleMesh.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace awc {

class LevelMesh;
struct LevelRings;

// Defaults chosen by rate-distortion: bits per vertex per frame at RMSE
// 1e-4 on both shared sequences (docs/DESIGN.md has the sweep).
struct HierarchyOptions {
  // A connected component stops simplifying at this many vertices.
  int32_t baseVerticesPerComponent = 16;
  // Edge-length cap of a level, as a multiple of that level's mean edge length.
  // A collapse whose new edges exceed the cap waits for a coarser level.
  double edgeLengthCapFactor = 2.5;
  // A collapse is refused if a triangle's unit normal turns by more than this
  // angle (radians) or a new triangle's shape quality drops below minQuality.
  double maxNormalTurn = 0.6;
  double minTriangleQuality = 0.05;
  // Boundary vertices where the boundary turns by more than this (radians)
  // are corners of the outline and stay in the base mesh, so straight
  // boundary runs stay straight at every level.
  double boundaryCornerAngle = 0.5;
};

struct Collapse {
  int32_t vertex;  // removed vertex v
  int32_t target;  // u, the neighbour v collapses onto
  bool operator==(const Collapse& o) const { return vertex == o.vertex && target == o.target; }
};

class ProgressiveHierarchy {
public:
  ProgressiveHierarchy() = default;

  // With rings, also records every level's rings as it builds (what
  // LevelRings::build would get from a replay of the result).
  static ProgressiveHierarchy build(const TriangleMesh& mesh, const HierarchyOptions& options = {},
                                    LevelRings* rings = nullptr);

  // Compact deterministic record: per vertex its batch, per removed vertex its
  // target as an index into its sorted neighbour list; zstd-compressed.
  std::vector<uint8_t> serialize() const;
  // Rebuilds from a record, validating every collapse against the mesh.
  // Throws awc::Error ("hierarchy record: ...") on a bad record.  With
  // rings, also records every level's rings in the same replay (the
  // decoder's start-up needs them, and a replay is its costliest part).
  static ProgressiveHierarchy deserialize(const uint8_t* data, size_t size, const TriangleMesh& mesh,
                                          LevelRings* rings = nullptr);

  int32_t numVertices() const { return numVertices_; }
  // Batches in removal order: batch 0 is removed first, from the full mesh.
  int32_t numBatches() const { return int32_t(batchOffsets_.size()) - 1; }
  const std::vector<Collapse>& collapses() const { return collapses_; }
  const std::vector<int32_t>& batchOffsets() const { return batchOffsets_; }
  const std::vector<int32_t>& baseVertices() const { return baseVertices_; }
  // Batch in which v is removed, or -1 for a base vertex.
  int32_t batchOf(int32_t v) const { return batchOf_[size_t(v)]; }

  // Replays the collapses on the mesh connectivity.  Before each batch b is
  // applied, visit(b, levelMesh) sees the mesh of the finer level S_n on
  // which batch b's stencils are defined; a last call visit(numBatches(), ...)
  // sees the base mesh.
  void replay(const TriangleMesh& mesh,
              const std::function<void(int32_t batch, const LevelMesh& level)>& visit) const;

  bool operator==(const ProgressiveHierarchy& o) const {
    return numVertices_ == o.numVertices_ && collapses_ == o.collapses_ &&
           batchOffsets_ == o.batchOffsets_ && baseVertices_ == o.baseVertices_;
  }

  // Collapses grouped by batch, as the simplifier or a record gives them.
  // targetIndex: per collapse, the target's position in the removed vertex's
  // ascending neighbour list at its level (what the record stores).
  struct Result {
    std::vector<Collapse> collapses;
    std::vector<int32_t> batchOffsets{0};
    std::vector<uint32_t> targetIndex;
  };
  static ProgressiveHierarchy fromCollapses(int32_t numVertices, Result result);

private:

  int32_t numVertices_ = 0;
  std::vector<Collapse> collapses_;      // grouped by batch, ascending vertex in a batch
  std::vector<int32_t> batchOffsets_{0}; // numBatches + 1 entries into collapses_
  std::vector<int32_t> baseVertices_;    // ascending
  std::vector<int32_t> batchOf_;
  std::vector<uint32_t> targetIndex_;
};

} // namespace awc
