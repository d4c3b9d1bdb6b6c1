#include "MeshFixtures.h"

#include "awc/Error.h"
#include "container/ByteStream.h"
#include "entropy/Zstd.h"
#include "mesh/HierarchyRecordCoder.h"
#include "mesh/LevelMesh.h"
#include "mesh/LevelRings.h"
#include "awc/ProgressiveHierarchy.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <set>

using awc::LevelMesh;
using awc::ProgressiveHierarchy;
using awc::TriangleMesh;

namespace {

struct Case {
  const char* name;
  awc_test::PolyMesh mesh;
};

std::vector<Case> cases() {
  return {{"cloth quads", awc_test::clothGrid(40, 30, true, 0.25)},
          {"cloth triangles", awc_test::clothGrid(33, 33, false, 0.0, 0.3)},
          {"sphere", awc_test::icosphere(4)},
          {"three components", awc_test::multiComponentMesh()}};
}

double normalTurnCos(const double* p, const std::array<int32_t, 3>& before, const std::array<int32_t, 3>& after) {
  auto normal = [&](const std::array<int32_t, 3>& t, double n[3]) {
    const double* a = p + 3 * t[0];
    const double* b = p + 3 * t[1];
    const double* c = p + 3 * t[2];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = u[1] * w[2] - u[2] * w[1], n[1] = u[2] * w[0] - u[0] * w[2], n[2] = u[0] * w[1] - u[1] * w[0];
  };
  double n0[3], n1[3];
  normal(before, n0);
  normal(after, n1);
  return (n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2]) /
         std::sqrt((n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]) * (n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2]));
}

// Every array of two LevelRings equal (the decoder's and the encoder's).
void expectSameRings(const awc::LevelRings& a, const awc::LevelRings& b) {
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.ring, b.ring);
  EXPECT_EQ(a.across, b.across);
  EXPECT_EQ(a.hinge, b.hinge);
  EXPECT_EQ(a.triangleCode, b.triangleCode);
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.boundaryEnds, b.boundaryEnds);
  EXPECT_EQ(a.baseTriangleOffsets, b.baseTriangleOffsets);
  EXPECT_EQ(a.baseTriangles, b.baseTriangles);
}

} // namespace

TEST(ProgressiveHierarchy, EveryNonBaseVertexIsRemovedExactlyOnce) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    TriangleMesh m = c.mesh.triangulate();
    ProgressiveHierarchy h = ProgressiveHierarchy::build(m);
    std::vector<int> seen(size_t(m.numVertices()), 0);
    for (const auto& col : h.collapses()) ++seen[size_t(col.vertex)];
    for (int32_t v : h.baseVertices()) seen[size_t(v)] += 10;
    for (int32_t v = 0; v < m.numVertices(); ++v) {
      ASSERT_TRUE(seen[size_t(v)] == 1 || seen[size_t(v)] == 10) << "vertex " << v;
      EXPECT_EQ(h.batchOf(v) < 0, seen[size_t(v)] == 10);
    }
    EXPECT_GT(h.numBatches(), 5);
    // Simplification goes down to a small base mesh per component.
    EXPECT_LE(int(h.baseVertices().size()), 30 * m.diagnostics().components) << h.baseVertices().size();
  }
}

TEST(ProgressiveHierarchy, EveryLevelIsManifoldAndBatchesAreIndependent) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    TriangleMesh m = c.mesh.triangulate();
    ProgressiveHierarchy h = ProgressiveHierarchy::build(m);
    const double* p = m.positions().data();
    std::vector<int32_t> nb, mark(size_t(m.numVertices()), -1);
    int levels = 0;
    h.replay(m, [&](int32_t b, const LevelMesh& level) {
      ++levels;
      ASSERT_TRUE(level.isManifold()) << "level before batch " << b;
      if (b == h.numBatches()) return;
      for (int32_t i = h.batchOffsets()[size_t(b)]; i < h.batchOffsets()[size_t(b) + 1]; ++i) {
        const auto col = h.collapses()[size_t(i)];
        ASSERT_TRUE(level.canCollapse(col.vertex, col.target));
        // Closed one-rings of one batch are disjoint.
        level.sortedNeighbours(col.vertex, nb);
        nb.push_back(col.vertex);
        for (int32_t x : nb) {
          ASSERT_NE(mark[size_t(x)], b) << "vertex " << x << " in two regions of batch " << b;
          mark[size_t(x)] = b;
        }
        // Boundary vertices move only along the boundary.
        if (level.isBoundaryVertex(col.vertex)) {
          int32_t o[2];
          EXPECT_EQ(level.opposite(col.vertex, col.target, o), 1);
        }
        // No triangle normal flips in M_par.
        for (int32_t t : level.trianglesOf(col.vertex)) {
          auto tr = level.triangle(t);
          if (tr[0] == col.target || tr[1] == col.target || tr[2] == col.target) continue;
          auto moved = tr;
          for (auto& x : moved)
            if (x == col.vertex) x = col.target;
          EXPECT_GT(normalTurnCos(p, tr, moved), 0.0);
        }
      }
    });
    EXPECT_EQ(levels, h.numBatches() + 1);
  }
}

TEST(ProgressiveHierarchy, RecordRoundTripGivesTheIdenticalHierarchy) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    TriangleMesh m = c.mesh.triangulate();
    ProgressiveHierarchy h = ProgressiveHierarchy::build(m);
    const auto bytes = h.serialize();
    ProgressiveHierarchy r = ProgressiveHierarchy::deserialize(bytes.data(), bytes.size(), m);
    EXPECT_TRUE(r == h);
    EXPECT_EQ(r.serialize(), bytes);
    // A few bits per removed vertex.
    EXPECT_LT(8.0 * double(bytes.size()) / double(h.collapses().size()), 12.0);
  }
}

// The rings the decoder records while validating a record are the
// encoder's (one replay of the built hierarchy), and each says what the
// level itself says: ring, the vertex across each ring edge, v's triangles.
TEST(ProgressiveHierarchy, RecordedRingsAreTheLevelsRings) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    TriangleMesh m = c.mesh.triangulate();
    ProgressiveHierarchy h = ProgressiveHierarchy::build(m);
    const auto bytes = h.serialize();
    awc::LevelRings fromRecord;
    ProgressiveHierarchy r = ProgressiveHierarchy::deserialize(bytes.data(), bytes.size(), m, &fromRecord);
    const awc::LevelRings fromReplay = awc::LevelRings::build(m, h);
    expectSameRings(fromRecord, fromReplay);
    ASSERT_EQ(fromRecord.numCollapses(), h.collapses().size());
    int64_t hinges = 0, boundaries = 0;
    h.replay(m, [&](int32_t b, const LevelMesh& level) {
      if (b == h.numBatches()) return;
      std::vector<int32_t> ring;
      for (int32_t i = h.batchOffsets()[size_t(b)]; i < h.batchOffsets()[size_t(b) + 1]; ++i) {
        const int32_t v = h.collapses()[size_t(i)].vertex;
        bool open = false;
        ASSERT_TRUE(level.orderedRing(v, ring, open));
        const size_t k0 = size_t(fromRecord.offsets[size_t(i)]), n = ring.size();
        ASSERT_EQ(size_t(fromRecord.ringSize(size_t(i))), n);
        EXPECT_EQ(fromRecord.boundary(size_t(i)), open);
        EXPECT_TRUE(fromRecord.manifold(size_t(i)));
        boundaries += open;
        for (size_t k = 0; k < n; ++k) {
          EXPECT_EQ(fromRecord.ring[k0 + k], ring[k]);
          int32_t o[2];
          const bool edge = !open || k + 1 < n;
          const int32_t count = edge ? level.opposite(ring[k], ring[(k + 1) % n], o) : 0;
          EXPECT_EQ(fromRecord.across[k0 + k], count == 2 ? (o[0] == v ? o[1] : o[0]) : -1);
          // A hinge: one triangle runs the edge each way.
          int32_t forward = 0, backward = 0;
          for (int32_t t : edge ? level.trianglesOf(ring[k]) : LevelMesh::Triangles{nullptr, nullptr})
            for (int s = 0; s < 3; ++s) {
              const auto& tr = level.triangle(t);
              if (tr[size_t(s)] != ring[k]) continue;
              forward += tr[size_t((s + 1) % 3)] == ring[(k + 1) % n];
              backward += tr[size_t((s + 2) % 3)] == ring[(k + 1) % n];
            }
          EXPECT_EQ(fromRecord.hinge[k0 + k], forward == 1 && backward == 1);
          hinges += fromRecord.hinge[k0 + k];
        }
        // v's triangles, in the level's order and stored vertex order.
        const auto ts = level.trianglesOf(v);
        for (size_t t = 0; t < ts.size(); ++t)
          EXPECT_EQ(fromRecord.triangle(size_t(i), v, fromRecord.triangleCode[k0 + t]), level.triangle(ts[t]));
      }
    });
    EXPECT_GT(hinges, 0);
    if (std::string(c.name) != "sphere") EXPECT_GT(boundaries, 0);
    EXPECT_TRUE(r == h);
  }
}

TEST(ProgressiveHierarchy, SameInputGivesTheSameBytesWhateverTheThreadCount) {
  TriangleMesh m = awc_test::multiComponentMesh().triangulate();
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = ProgressiveHierarchy::build(m).serialize();
  omp_set_num_threads(std::max(2, threads));
  const auto many = ProgressiveHierarchy::build(m).serialize();
  const auto again = ProgressiveHierarchy::build(m).serialize();
  omp_set_num_threads(threads);
  EXPECT_EQ(one, many);
  EXPECT_EQ(many, again);
}

TEST(ProgressiveHierarchy, KeepsIsolatedAndNonManifoldVerticesInTheBase) {
  awc_test::PolyMesh g = awc_test::clothGrid(12, 12, false);
  // A second fan at the grid's corner vertex 0 (a bow-tie), and an isolated point.
  const int64_t n = g.numPoints();
  g.points.insert(g.points.end(), {-0.1, -0.05, 0, -0.05, -0.1, 0, 9, 9, 9});
  g.cells.connectivity.insert(g.cells.connectivity.end(), {0, n, n + 1});
  g.cells.offsets.push_back(int64_t(g.cells.connectivity.size()));
  TriangleMesh m = g.triangulate();
  ASSERT_TRUE(m.vertexFlags()[0] & awc::kNonManifold);
  ProgressiveHierarchy h = ProgressiveHierarchy::build(m);
  EXPECT_EQ(h.batchOf(0), -1);
  EXPECT_EQ(h.batchOf(int32_t(n + 2)), -1);
}

TEST(ProgressiveHierarchy, BadRecordsGiveErrorsNotCrashes) {
  TriangleMesh m = awc_test::clothGrid(20, 20, true, 0.2).triangulate();
  const auto bytes = ProgressiveHierarchy::build(m).serialize();
  for (size_t cut = 0; cut < bytes.size(); ++cut)
    EXPECT_THROW(ProgressiveHierarchy::deserialize(bytes.data(), cut, m), awc::Error) << "cut at " << cut;
  // Flipped bytes: either a clean error or (rarely) another valid hierarchy.
  for (size_t i = 0; i < bytes.size(); ++i) {
    auto bad = bytes;
    bad[i] ^= 0x5a;
    try {
      ProgressiveHierarchy h = ProgressiveHierarchy::deserialize(bad.data(), bad.size(), m);
      EXPECT_EQ(h.numVertices(), m.numVertices());
    } catch (const awc::Error&) {
    }
  }
  TriangleMesh other = awc_test::clothGrid(21, 20, true, 0.2).triangulate();
  try {
    ProgressiveHierarchy::deserialize(bytes.data(), bytes.size(), other);
    FAIL() << "record accepted for another mesh";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("hierarchy record"), std::string::npos);
  }
}

// A record's large batches are checked on all threads (HierarchyRecord.cpp,
// BatchCheck::parallel).  The result must be the order-by-order check's:
// the same hierarchy and rings on a valid record, and on a record whose
// large batch is wrong, that check's error for its first bad collapse.
// The encoder records the rings while it builds (no replay): they must be
// what a replay of the built hierarchy records, on a large grid (batches on
// all threads) and on meshes with boundaries and several components.
TEST(ProgressiveHierarchy, BuildRecordsTheRingsAReplayWould) {
  for (const TriangleMesh& m : {awc_test::clothGrid(200, 200, false, 0.0, 0.3).triangulate(),
                                awc_test::multiComponentMesh().triangulate(),
                                awc_test::clothGrid(40, 30, true, 0.25).triangulate()}) {
    awc::LevelRings built;
    const ProgressiveHierarchy h = ProgressiveHierarchy::build(m, {}, &built);
    EXPECT_TRUE(h == ProgressiveHierarchy::build(m)) << "recording rings changes nothing";
    expectSameRings(built, awc::LevelRings::build(m, h));
  }
}

// LevelMesh::collapseBatch runs a large batch's collapses on all threads
// (after making room in the targets' lists in order): after every batch
// the mesh must be exactly what collapsing them one by one gives, each
// vertex's triangles in the same order (the rings and stencils read them
// in that order), on a grid whose first batches take the parallel path.
TEST(ProgressiveHierarchy, BatchCollapsesOnAllThreadsGiveTheSequentialMesh) {
  TriangleMesh m = awc_test::clothGrid(320, 320, false, 0.0, 0.3).triangulate();
  ProgressiveHierarchy h = ProgressiveHierarchy::build(m);
  ASSERT_GE(size_t(h.batchOffsets()[1] - h.batchOffsets()[0]), LevelMesh::kParallelBatch);
  LevelMesh batched(m), oneByOne(m);
  for (int32_t b = 0; b < h.numBatches(); ++b) {
    const int32_t i0 = h.batchOffsets()[size_t(b)], i1 = h.batchOffsets()[size_t(b) + 1];
    batched.collapseBatch(h.collapses().data() + i0, size_t(i1 - i0));
    for (int32_t i = i0; i < i1; ++i) oneByOne.collapse(h.collapses()[size_t(i)].vertex, h.collapses()[size_t(i)].target);
    ASSERT_EQ(batched.aliveVertexCount(), oneByOne.aliveVertexCount()) << "batch " << b;
    ASSERT_TRUE(batched.listsWithinTheirRoom()) << "batch " << b;
    for (int32_t v = 0; v < m.numVertices(); ++v) {
      ASSERT_EQ(batched.alive(v), oneByOne.alive(v)) << "batch " << b << ", vertex " << v;
      const LevelMesh::Triangles x = batched.trianglesOf(v), y = oneByOne.trianglesOf(v);
      ASSERT_EQ(std::vector<int32_t>(x.begin(), x.end()), std::vector<int32_t>(y.begin(), y.end()))
          << "batch " << b << ", vertex " << v;
      for (int32_t t : x) ASSERT_EQ(batched.triangle(t), oneByOne.triangle(t)) << "batch " << b << ", triangle " << t;
    }
  }
  EXPECT_TRUE(batched.isManifold());
}

TEST(ProgressiveHierarchy, LargeBatchesCheckedOnAllThreadsGiveTheSameHierarchyRingsAndErrors) {
  TriangleMesh m = awc_test::clothGrid(200, 200, false, 0.0, 0.3).triangulate();
  ProgressiveHierarchy h = ProgressiveHierarchy::build(m);
  ASSERT_GE(h.batchOffsets()[1] - h.batchOffsets()[0], 4096) << "the first batch must be checked in parallel";
  const auto bytes = h.serialize();
  awc::LevelRings fromRecord;
  ProgressiveHierarchy r = ProgressiveHierarchy::deserialize(bytes.data(), bytes.size(), m, &fromRecord);
  EXPECT_TRUE(r == h);
  const awc::LevelRings fromReplay = awc::LevelRings::build(m, h);
  expectSameRings(fromRecord, fromReplay);
  // Both record batch 0 on all threads: check its rings against the level
  // itself too.
  const LevelMesh level0(m);
  std::vector<int32_t> ring;
  for (int32_t i = 0; i < h.batchOffsets()[1]; ++i) {
    bool open = false;
    ASSERT_TRUE(level0.orderedRing(h.collapses()[size_t(i)].vertex, ring, open));
    const std::vector<int32_t> recorded(fromRecord.ring.begin() + fromRecord.offsets[size_t(i)],
                                        fromRecord.ring.begin() + fromRecord.offsets[size_t(i) + 1]);
    ASSERT_EQ(recorded, ring) << "collapse " << i;
    ASSERT_EQ(fromRecord.boundary(size_t(i)), open) << "collapse " << i;
  }

  // The record's symbols: per vertex batch + 1, per collapse its target's
  // index among the removed vertex's sorted neighbours (HierarchyRecordCoder.h).
  const awc::RecordSymbols symbols = awc::decodeRecordSymbols(bytes.data(), bytes.size(), uint32_t(m.numVertices()), "test");
  ASSERT_EQ(bytes[0], awc::kRecordVersionRange);
  const std::vector<uint32_t>& batchOf = symbols.batchPlusOne;
  const std::vector<uint32_t>& targets = symbols.targets;
  ASSERT_EQ(targets.size(), h.collapses().size());
  auto record = [&](const std::vector<uint32_t>& batch, const std::vector<uint32_t>& target) {
    awc::RecordSymbols edited = symbols;
    edited.batchPlusOne = batch;
    edited.targets = target;
    return awc::encodeRecordSymbols(edited);
  };
  auto errorOf = [&](const std::vector<uint8_t>& rec) -> std::string {
    try {
      ProgressiveHierarchy::deserialize(rec.data(), rec.size(), m);
    } catch (const awc::Error& e) {
      return e.what();
    }
    return "";
  };
  ASSERT_EQ(errorOf(record(batchOf, targets)), "");
  // The same symbols in version 1 (formats 3 to 13: varints through zstd)
  // give the same hierarchy.
  {
    awc::ByteWriter w;
    w.varint(symbols.numVertices);
    w.varint(symbols.numBatches);
    for (uint32_t b : batchOf) w.varint(b);
    for (uint32_t t : targets) w.varint(t);
    std::vector<uint8_t> v1{awc::kRecordVersionZstd};
    const auto packed = awc::zstdPack(w.bytes());
    v1.insert(v1.end(), packed.begin(), packed.end());
    EXPECT_TRUE(ProgressiveHierarchy::deserialize(v1.data(), v1.size(), m) == h);
    EXPECT_LT(bytes.size(), v1.size()) << "version 2 should be the smaller";
    w.varint(0);  // one target too many
    v1.resize(1);
    const auto longer = awc::zstdPack(w.bytes());
    v1.insert(v1.end(), longer.begin(), longer.end());
    EXPECT_NE(errorOf(v1).find("trailing bytes"), std::string::npos) << errorOf(v1);
  }
  // A target past the neighbour list, in the middle of batch 0.
  const size_t middle = size_t(h.batchOffsets()[1]) / 2;
  auto badTarget = targets;
  badTarget[middle] = 40;
  EXPECT_NE(errorOf(record(batchOf, badTarget)).find("target index = 40 exceeds"), std::string::npos);
  // A vertex of batch 1 moved into batch 0, next to one of its collapses:
  // its target goes where its vertex sorts among batch 0's.
  const awc::Collapse late = h.collapses()[size_t(h.batchOffsets()[1])];
  auto movedBatch = batchOf;
  movedBatch[size_t(late.vertex)] = 1;
  size_t at = 0;
  for (int32_t i = 0; i < h.batchOffsets()[1]; ++i) at += h.collapses()[size_t(i)].vertex < late.vertex;
  auto movedTargets = targets;
  movedTargets.erase(movedTargets.begin() + h.batchOffsets()[1]);
  movedTargets.insert(movedTargets.begin() + std::ptrdiff_t(at), 0);
  const std::string moved = errorOf(record(movedBatch, movedTargets));
  EXPECT_NE(moved.find("in batch 0"), std::string::npos) << moved;
  EXPECT_TRUE(moved.find("overlaps another collapse") != std::string::npos ||
              moved.find("invalid collapse") != std::string::npos)
      << moved;
  // The first bad collapse in batch order (increasing vertex) is the one
  // named: the collapses before the moved vertex's are the valid record's,
  // so it is the moved vertex's or a later one that it overlaps.
  const size_t named = moved.find("vertex ");
  ASSERT_NE(named, std::string::npos);
  EXPECT_GE(std::stoll(moved.substr(named + 7)), int64_t(late.vertex)) << moved;
}
