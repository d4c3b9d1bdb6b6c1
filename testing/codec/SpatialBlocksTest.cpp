// Spatial blocks (formats 8 and 9): a mesh cut into blocks, each its own stream.
// A serial read gives back the user's mesh (points, cells in their order,
// arrays) within the whole file's bounds; every block decodes alone; a seam
// point decodes to one position in every block at every budget (no cracks);
// damaged blocked files and what blocks cannot hold are refused by name.
#include "ArrayFixtures.h"
#include "SequenceFixtures.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"
#include "blocks/SpatialPartition.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

namespace {

using awc_test::Sequence;

struct Written {
  std::string path;
  awc::EncoderStats stats;
};

// The waving cloth with a point array (Float32 heights), an integer cell
// array, written with `blocks` blocks at an RMSE target.
Written write(const awc_test::TempDir& dir, const Sequence& s, int blocks, const std::string& name,
              awc::RateMode mode = awc::RateMode::RelativeRmse) {
  awc::EncoderOptions o;
  o.rateMode = mode;
  o.targetError = 2e-4;
  o.bitsPerVertex = 6;
  o.blocks = blocks;
  const std::vector<awc::FieldInfo> fields = {
    {"Height", awc::Association::Point, awc::ValueType::Float32, 1, {}},
    {"Label", awc::Association::Cell, awc::ValueType::Int32, 1, {}}};
  awc::Encoder e;
  Written w{dir.file(name), {}};
  e.open(w.path, s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o, fields);
  for (size_t f = 0; f < s.frames.size(); ++f) {
    std::vector<float> height;
    for (int64_t v = 0; v < s.mesh.numPoints(); ++v) height.push_back(float(s.frames[f][3 * size_t(v) + 2]));
    std::vector<int32_t> label;
    for (int64_t c = 0; c < s.mesh.cells.numCells(); ++c) label.push_back(int32_t(7 * c + int64_t(f)));
    e.addFrame(s.times[f], s.frames[f].data(),
               {awc_test::makeArray("Height", awc::Association::Point, awc::ValueType::Float32, 1, height),
                awc_test::makeArray("Label", awc::Association::Cell, awc::ValueType::Int32, 1, label)});
  }
  w.stats = e.finish();
  return w;
}

TEST(SpatialBlocks, PartitionCoversTheMeshInBalancedBlocks) {
  const Sequence s = awc_test::wavingCloth(40, 30, 1);
  const awc::SpatialPartition p = awc::partitionCells(s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, 3);
  ASSERT_EQ(p.numBlocks(), 3);
  std::vector<int> cellBlocks(size_t(s.mesh.cells.numCells()), 0);
  std::set<int64_t> points;
  for (int b = 0; b < 3; ++b) {
    const auto& cells = p.cellIds[size_t(b)];
    EXPECT_NEAR(double(cells.size()), s.mesh.cells.numCells() / 3.0, 2.0);
    EXPECT_TRUE(std::is_sorted(p.pointIds[size_t(b)].begin(), p.pointIds[size_t(b)].end()));
    for (int64_t c : cells) ++cellBlocks[size_t(c)];
    points.insert(p.pointIds[size_t(b)].begin(), p.pointIds[size_t(b)].end());
  }
  EXPECT_TRUE(std::all_of(cellBlocks.begin(), cellBlocks.end(), [](int n) { return n == 1; }));
  EXPECT_EQ(int64_t(points.size()), s.mesh.numPoints());
  // Compact blocks of a 40 x 30 grid: two seams, each about three grid
  // lines wide with the halos (the cut's line and a ring of cells on each
  // side), not scattered cells.
  EXPECT_GT(p.seamPoints.size(), 0u);
  EXPECT_LT(p.seamPoints.size(), 2u * 3u * 40u);
  // A halo cell is another block's, and touches a point of the block's own cells.
  for (int b = 0; b < 3; ++b) {
    std::set<int64_t> own;
    for (int64_t c : p.cellIds[size_t(b)])
      for (int64_t q = s.mesh.cells.offsets[size_t(c)]; q < s.mesh.cells.offsets[size_t(c) + 1]; ++q)
        own.insert(s.mesh.cells.connectivity[size_t(q)]);
    EXPECT_FALSE(p.haloCellIds[size_t(b)].empty());
    for (int64_t c : p.haloCellIds[size_t(b)]) {
      EXPECT_FALSE(std::binary_search(p.cellIds[size_t(b)].begin(), p.cellIds[size_t(b)].end(), c));
      bool touches = false;
      for (int64_t q = s.mesh.cells.offsets[size_t(c)]; q < s.mesh.cells.offsets[size_t(c) + 1]; ++q)
        touches = touches || own.count(s.mesh.cells.connectivity[size_t(q)]) > 0;
      EXPECT_TRUE(touches) << "halo cell " << c << " of block " << b;
    }
  }
}

TEST(SpatialBlocks, SerialReadIsTheUsersMeshWithinTheBounds) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(40, 30, 6);
  const Written w = write(dir, s, 3, "blocked.awc");
  awc::Decoder d;
  d.open(w.path);
  EXPECT_EQ(d.formatVersion(), 14);  // format 14 (9 on) with the blocks flag in the file header
  EXPECT_EQ(d.numBlocks(), 3);
  EXPECT_EQ(d.numPoints(), s.mesh.numPoints());
  EXPECT_EQ(d.numFrames(), int64_t(s.frames.size()));
  EXPECT_EQ(d.cells().offsets, s.mesh.cells.offsets);
  EXPECT_EQ(d.cells().connectivity, s.mesh.cells.connectivity);
  // Released (as the reader does), they are gathered again from the blocks.
  d.releaseCells();
  EXPECT_EQ(d.cells().connectivity, s.mesh.cells.connectivity);
  d.releaseCells();
  EXPECT_EQ(d.times(), s.times);
  const double D = d.diagonal();
  for (int64_t i = 0; i < d.numFrames(); ++i) {
    const awc::DecodedFrame f = d.frame(i, {awc::Budget::RelativeRmse, 2e-4});
    double squares = 0, worst = 0;
    for (size_t k = 0; k < f.positions.size(); k += 3) {
      double e2 = 0;
      for (int a = 0; a < 3; ++a) e2 += std::pow(f.positions[k + size_t(a)] - s.frames[size_t(i)][k + size_t(a)], 2);
      squares += e2;
      worst = std::max(worst, std::sqrt(e2));
    }
    const double rmse = std::sqrt(squares / double(s.mesh.numPoints())) / D;
    EXPECT_LE(rmse, 2e-4 * 1.001) << "frame " << i;
    EXPECT_LE(rmse, f.rmseBound * 1.001 + 1e-12) << "frame " << i;
    EXPECT_LE(worst / D, f.maxErrorBound * 1.001 + 1e-12) << "frame " << i;
    ASSERT_EQ(f.arrays.size(), 2u);
    const std::vector<double> height = awc_test::asDoubles(f.arrays[0]);
    ASSERT_EQ(int64_t(height.size()), s.mesh.numPoints());
    for (size_t v = 0; v < height.size(); ++v)
      ASSERT_LE(std::fabs(height[v] - double(float(s.frames[size_t(i)][3 * v + 2]))), f.fieldReports[0].maxErrorBound * 1.0001)
        << "frame " << i << " point " << v;
    std::vector<int32_t> label(size_t(f.arrays[1].tuples));
    std::memcpy(label.data(), f.arrays[1].bytes.data(), label.size() * 4);
    for (size_t c = 0; c < label.size(); ++c) ASSERT_EQ(label[c], int32_t(7 * int64_t(c) + i)) << "cell " << c;
  }
  EXPECT_EQ(d.cells(d.numFrames() - 1).offsets, s.mesh.cells.offsets);
  // Same input, same options: the same bytes.
  const Written again = write(dir, s, 3, "again.awc");
  EXPECT_EQ(awc_test::fileBytes(w.path), awc_test::fileBytes(again.path));
}

TEST(SpatialBlocks, BlocksDecodeAloneAndMeetWithoutCracks) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(40, 30, 5);
  const Written w = write(dir, s, 4, "blocked.awc", awc::RateMode::FixedBitsPerVertex);
  awc::Decoder whole, alone;
  whole.open(w.path);
  alone.open(w.path);
  ASSERT_EQ(whole.numBlocks(), 4);
  for (const awc::Budget budget : {awc::Budget{awc::Budget::BitsPerVertex, 1.0}, awc::Budget{awc::Budget::BitsPerVertex, 3.0},
                                   awc::Budget{}}) {
    for (int64_t i : {int64_t(4), int64_t(0), int64_t(2)}) {  // random access
      const awc::DecodedFrame f = whole.frame(i, budget);
      std::vector<std::vector<double>> at(size_t(s.mesh.numPoints()));  // every block's position of each point
      for (int64_t k = 0; k < 4; ++k) {
        awc::DecodedFrame b;
        alone.blockFrame(k, i, budget, b);
        const std::vector<int64_t>& ids = alone.blockPointIds(k);
        ASSERT_EQ(b.positions.size(), 3 * ids.size());
        ASSERT_EQ(alone.blockCells(k).numCells(), int64_t(alone.blockCellIds(k).size()));
        for (size_t v = 0; v < ids.size(); ++v) at[size_t(ids[v])].insert(at[size_t(ids[v])].end(), &b.positions[3 * v], &b.positions[3 * v + 3]);
      }
      int seams = 0;
      for (size_t v = 0; v < at.size(); ++v) {
        ASSERT_GE(at[v].size(), 3u);
        for (size_t c = 3; c < at[v].size(); ++c) ASSERT_EQ(at[v][c], at[v][c % 3]) << "a crack at point " << v;
        if (at[v].size() > 3) {
          ++seams;
          for (int a = 0; a < 3; ++a) ASSERT_EQ(at[v][size_t(a)], s.frames[size_t(i)][3 * v + size_t(a)]) << "seam point " << v << " not exact";
        }
        // The serial read is the blocks' read.
        for (int a = 0; a < 3; ++a) ASSERT_EQ(f.positions[3 * v + size_t(a)], at[v][size_t(a)]);
      }
      EXPECT_GT(seams, 0);
    }
  }
}

TEST(SpatialBlocks, APieceOfBlocksIsTheirPointsOnceWithTheUsersIds) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(40, 30, 3);
  const Written w = write(dir, s, 3, "blocked.awc");
  awc::Decoder d;
  d.open(w.path);
  const awc::DecodedFrame whole = d.frame(2, {awc::Budget::BitsPerVertex, 2.0});
  awc::Decoder::PieceLayout layout;
  awc::DecodedFrame piece;
  const awc::PolygonCells& userCells = d.cells();
  // Block k's own cells, and the points they use.
  const auto ownCells = [&](int64_t k) {
    const auto& ids = d.blockCellIds(k);
    return std::vector<int64_t>(ids.begin(), ids.begin() + d.blockOwnCells(k));
  };
  const auto pointsOf = [&](const std::vector<int64_t>& cells) {
    std::set<int64_t> points;
    for (int64_t c : cells)
      for (int64_t q = userCells.offsets[size_t(c)]; q < userCells.offsets[size_t(c) + 1]; ++q)
        points.insert(userCells.connectivity[size_t(q)]);
    return points;
  };
  for (const auto& [first, last] : {std::pair<int64_t, int64_t>{0, 2}, {2, 3}, {0, 3}}) {
    d.piece(first, last, 0, 2, {awc::Budget::BitsPerVertex, 2.0}, layout, piece);
    std::vector<int64_t> cells;
    for (int64_t k = first; k < last; ++k) {
      const std::vector<int64_t> own = ownCells(k);
      cells.insert(cells.end(), own.begin(), own.end());
    }
    const std::set<int64_t> expected = pointsOf(cells);
    ASSERT_EQ(std::vector<int64_t>(expected.begin(), expected.end()), layout.pointIds);
    ASSERT_EQ(layout.cellIds, cells);
    ASSERT_EQ(piece.positions.size(), 3 * layout.pointIds.size());
    // The serial read's positions (seams exact, interiors the blocks' own),
    // cells by their user ids, and the point array on the piece's points.
    for (size_t v = 0; v < layout.pointIds.size(); ++v)
      for (int a = 0; a < 3; ++a)
        ASSERT_EQ(piece.positions[3 * v + size_t(a)], whole.positions[3 * size_t(layout.pointIds[v]) + size_t(a)]);
    const awc::PolygonCells& user = userCells;
    for (size_t c = 0; c < layout.cellIds.size(); ++c) {
      const int64_t u = layout.cellIds[c];
      ASSERT_EQ(layout.cells.offsets[c + 1] - layout.cells.offsets[c], user.offsets[size_t(u) + 1] - user.offsets[size_t(u)]);
      for (int64_t q = 0; q < layout.cells.offsets[c + 1] - layout.cells.offsets[c]; ++q)
        ASSERT_EQ(layout.pointIds[size_t(layout.cells.connectivity[size_t(layout.cells.offsets[c] + q)])],
                  user.connectivity[size_t(user.offsets[size_t(u)] + q)]);
    }
    ASSERT_EQ(piece.arrays[0].tuples, int64_t(layout.pointIds.size()));
    ASSERT_EQ(piece.arrays[1].tuples, int64_t(layout.cellIds.size()));
  }
  EXPECT_NE(awc_test::errorOf([&] { d.piece(2, 5, 0, 0, {}, layout, piece); }), "");

  // One ghost ring around block 0: every cell of another block that shares
  // a point with block 0's cells, flagged, and their points; a ghost point
  // is one block 0 does not own.
  d.piece(0, 1, 1, 2, {awc::Budget::BitsPerVertex, 2.0}, layout, piece);
  const std::vector<int64_t> own0 = ownCells(0);
  const std::set<int64_t> ownPoints = pointsOf(own0);
  std::set<int64_t> ring;
  for (int64_t c = 0; c < userCells.numCells(); ++c) {
    if (std::binary_search(own0.begin(), own0.end(), c)) continue;
    for (int64_t q = userCells.offsets[size_t(c)]; q < userCells.offsets[size_t(c) + 1]; ++q)
      if (ownPoints.count(userCells.connectivity[size_t(q)])) ring.insert(c);
  }
  ASSERT_GT(ring.size(), 0u);
  std::set<int64_t> ghosts;
  for (size_t c = 0; c < layout.cellIds.size(); ++c) {
    const bool ownCell = std::binary_search(own0.begin(), own0.end(), layout.cellIds[c]);
    ASSERT_EQ(layout.ghostCell[c], ownCell ? 0 : 1) << "cell " << layout.cellIds[c];
    if (!ownCell) ghosts.insert(layout.cellIds[c]);
  }
  EXPECT_EQ(ghosts, ring);
  ASSERT_EQ(layout.ghostPoint.size(), layout.pointIds.size());
  for (size_t v = 0; v < layout.pointIds.size(); ++v) {
    for (int a = 0; a < 3; ++a)
      ASSERT_EQ(piece.positions[3 * v + size_t(a)], whole.positions[3 * size_t(layout.pointIds[v]) + size_t(a)]);
    if (!ownPoints.count(layout.pointIds[v])) ASSERT_EQ(layout.ghostPoint[v], 1) << "point " << layout.pointIds[v];
  }
  ASSERT_EQ(piece.arrays[1].tuples, int64_t(layout.cellIds.size()));
}

// Two ghost levels and more: the cells that share a point with the levels
// inside them, from the other blocks (decoded for them), exactly as a ring
// search over the user's mesh finds them; flagged, at the serial read's
// positions, with the cells' own values.
TEST(SpatialBlocks, GhostLevelsBeyondTheHaloAreTheRingsAroundThePiece) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(40, 30, 3);
  const Written w = write(dir, s, 4, "rings.awc");
  awc::Decoder d;
  d.open(w.path);
  const awc::Budget budget{awc::Budget::BitsPerVertex, 2.0};
  const awc::DecodedFrame whole = d.frame(2, budget);
  const awc::PolygonCells& user = d.cells();
  const int64_t C = user.numCells();
  // Point -> cells of the user's mesh, for the reference ring search.
  std::vector<std::vector<int64_t>> cellsOfPoint(size_t(s.mesh.numPoints()));
  for (int64_t c = 0; c < C; ++c)
    for (int64_t q = user.offsets[size_t(c)]; q < user.offsets[size_t(c) + 1]; ++q)
      cellsOfPoint[size_t(user.connectivity[size_t(q)])].push_back(c);
  awc::Decoder::PieceLayout layout;
  awc::DecodedFrame piece;
  for (const auto& [first, last] : {std::pair<int64_t, int64_t>{0, 1}, {1, 3}, {3, 4}})
    for (int levels : {1, 2, 3}) {
      std::vector<int> level(size_t(C), -1);
      std::vector<int64_t> inside;
      for (int64_t k = first; k < last; ++k)
        for (int64_t j = 0; j < d.blockOwnCells(k); ++j) {
          level[size_t(d.blockCellIds(k)[size_t(j)])] = 0;
          inside.push_back(d.blockCellIds(k)[size_t(j)]);
        }
      for (int l = 1; l <= levels; ++l) {
        std::vector<int64_t> next;
        for (int64_t c : inside)
          for (int64_t q = user.offsets[size_t(c)]; q < user.offsets[size_t(c) + 1]; ++q)
            for (int64_t n : cellsOfPoint[size_t(user.connectivity[size_t(q)])])
              if (level[size_t(n)] < 0) level[size_t(n)] = l, next.push_back(n);
        inside = next;
      }
      d.piece(first, last, levels, 2, budget, layout, piece);
      const std::string where = "blocks " + std::to_string(first) + ".." + std::to_string(last - 1) + ", " +
                                std::to_string(levels) + " levels";
      ASSERT_EQ(layout.ghostLevels, levels) << where;
      std::set<int64_t> want, got, points;
      for (int64_t c = 0; c < C; ++c)
        if (level[size_t(c)] >= 0) want.insert(c);
      ASSERT_EQ(layout.ghostCell.size(), layout.cellIds.size()) << where;
      size_t ghostCells = 0;
      for (size_t c = 0; c < layout.cellIds.size(); ++c) {
        const int64_t u = layout.cellIds[c];
        ASSERT_TRUE(got.insert(u).second) << where << ": cell " << u << " twice";
        ASSERT_EQ(layout.ghostCell[c], level[size_t(u)] > 0 ? 1 : 0) << where << ": cell " << u;
        ghostCells += layout.ghostCell[c];
        for (int64_t q = 0; q < layout.cells.offsets[c + 1] - layout.cells.offsets[c]; ++q) {
          const int64_t p = layout.pointIds[size_t(layout.cells.connectivity[size_t(layout.cells.offsets[c] + q)])];
          ASSERT_EQ(p, user.connectivity[size_t(user.offsets[size_t(u)] + q)]) << where << ": cell " << u;
          points.insert(p);
        }
        // The cell array (lossless Int32) as the serial read has it.
        int32_t a, b;
        std::memcpy(&a, &piece.arrays[1].bytes[4 * c], 4);
        std::memcpy(&b, &whole.arrays[1].bytes[4 * size_t(u)], 4);
        ASSERT_EQ(a, b) << where << ": cell " << u;
      }
      EXPECT_EQ(got, want) << where;
      EXPECT_GT(ghostCells, 0u) << where;
      ASSERT_EQ(std::vector<int64_t>(points.begin(), points.end()), layout.pointIds) << where;
      ASSERT_EQ(layout.ghostPoint.size(), layout.pointIds.size()) << where;
      for (size_t v = 0; v < layout.pointIds.size(); ++v)
        for (int a = 0; a < 3; ++a)
          ASSERT_EQ(piece.positions[3 * v + size_t(a)], whole.positions[3 * size_t(layout.pointIds[v]) + size_t(a)])
              << where << ": point " << layout.pointIds[v];
      ASSERT_EQ(piece.arrays[0].tuples, int64_t(layout.pointIds.size())) << where;
    }
  // Two levels around every block: nothing is a ghost.
  d.piece(0, 4, 2, 2, budget, layout, piece);
  EXPECT_EQ(std::count(layout.ghostCell.begin(), layout.ghostCell.end(), 1), 0);
  EXPECT_EQ(int64_t(layout.cellIds.size()), C);
}

TEST(SpatialBlocks, DamagedBlockedFilesAreRefusedByName) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(24, 20, 3);
  const Written w = write(dir, s, 2, "blocked.awc");
  const std::vector<uint8_t> good = awc_test::fileBytes(w.path);
  const std::string bad = dir.file("bad.awc");
  auto decodeAll = [&](const std::string& path) {
    awc::Decoder d;
    d.open(path);
    for (int64_t i = 0; i < d.numFrames(); ++i) d.frame(i);
    d.cells();
  };
  // Truncated anywhere: an error, never a crash, and no file left open
  // (a refused open must close what it opened).
  const auto openFiles = [] {
    size_t n = 0;
    for (auto it = std::filesystem::directory_iterator("/proc/self/fd"); it != std::filesystem::directory_iterator(); ++it) ++n;
    return n;
  };
  const size_t before = openFiles();
  for (size_t keep : {size_t(10), size_t(100), good.size() / 2, good.size() - 20, good.size() - 1}) {
    awc_test::writeFileBytes(bad, std::vector<uint8_t>(good.begin(), good.begin() + long(keep)));
    EXPECT_NE(awc_test::errorOf([&] { decodeAll(bad); }), "") << "kept " << keep;
  }
  EXPECT_EQ(openFiles(), before);
  // One flipped byte every 97: refused, or (in bytes no check covers, such as
  // an unread truncation table entry) decoded; never a crash or a hang.
  int refused = 0;
  for (size_t at = 16; at < good.size(); at += 97) {
    std::vector<uint8_t> b = good;
    b[at] ^= 0x5a;
    awc_test::writeFileBytes(bad, b);
    if (!awc_test::errorOf([&] { decodeAll(bad); }).empty()) ++refused;
  }
  EXPECT_GT(refused, 0);
  // The block table's checksum names the section.
  std::vector<uint8_t> b = good;
  b[good.size() - 16 - 4 - 10] ^= 0x01;
  awc_test::writeFileBytes(bad, b);
  EXPECT_NE(awc_test::errorOf([&] { decodeAll(bad); }).find("BLKS"), std::string::npos);

  // The file header (no checksum covers it): the blocks flag is the only
  // one; a block that claims to hold blocks would nest; a format 8 header
  // held format 7 streams, not these.
  const auto refusal = [&](size_t at, uint8_t value, size_t at2 = 0, uint8_t value2 = 0) {
    std::vector<uint8_t> h = good;
    h[at] = value;
    if (at2) h[at2] = value2;
    awc_test::writeFileBytes(bad, h);
    return awc_test::errorOf([&] { decodeAll(bad); });
  };
  ASSERT_EQ(good[12], 1);
  EXPECT_NE(refusal(12, 3).find("unknown flags"), std::string::npos);
  size_t block1 = 0;
  for (size_t at = 17; at + 8 < good.size() && !block1; ++at)
    if (std::equal(good.begin(), good.begin() + 8, good.begin() + long(at))) block1 = at;
  ASSERT_GT(block1, 16u);
  EXPECT_EQ(good[block1 + 12], 0);
  const std::string nested = refusal(block1 + 12, 1);
  EXPECT_NE(nested.find("spatial block 1"), std::string::npos) << nested;
  EXPECT_NE(nested.find("marked as holding spatial blocks"), std::string::npos) << nested;
  EXPECT_NE(refusal(8, 8).find("unknown flags"), std::string::npos);
  const std::string eight = refusal(8, 8, 12, 0);
  EXPECT_NE(eight.find("a stream of format 14 in a file of format 8"), std::string::npos) << eight;
}

TEST(SpatialBlocks, WhatBlocksCannotHoldIsRefused) {
  awc_test::TempDir dir;
  const awc_test::ChangingSequence c = awc_test::changingMesh();
  awc::EncoderOptions o;
  o.blocks = 2;
  awc::Encoder e;
  const awc_test::PolyMesh& m0 = c.meshes[size_t(c.meshOf[0])];
  e.open(dir.file("changing.awc"), c.frames[0].data(), m0.numPoints(), m0.cells, o);
  e.addFrame(c.times[0], c.frames[0].data());
  const awc_test::PolyMesh& m1 = c.meshes[1];
  const std::string why = awc_test::errorOf([&] { e.startSegment(m1.points.data(), m1.numPoints(), m1.cells); });
  EXPECT_NE(why.find("one mesh for the whole run"), std::string::npos) << why;
  awc::EncoderOptions tooMany;
  tooMany.blocks = 300;
  awc::Encoder f;
  EXPECT_NE(awc_test::errorOf([&] { f.open(dir.file("x.awc"), m0.points.data(), m0.numPoints(), m0.cells, tooMany); }), "");
  EXPECT_FALSE(std::ifstream(dir.file("changing.awc")).good());
}

// A non-finite coordinate in a blocked file's frame is refused naming the
// user's point (the whole frame is checked before it is cut; a block's own
// encoder would name its stream's vertex), whichever block holds it.
TEST(SpatialBlocks, NonFinitePointsAreRefusedByTheUsersIndex) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(16, 12, 3);
  for (const int64_t bad : {int64_t(0), s.mesh.numPoints() / 2, s.mesh.numPoints() - 1}) {
    awc::EncoderOptions o;
    o.blocks = 3;
    awc::Encoder e;
    e.open(dir.file("nan.awc"), s.frames[0].data(), s.mesh.numPoints(), s.mesh.cells, o);
    e.addFrame(s.times[0], s.frames[0].data());
    std::vector<double> frame = s.frames[1];
    frame[3 * size_t(bad) + 1] = std::nan("");
    const std::string why = awc_test::errorOf([&] { e.addFrame(s.times[1], frame.data()); });
    EXPECT_NE(why.find("time step 1 (t = " + awc::formatNumber(s.times[1]) + "): vertex " + std::to_string(bad) +
                       " has a non-finite coordinate"),
              std::string::npos)
        << why;
  }
  EXPECT_FALSE(std::ifstream(dir.file("nan.awc")).good());
}

} // namespace

// Decoder::setArrayDestination: the values go into the caller's memory
// (the reader's VTK arrays) and the DecodedFrame keeps each array's
// description only.  The values must be what the default path puts in the
// arrays' bytes, one block or several, whole frames, arrays alone and
// pieces; and a destination that gives no memory is an error, not a
// write through a null pointer.
TEST(SpatialBlocks, ArraysGoWhereTheDestinationSaysAsTheyWouldIntoTheFrame) {
  awc_test::TempDir dir;
  const Sequence s = awc_test::wavingCloth(40, 30, 6);
  for (int blocks : {1, 3}) {
    const Written w = write(dir, s, blocks, "dest" + std::to_string(blocks) + ".awc");
    awc::Decoder plain, given;
    plain.open(w.path);
    given.open(w.path);
    std::vector<std::vector<uint8_t>> memory;
    given.setArrayDestination([&](size_t j, const awc::DataArray& a) -> void* {
      EXPECT_TRUE(a.bytes.empty()) << "array " << j << " described with its values";
      if (memory.size() <= j) memory.resize(j + 1);
      memory[j].assign(size_t(a.tuples) * size_t(a.components) * size_t(awc::valueTypeSize(a.type)), 0xEE);
      return memory[j].data();
    });
    auto expectSame = [&](const awc::DecodedFrame& want, const awc::DecodedFrame& got, const std::string& what) {
      ASSERT_EQ(want.arrays.size(), got.arrays.size()) << what;
      ASSERT_EQ(memory.size(), got.arrays.size()) << what;
      for (size_t j = 0; j < got.arrays.size(); ++j) {
        EXPECT_EQ(got.arrays[j].name, want.arrays[j].name) << what;
        EXPECT_EQ(got.arrays[j].tuples, want.arrays[j].tuples) << what;
        EXPECT_TRUE(got.arrays[j].bytes.empty()) << what << ": array " << j << " copied into the frame too";
        EXPECT_TRUE(memory[j] == want.arrays[j].bytes) << what << ": array " << j;
      }
      EXPECT_TRUE(got.positions == want.positions) << what;
    };
    for (int64_t i : {int64_t(0), int64_t(4), int64_t(1), int64_t(5)}) {
      memory.clear();
      const awc::DecodedFrame want = plain.frame(i);
      awc::DecodedFrame got;
      given.frame(i, {}, got);
      expectSame(want, got, std::to_string(blocks) + " blocks, frame " + std::to_string(i));
      memory.clear();
      awc::DecodedFrame wantArrays, gotArrays;
      plain.arrays(i, wantArrays);
      given.arrays(i, gotArrays);
      expectSame(wantArrays, gotArrays, std::to_string(blocks) + " blocks, arrays of frame " + std::to_string(i));
    }
    if (blocks > 1) {
      awc::Decoder::PieceLayout a, b;
      awc::DecodedFrame want, got;
      memory.clear();
      plain.piece(1, 3, 1, 3, {}, a, want);
      given.piece(1, 3, 1, 3, {}, b, got);
      expectSame(want, got, "a piece of blocks 1-2");
    }
    given.setArrayDestination([](size_t, const awc::DataArray&) -> void* { return nullptr; });
    EXPECT_THROW(given.frame(2), awc::Error) << blocks << " blocks: no memory given, no error";
    given.setArrayDestination({});
    const awc::DecodedFrame again = given.frame(2), want = plain.frame(2);
    ASSERT_EQ(again.arrays.size(), want.arrays.size());
    for (size_t j = 0; j < want.arrays.size(); ++j)
      EXPECT_TRUE(again.arrays[j] == want.arrays[j]) << blocks << " blocks: the default path after a destination";
  }
}
