#include "MeshFixtures.h"

#include "awc/Error.h"
#include "mesh/LevelMesh.h"
#include "awc/TriangleMesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <string>

using awc::PolygonCells;
using awc::TriangleMesh;
using awc_test::PolyMesh;

namespace {

PolygonCells cellsOf(std::initializer_list<std::initializer_list<int64_t>> polys) {
  PolygonCells c;
  for (auto& p : polys) {
    c.connectivity.insert(c.connectivity.end(), p.begin(), p.end());
    c.offsets.push_back(int64_t(c.connectivity.size()));
  }
  return c;
}

// Expects fn to throw awc::Error whose message contains every fragment.
template <class F>
void expectError(F fn, std::initializer_list<const char*> fragments) {
  try {
    fn();
    FAIL() << "no awc::Error thrown";
  } catch (const awc::Error& e) {
    for (const char* f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

const std::vector<double> kSquare = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0, 2, 1, 0};

} // namespace

TEST(TriangleMesh, QuadsAreSplitAndMappedBackToTheirCells) {
  PolyMesh g = awc_test::clothGrid(5, 4, true);
  TriangleMesh m = g.triangulate();
  EXPECT_EQ(m.numVertices(), 20);
  EXPECT_EQ(m.numTriangles(), 2 * 4 * 3);
  for (int32_t t = 0; t < m.numTriangles(); ++t) {
    const int64_t c = m.triangleToCell()[size_t(t)];
    EXPECT_EQ(c, t / 2);
    // Each triangle's vertices belong to its cell.
    for (int s = 0; s < 3; ++s) {
      const int64_t x = m.triangles()[size_t(3 * t + s)];
      bool found = false;
      for (int64_t k = g.cells.offsets[size_t(c)]; k < g.cells.offsets[size_t(c) + 1]; ++k)
        found |= g.cells.connectivity[size_t(k)] == x;
      EXPECT_TRUE(found);
    }
  }
  EXPECT_EQ(m.diagnostics().boundaryVertices, 2 * (5 + 4) - 4);
  EXPECT_EQ(m.diagnostics().components, 1);
}

TEST(TriangleMesh, PolygonsAreFanTriangulated) {
  const std::vector<double> p = {0, 0, 0, 1, 0, 0, 1.5, 1, 0, 0.5, 1.5, 0, -0.5, 1, 0};
  TriangleMesh m = TriangleMesh::fromPolygons(p.data(), 5, cellsOf({{0, 1, 2, 3, 4}}));
  EXPECT_EQ(m.numTriangles(), 3);
  for (int64_t c : m.triangleToCell()) EXPECT_EQ(c, 0);
}

TEST(TriangleMesh, CountsComponentsOfAMultiComponentMesh) {
  TriangleMesh m = awc_test::multiComponentMesh().triangulate();
  EXPECT_EQ(m.diagnostics().components, 3);
  EXPECT_TRUE(awc::LevelMesh(m).isManifold());
}

TEST(TriangleMesh, InconsistentOrientationIsRepaired) {
  PolyMesh g = awc_test::clothGrid(6, 6, false);
  // Flip every third triangle.
  for (size_t c = 0; c + 1 < g.cells.offsets.size(); c += 3)
    std::swap(g.cells.connectivity[size_t(g.cells.offsets[c]) + 1], g.cells.connectivity[size_t(g.cells.offsets[c]) + 2]);
  TriangleMesh m = g.triangulate();
  EXPECT_GT(m.diagnostics().reorientedTriangles, 0);
  EXPECT_TRUE(awc::LevelMesh(m).isManifold());
}

TEST(TriangleMesh, RefusesNonFiniteCoordinates) {
  std::vector<double> p = kSquare;
  p[3 * 2 + 1] = std::nan("");
  expectError([&] { TriangleMesh::fromPolygons(p.data(), 6, cellsOf({{0, 1, 2, 3}})); }, {"vertex 2", "non-finite"});
  p[3 * 2 + 1] = INFINITY;
  expectError([&] { TriangleMesh::fromPolygons(p.data(), 6, cellsOf({{0, 1, 2, 3}})); }, {"vertex 2", "non-finite"});
}

TEST(TriangleMesh, RefusesOutOfRangeIndicesAndShortCells) {
  expectError([&] { TriangleMesh::fromPolygons(kSquare.data(), 6, cellsOf({{0, 1, 2}, {0, 2, 9}})); },
              {"cell 1", "vertex 9", "6 points"});
  expectError([&] { TriangleMesh::fromPolygons(kSquare.data(), 6, cellsOf({{0, 1, 2}, {0, -1, 2}})); }, {"cell 1"});
  expectError([&] { TriangleMesh::fromPolygons(kSquare.data(), 6, cellsOf({{0, 1, 2}, {2, 3}})); },
              {"cell 1", "2 vertices"});
  expectError([&] { TriangleMesh::fromPolygons(kSquare.data(), 0, cellsOf({{0, 1, 2}})); }, {"no points"});
  expectError([&] { TriangleMesh::fromPolygons(kSquare.data(), 6, PolygonCells{}); }, {"no polygon cells"});
  PolygonCells bad = cellsOf({{0, 1, 2}});
  bad.offsets.back() = 7;
  expectError([&] { TriangleMesh::fromPolygons(kSquare.data(), 6, bad); }, {"offsets"});
}

TEST(TriangleMesh, RefusesNonManifoldEdges) {
  // Three triangles on edge (0, 1).
  const std::vector<double> p = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1};
  expectError([&] { TriangleMesh::fromPolygons(p.data(), 5, cellsOf({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}})); },
              {"non-manifold edge (0, 1)", "3 triangles", "cells 0, 1, 2"});
}

TEST(TriangleMesh, RefusesNonOrientableSurfaces) {
  // Moebius strip: 6 quads in a ring with a half twist.
  const int n = 6;
  std::vector<double> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, tw = a / 2;
    for (int s = -1; s <= 1; s += 2) {
      const double r = 2 + 0.5 * s * std::cos(tw);
      p.insert(p.end(), {r * std::cos(a), r * std::sin(a), 0.5 * s * std::sin(tw)});
    }
  }
  PolygonCells c;
  for (int i = 0; i < n; ++i) {
    const int64_t a0 = 2 * i, a1 = 2 * i + 1;
    int64_t b0 = 2 * ((i + 1) % n), b1 = b0 + 1;
    if (i == n - 1) std::swap(b0, b1);  // the twist
    c.connectivity.insert(c.connectivity.end(), {a0, b0, b1, a1});
    c.offsets.push_back(int64_t(c.connectivity.size()));
  }
  expectError([&] { TriangleMesh::fromPolygons(p.data(), 2 * n, c); }, {"not orientable"});
}

TEST(TriangleMesh, SkipsDegenerateAndRepeatedTriangles) {
  TriangleMesh m = TriangleMesh::fromPolygons(kSquare.data(), 6,
                                              cellsOf({{0, 1, 2}, {0, 2, 3}, {1, 1, 2}, {2, 0, 1}, {1, 4, 5, 2}}));
  EXPECT_EQ(m.diagnostics().skippedDegenerateTriangles, 1);
  EXPECT_EQ(m.diagnostics().skippedDuplicateTriangles, 1);
  EXPECT_EQ(m.numTriangles(), 4);
  expectError([&] { TriangleMesh::fromPolygons(kSquare.data(), 6, cellsOf({{1, 1, 2}})); }, {"degenerate"});
}

TEST(TriangleMesh, FlagsIsolatedAndBowTieVertices) {
  // Two triangles touching only at vertex 0, and vertex 5 in no cell.
  const std::vector<double> p = {0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0, 5, 5, 5};
  TriangleMesh m = TriangleMesh::fromPolygons(p.data(), 6, cellsOf({{0, 1, 2}, {0, 3, 4}}));
  EXPECT_TRUE(m.vertexFlags()[0] & awc::kNonManifold);
  EXPECT_TRUE(m.vertexFlags()[5] & awc::kIsolated);
  EXPECT_EQ(m.vertexComponent()[5], -1);
  EXPECT_EQ(m.diagnostics().isolatedVertices, 1);
  EXPECT_EQ(m.diagnostics().nonManifoldVertices, 1);
}

// The distinct ids of a cell array, which bounds what a file's point count
// may make a reader allocate: ids within 64 x the connectivity's length are
// counted in a bitmap, any others (forged cells: negative or huge) sorted.
// Both must give the distinct count, repeats and word edges included.
TEST(TriangleMesh, CountsTheDistinctVerticesCellsUse) {
  auto count = [](std::vector<int64_t> ids) {
    PolygonCells c;
    c.connectivity = ids;
    for (size_t k = 3; k <= ids.size(); k += 3) c.offsets.push_back(int64_t(k));
    return awc::countUsedVertices(c);
  };
  auto distinct = [](std::vector<int64_t> ids) {
    std::sort(ids.begin(), ids.end());
    return int64_t(std::unique(ids.begin(), ids.end()) - ids.begin());
  };
  std::vector<int64_t> ids;
  uint64_t h = 7;
  for (int k = 0; k < 3000; ++k) {
    h = h * 6364136223846793005ull + 1442695040888963407ull;
    ids.push_back(int64_t((h >> 33) % 5000));  // repeats, and words 0..78 of the bitmap
  }
  for (int64_t edge : {0, 63, 64, 127, 128, 4999}) ids.insert(ids.end(), {edge, edge, edge});
  EXPECT_EQ(count(ids), distinct(ids));
  std::vector<int64_t> huge = ids;
  huge.insert(huge.end(), {int64_t(1) << 40, int64_t(1) << 40, 5});  // beyond the bitmap: sorted
  EXPECT_EQ(count(huge), distinct(huge));
  std::vector<int64_t> negative = ids;
  negative.insert(negative.end(), {-1, -1, -7});
  EXPECT_EQ(count(negative), distinct(negative));
  EXPECT_EQ(count({}), 0);
}
