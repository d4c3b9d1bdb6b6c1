// mergePieces: the pieces parallel ranks hold become the one mesh they were
// cut from -- seams closed, the user's order back where global ids say it,
// arrays following their points and cells -- and pieces that cannot be one
// mesh are refused by name.
#include "awc/Error.h"
#include "awc/MeshPieces.h"

#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <set>

namespace {

constexpr int N = 6; // an N x N grid of points, (N-1)^2 quads

awc::DataArray int32Array(const char* name, awc::Association association, const std::vector<int32_t>& values) {
  awc::DataArray a;
  a.name = name;
  a.association = association;
  a.type = awc::ValueType::Int32;
  a.tuples = int64_t(values.size());
  a.bytes.resize(values.size() * 4);
  std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
  return a;
}

int32_t valueAt(const awc::DataArray& a, int64_t i) {
  int32_t v;
  std::memcpy(&v, a.bytes.data() + 4 * i, 4);
  return v;
}

// The whole grid: point i at (i % N, i / N, 0.1 i), a Label point array
// (1000 + i) and a CellLabel cell array (c).
awc::MeshPiece wholeGrid() {
  awc::MeshPiece m;
  std::vector<int32_t> labels, cellLabels;
  for (int i = 0; i < N * N; ++i) {
    m.positions.insert(m.positions.end(), {double(i % N), double(i / N), 0.1 * i});
    labels.push_back(1000 + i);
  }
  for (int j = 0; j + 1 < N; ++j) {
    for (int i = 0; i + 1 < N; ++i) {
      const int64_t a = j * N + i;
      m.cells.connectivity.insert(m.cells.connectivity.end(), {a, a + 1, a + N + 1, a + N});
      m.cells.offsets.push_back(int64_t(m.cells.connectivity.size()));
      cellLabels.push_back(int32_t(cellLabels.size()));
    }
  }
  m.arrays.push_back(int32Array("Label", awc::Association::Point, labels));
  m.arrays.push_back(int32Array("CellLabel", awc::Association::Cell, cellLabels));
  return m;
}

// The cells of `whole` whose index `take` accepts, with only the points they
// use, in reverse order of first use (a piece's order is its own), and the
// serial indices as global ids.
awc::MeshPiece cut(const awc::MeshPiece& whole, bool (*take)(int64_t cell)) {
  awc::MeshPiece p;
  std::map<int64_t, int64_t> local;
  std::vector<int64_t> used, cells;
  for (int64_t c = 0; c < whole.cells.numCells(); ++c) {
    if (!take(c)) continue;
    cells.push_back(c);
    for (int64_t k = whole.cells.offsets[size_t(c)]; k < whole.cells.offsets[size_t(c) + 1]; ++k) {
      const int64_t v = whole.cells.connectivity[size_t(k)];
      if (local.emplace(v, 0).second) used.push_back(v);
    }
  }
  std::reverse(used.begin(), used.end());
  std::vector<int32_t> labels, cellLabels;
  for (size_t k = 0; k < used.size(); ++k) {
    local[used[k]] = int64_t(k);
    p.positions.insert(p.positions.end(), &whole.positions[3 * size_t(used[k])], &whole.positions[3 * size_t(used[k]) + 3]);
    p.globalPointIds.push_back(used[k]);
    labels.push_back(valueAt(whole.arrays[0], used[k]));
  }
  for (int64_t c : cells) {
    for (int64_t k = whole.cells.offsets[size_t(c)]; k < whole.cells.offsets[size_t(c) + 1]; ++k) {
      p.cells.connectivity.push_back(local[whole.cells.connectivity[size_t(k)]]);
    }
    p.cells.offsets.push_back(int64_t(p.cells.connectivity.size()));
    p.globalCellIds.push_back(c);
    cellLabels.push_back(valueAt(whole.arrays[1], c));
  }
  // Arrays in the other order than the whole's: pieces need not list them alike.
  p.arrays.push_back(int32Array("CellLabel", awc::Association::Cell, cellLabels));
  p.arrays.push_back(int32Array("Label", awc::Association::Point, labels));
  return p;
}

bool leftHalf(int64_t c) { return c % (N - 1) < (N - 1) / 2; }
bool rightHalf(int64_t c) { return !leftHalf(c); }
bool everyCell(int64_t) { return true; }

// Each cell as the labels of its corners, which survive any renumbering.
std::multiset<std::vector<int32_t>> labelledCells(const awc::MeshPiece& m) {
  const awc::DataArray& labels = m.arrays[0].name == "Label" ? m.arrays[0] : m.arrays[1];
  std::multiset<std::vector<int32_t>> out;
  for (int64_t c = 0; c < m.cells.numCells(); ++c) {
    std::vector<int32_t> corners;
    for (int64_t k = m.cells.offsets[size_t(c)]; k < m.cells.offsets[size_t(c) + 1]; ++k) {
      corners.push_back(valueAt(labels, m.cells.connectivity[size_t(k)]));
    }
    out.insert(corners);
  }
  return out;
}

TEST(MeshPieces, GlobalIdsGiveBackTheSerialMesh) {
  const awc::MeshPiece whole = wholeGrid();
  std::vector<awc::MeshPiece> pieces{awc::MeshPiece{}, cut(whole, rightHalf), cut(whole, leftHalf)};
  awc::MergeReport report;
  const awc::MeshPiece merged = awc::mergePieces(pieces, &report);
  EXPECT_EQ(report.piecesMerged, 2);
  EXPECT_TRUE(report.byGlobalPointIds);
  EXPECT_TRUE(report.byGlobalCellIds);
  EXPECT_EQ(report.sharedPoints, N); // the seam column
  EXPECT_EQ(merged.positions, whole.positions);
  EXPECT_EQ(merged.cells.offsets, whole.cells.offsets);
  EXPECT_EQ(merged.cells.connectivity, whole.cells.connectivity);
  ASSERT_EQ(merged.arrays.size(), 2u);
  // The first non-empty piece's array order; every value where it was.
  EXPECT_EQ(merged.arrays[0], whole.arrays[1]);
  EXPECT_EQ(merged.arrays[1], whole.arrays[0]);
  EXPECT_TRUE(merged.globalPointIds.empty() && merged.globalCellIds.empty());
}

TEST(MeshPieces, WithoutIdsCoincidentSeamPointsAreOnePoint) {
  const awc::MeshPiece whole = wholeGrid();
  std::vector<awc::MeshPiece> pieces{cut(whole, leftHalf), cut(whole, rightHalf)};
  for (awc::MeshPiece& p : pieces) {
    p.globalPointIds.clear();
    p.globalCellIds.clear();
  }
  const std::multiset<std::vector<int32_t>> expected = labelledCells(whole);
  awc::MergeReport report;
  const awc::MeshPiece merged = awc::mergePieces(pieces, &report);
  EXPECT_FALSE(report.byGlobalPointIds);
  EXPECT_EQ(report.sharedPoints, N);
  EXPECT_EQ(merged.positions.size(), whole.positions.size()); // no crack along the seam
  EXPECT_EQ(labelledCells(merged), expected);
  // Every point kept its own values: Label still names the point at that position.
  const awc::DataArray& labels = merged.arrays[1];
  for (int64_t i = 0; i < int64_t(merged.positions.size() / 3); ++i) {
    const int64_t serial = valueAt(labels, i) - 1000;
    EXPECT_EQ(merged.positions[3 * size_t(i) + 2], whole.positions[3 * size_t(serial) + 2]);
  }
}

TEST(MeshPieces, TwinsWithinOnePieceStayTwo) {
  // A tear: two points of one piece at one position, both used.  Another
  // piece holding that position once merges with one of them only.
  awc::MeshPiece a, b;
  a.positions = {0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0}; // points 1 and 2 coincide
  a.cells.connectivity = {0, 1, 3, 0, 3, 2};
  a.cells.offsets = {0, 3, 6};
  b.positions = {1, 0, 0, 2, 0, 0, 2, 1, 0};
  b.cells.connectivity = {0, 1, 2};
  b.cells.offsets = {0, 3};
  std::vector<awc::MeshPiece> pieces{a, b};
  awc::MergeReport report;
  const awc::MeshPiece merged = awc::mergePieces(pieces, &report);
  EXPECT_EQ(report.sharedPoints, 1);
  EXPECT_EQ(merged.positions.size() / 3, 6u);
  EXPECT_EQ(merged.cells.connectivity, (std::vector<int64_t>{0, 1, 3, 0, 3, 2, 1, 4, 5}));
}

TEST(MeshPieces, DuplicateCellsByIdAreKeptOnceAndGhostCopiesYieldToOwners) {
  const awc::MeshPiece whole = wholeGrid();
  std::vector<awc::MeshPiece> pieces{cut(whole, everyCell), cut(whole, leftHalf)};
  // Piece 0 holds piece 1's points only as ghost copies, with stale labels.
  awc::MeshPiece& ghosted = pieces[0];
  ghosted.ghostPoint.assign(ghosted.positions.size() / 3, 0);
  awc::DataArray& labels = ghosted.arrays[1];
  for (size_t i = 0; i < ghosted.ghostPoint.size(); ++i) {
    if (ghosted.positions[3 * i] < (N - 1) / 2) {
      ghosted.ghostPoint[i] = 1;
      const int32_t stale = -1;
      std::memcpy(labels.bytes.data() + 4 * i, &stale, 4);
    }
  }
  awc::MergeReport report;
  const awc::MeshPiece merged = awc::mergePieces(pieces, &report);
  EXPECT_EQ(report.duplicateCells, (N - 1) * ((N - 1) / 2));
  EXPECT_EQ(merged.cells.connectivity, whole.cells.connectivity);
  EXPECT_EQ(merged.arrays[1], whole.arrays[0]); // no stale ghost label survived
}

TEST(MeshPieces, IdsThatAreNotGlobalAreRefused) {
  const awc::MeshPiece whole = wholeGrid();
  std::vector<awc::MeshPiece> pieces{cut(whole, leftHalf), cut(whole, rightHalf)};
  // Local indices posing as global ids: two different points share an id.
  for (awc::MeshPiece& p : pieces) {
    for (size_t i = 0; i < p.globalPointIds.size(); ++i) p.globalPointIds[i] = int64_t(i);
  }
  try {
    awc::mergePieces(pieces);
    FAIL() << "local point ids were merged";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("point ids are not global"), std::string::npos) << e.what();
  }
  std::vector<awc::MeshPiece> cellsClash{cut(whole, leftHalf), cut(whole, rightHalf)};
  for (int64_t& id : cellsClash[1].globalCellIds) id -= 1; // overlaps piece 0's ids
  EXPECT_THROW(awc::mergePieces(cellsClash), awc::Error);
}

TEST(MeshPieces, PiecesMustCarryTheSameArrays) {
  const awc::MeshPiece whole = wholeGrid();
  std::vector<awc::MeshPiece> missing{cut(whole, leftHalf), cut(whole, rightHalf)};
  missing[1].arrays.pop_back();
  try {
    awc::mergePieces(missing);
    FAIL() << "a piece without an array was merged";
  } catch (const awc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("piece 1"), std::string::npos) << e.what();
  }
  std::vector<awc::MeshPiece> retyped{cut(whole, leftHalf), cut(whole, rightHalf)};
  retyped[1].arrays[1].type = awc::ValueType::UInt32;
  EXPECT_THROW(awc::mergePieces(retyped), awc::Error);
  std::vector<awc::MeshPiece> outOfRange{cut(whole, leftHalf)};
  outOfRange[0].cells.connectivity[0] = 999;
  EXPECT_THROW(awc::mergePieces(outOfRange), awc::Error);
}

TEST(MeshPieces, OnePieceInOrderIsTheMeshAsItIs) {
  std::vector<awc::MeshPiece> pieces{awc::MeshPiece{}, wholeGrid(), awc::MeshPiece{}};
  const awc::MeshPiece whole = wholeGrid();
  const awc::MeshPiece merged = awc::mergePieces(pieces);
  EXPECT_EQ(merged.positions, whole.positions);
  EXPECT_EQ(merged.cells.connectivity, whole.cells.connectivity);
  EXPECT_EQ(merged.arrays, whole.arrays);
  std::vector<awc::MeshPiece> none{awc::MeshPiece{}, awc::MeshPiece{}};
  EXPECT_TRUE(awc::mergePieces(none).empty());
}

// What a rank sends the merging rank: the piece back field for field, and a
// short or doctored buffer refused by name rather than read past its end.
TEST(MeshPieces, PiecesTravelAsBytes) {
  awc::MeshPiece p = cut(wholeGrid(), [](int64_t c) { return c % 3 != 0; });
  p.ghostPoint.assign(p.positions.size() / 3, 0);
  p.ghostPoint[1] = 1;
  const std::vector<uint8_t> bytes = awc::encodeMeshPiece(p);
  const awc::MeshPiece q = awc::decodeMeshPiece(bytes.data(), bytes.size());
  EXPECT_EQ(q.positions, p.positions);
  EXPECT_EQ(q.cells.offsets, p.cells.offsets);
  EXPECT_EQ(q.cells.connectivity, p.cells.connectivity);
  EXPECT_EQ(q.globalPointIds, p.globalPointIds);
  EXPECT_EQ(q.globalCellIds, p.globalCellIds);
  EXPECT_EQ(q.ghostPoint, p.ghostPoint);
  EXPECT_EQ(q.arrays, p.arrays);
  for (size_t n : {size_t(0), size_t(1), bytes.size() / 2, bytes.size() - 1}) {
    try {
      awc::decodeMeshPiece(bytes.data(), n);
      ADD_FAILURE() << "a piece cut to " << n << " of " << bytes.size() << " bytes was taken";
    } catch (const awc::Error& e) {
      EXPECT_NE(std::string(e.what()).find("mesh piece"), std::string::npos) << e.what();
    }
  }
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_THROW(awc::decodeMeshPiece(longer.data(), longer.size()), awc::Error);
  // A count far beyond the buffer (the positions' count is the first varint).
  std::vector<uint8_t> huge = {0xff, 0xff, 0xff, 0xff, 0x0f};
  EXPECT_THROW(awc::decodeMeshPiece(huge.data(), huge.size()), awc::Error);
}

} // namespace
