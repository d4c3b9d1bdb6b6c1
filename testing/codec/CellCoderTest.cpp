// The cells coder (format 9): exact round trips whatever the order of cells
// and of their vertices, few bits where the order follows the surface, and
// clear errors on corrupt data.
#include "MeshFixtures.h"

#include "awc/Error.h"
#include "entropy/CellCoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include <sys/resource.h>

using awc::PolygonCells;
using awc_test::PolyMesh;

namespace {

PolygonCells permuted(const PolygonCells& c, const std::vector<int64_t>& order) {
  PolygonCells out;
  for (int64_t k : order) {
    out.connectivity.insert(out.connectivity.end(), c.connectivity.begin() + c.offsets[size_t(k)],
                            c.connectivity.begin() + c.offsets[size_t(k) + 1]);
    out.offsets.push_back(int64_t(out.connectivity.size()));
  }
  return out;
}

// The cells in a random order, each turned by a random rotation, some
// reversed (an inconsistently oriented mesh).
PolygonCells scrambled(const PolygonCells& c, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<int64_t> order(size_t(c.numCells()));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  PolygonCells out = permuted(c, order);
  for (int64_t k = 0; k < out.numCells(); ++k) {
    auto b = out.connectivity.begin() + out.offsets[size_t(k)], e = out.connectivity.begin() + out.offsets[size_t(k) + 1];
    std::rotate(b, b + int64_t(rng() % uint32_t(e - b)), e);
    if (rng() % 5 == 0) std::reverse(b, e);
  }
  return out;
}

int64_t pointsOf(const PolygonCells& c) {
  return c.connectivity.empty() ? 0 : *std::max_element(c.connectivity.begin(), c.connectivity.end()) + 1;
}

void expectRoundTrip(const PolygonCells& c, const std::string& what) {
  const std::vector<uint8_t> bytes = awc::encodeCells(c);
  const PolygonCells d = awc::decodeCells(bytes.data(), bytes.size(), pointsOf(c), c.numCells(), what);
  EXPECT_EQ(d.offsets, c.offsets) << what;
  EXPECT_EQ(d.connectivity, c.connectivity) << what;
}

double bitsPerVertex(const PolygonCells& c) {
  return 8.0 * double(awc::encodeCells(c).size()) / double(pointsOf(c));
}

std::string errorOf(const std::vector<uint8_t>& bytes, size_t size, int64_t numPoints, int64_t numCells) {
  try {
    awc::decodeCells(bytes.data(), size, numPoints, numCells, "test");
  } catch (const awc::Error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(CellCoder, RoundTripsCellsInAnyOrderExactly) {
  const std::vector<std::pair<std::string, PolyMesh>> meshes = {
      {"triangle grid", awc_test::clothGrid(20, 15, false)},
      {"quad grid", awc_test::clothGrid(20, 15, true)},
      {"sphere", awc_test::icosphere(3)},
      {"components", awc_test::multiComponentMesh()},
  };
  for (const auto& [name, mesh] : meshes) {
    expectRoundTrip(mesh.cells, name);
    for (unsigned seed : {1u, 2u, 3u}) expectRoundTrip(scrambled(mesh.cells, seed), name + " scrambled");
  }
  // Polygons of mixed sizes, a repeated vertex, cells that skip the lowest
  // ids and a vertex used by many cells (more open edges than are kept).
  PolygonCells odd;
  auto add = [&](std::vector<int64_t> v) {
    odd.connectivity.insert(odd.connectivity.end(), v.begin(), v.end());
    odd.offsets.push_back(int64_t(odd.connectivity.size()));
  };
  add({9, 10, 11, 12, 13});
  add({9, 9, 14});
  for (int64_t k = 0; k < 12; ++k) add({0, 20 + k, 21 + k});
  add({5, 4, 3, 2, 1, 40, 41});
  add({21, 20, 0});
  expectRoundTrip(odd, "mixed polygons");
}

TEST(CellCoder, CellsThatFollowTheSurfaceCostFewBits) {
  // Row by row, as simulations write a cloth: the open edges predict most
  // indices.  Format 8's coder (recent vertices and deltas alone) spent 9.3
  // bits per vertex on such a 128 x 128 cloth.
  const PolyMesh grid = awc_test::clothGrid(128, 128, false);
  const double ordered = bitsPerVertex(grid.cells);
  EXPECT_LT(ordered, 6.5);
  // In no order at all a cell still shares edges with earlier ones, but its
  // first vertex is anywhere: far more bits, yet fewer than the indices'
  // own (3 x 14 bits per triangle, 2 triangles per vertex).
  const double shuffled = bitsPerVertex(scrambled(grid.cells, 7));
  EXPECT_GT(shuffled, 3 * ordered);
  EXPECT_LT(shuffled, 0.75 * 2 * 3 * std::log2(double(pointsOf(grid.cells))));
}

TEST(CellCoder, CorruptCellsAreRefusedWithTheirReason) {
  const PolyMesh mesh = awc_test::icosphere(2);
  const std::vector<uint8_t> bytes = awc::encodeCells(mesh.cells);
  const int64_t V = pointsOf(mesh.cells), C = mesh.cells.numCells();
  EXPECT_EQ(errorOf(bytes, bytes.size(), V, C), "");
  // Cut short: every prefix is refused, none decodes to other cells.
  for (size_t n = 0; n + 1 < bytes.size(); n += 7)
    EXPECT_NE(errorOf(bytes, n, V, C).find("test: cells"), std::string::npos) << n;
  // Fewer points than the cells use.
  EXPECT_NE(errorOf(bytes, bytes.size(), V - 5, C).find("of " + std::to_string(V - 5)), std::string::npos);
  // A point count no data of this size could use is refused before the
  // per-point tables are allocated.
  const std::string huge = errorOf(bytes, 8, int64_t(1) << 30, C);
  EXPECT_NE(huge.find("cannot use 1073741824 points"), std::string::npos) << huge;
  // A point count the data could hold but no real cells would (2^30 points
  // for 2.2 MB of noise): refused, and its per-point tables (32 GB if
  // written) cost only what the decoded cells touch.
  {
    std::mt19937 rng(5);
    std::vector<uint8_t> noise(size_t(2200) << 10);
    for (uint8_t& b : noise) b = uint8_t(rng());
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    const std::string m = errorOf(noise, noise.size(), (int64_t(1) << 30) - 5, 1000);
    getrusage(RUSAGE_SELF, &after);
    EXPECT_NE(m.find("test: cells"), std::string::npos) << m;
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256L << 10) << "KiB more at peak";
  }
  // Flipped bytes never crash and never read past the data.
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::vector<uint8_t> bad = bytes;
    bad[i] ^= 0x5a;
    try {
      const PolygonCells d = awc::decodeCells(bad.data(), bad.size(), V, C, "test");
      for (int64_t x : d.connectivity) ASSERT_TRUE(x >= 0 && x < V);
    } catch (const awc::Error& e) {
      EXPECT_NE(std::string(e.what()).find("test: cells"), std::string::npos) << e.what();
    }
  }
}
