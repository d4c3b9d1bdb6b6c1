#include "blocks/GhostRings.h"

#include "blocks/BlockedDecoder.h"

#include <algorithm>

namespace awc {

namespace {

// Block b's local point index of user point p (p is one of its points).
int64_t localPoint(const BlockTable& t, size_t b, int64_t p) { return localPointIndex(t, b, p); }

// Local point -> the block's own cells using it (CSR), built when a ring
// first reaches the block.
struct OwnCellsOfPoints {
  bool ready = false;
  std::vector<int64_t> start, cells;
  void build(const PolygonCells& c, size_t numPoints, size_t own) {
    start.assign(numPoints + 1, 0);
    for (size_t cell = 0; cell < own; ++cell)
      for (int64_t q = c.offsets[cell]; q < c.offsets[cell + 1]; ++q) ++start[size_t(c.connectivity[size_t(q)]) + 1];
    for (size_t v = 0; v < numPoints; ++v) start[v + 1] += start[v];
    cells.resize(size_t(start.back()));
    std::vector<int64_t> at(start.begin(), start.end() - 1);
    for (size_t cell = 0; cell < own; ++cell)
      for (int64_t q = c.offsets[cell]; q < c.offsets[cell + 1]; ++q)
        cells[size_t(at[size_t(c.connectivity[size_t(q)])]++)] = int64_t(cell);
    ready = true;
  }
};

} // namespace

std::vector<std::vector<int64_t>> ghostRings(const BlockTable& t, int64_t first, int64_t last, int levels,
                                             const std::function<const PolygonCells&(size_t)>& blockCells) {
  const size_t K = size_t(t.numBlocks()), N = size_t(t.numPoints);
  // The blocks holding each user point (CSR): a cell is found through its
  // owner, whose points include all of the cell's.
  std::vector<int64_t> start(N + 1, 0);
  for (size_t b = 0; b < K; ++b)
    for (int64_t p : t.pointIds[b]) ++start[size_t(p) + 1];
  for (size_t p = 0; p < N; ++p) start[p + 1] += start[p];
  std::vector<int32_t> holders(size_t(start.back()));
  {
    std::vector<int64_t> at(start.begin(), start.end() - 1);
    for (size_t b = 0; b < K; ++b)
      for (int64_t p : t.pointIds[b]) holders[size_t(at[size_t(p)]++)] = int32_t(b);
  }
  std::vector<uint8_t> taken(size_t(t.numCells), 0), seen(N, 0);
  std::vector<OwnCellsOfPoints> adjacency(K);
  std::vector<int64_t> frontier;
  auto addPoints = [&](size_t b, int64_t cell) {
    const PolygonCells& c = blockCells(b);
    for (int64_t q = c.offsets[size_t(cell)]; q < c.offsets[size_t(cell) + 1]; ++q) {
      const int64_t p = t.localPointIds[b][size_t(c.connectivity[size_t(q)])];
      if (!seen[size_t(p)]) {
        seen[size_t(p)] = 1;
        frontier.push_back(p);
      }
    }
  };
  for (size_t b = size_t(first); b < size_t(last); ++b)
    for (size_t cell = 0; cell < t.cellIds[b].size(); ++cell) {
      taken[size_t(t.cellIds[b][cell])] = 1;
      addPoints(b, int64_t(cell));
    }
  std::vector<std::vector<int64_t>> ring(K);
  std::vector<std::pair<size_t, int64_t>> found;  // (block, own cell) of this level
  for (int level = 1; level <= levels && !frontier.empty(); ++level) {
    found.clear();
    for (int64_t p : frontier)
      for (int64_t h = start[size_t(p)]; h < start[size_t(p) + 1]; ++h) {
        const size_t b = size_t(holders[size_t(h)]);
        OwnCellsOfPoints& a = adjacency[b];
        if (!a.ready) a.build(blockCells(b), t.pointIds[b].size(), t.cellIds[b].size());
        const size_t v = size_t(localPoint(t, b, p));
        for (int64_t k = a.start[v]; k < a.start[v + 1]; ++k) {
          const int64_t cell = a.cells[size_t(k)], user = t.cellIds[b][size_t(cell)];
          if (taken[size_t(user)]) continue;
          taken[size_t(user)] = 1;
          found.push_back({b, cell});
          ring[b].push_back(cell);
        }
      }
    frontier.clear();
    for (const auto& [b, cell] : found) addPoints(b, cell);
  }
  for (std::vector<int64_t>& r : ring) std::sort(r.begin(), r.end());
  return ring;
}

void Decoder::Blocked::buildRingLayout(int64_t first, int64_t last, int ghostLevels, PieceLayout& layout) {
  layout = PieceLayout{};
  const auto inPiece = [&](int64_t k) { return k >= first && k < last; };
  const std::vector<std::vector<int64_t>> ring =
      ghostRings(table, first, last, ghostLevels, [&](size_t b) -> const PolygonCells& { return blocks[b]->cells(); });
  // The piece's blocks with their own cells, then each block the rings
  // reach with its cells in them.
  std::vector<std::pair<int64_t, std::vector<int64_t>>> taken;
  for (int64_t k = first; k < last; ++k) {
    std::vector<int64_t> own(table.cellIds[size_t(k)].size());
    for (size_t c = 0; c < own.size(); ++c) own[c] = int64_t(c);
    taken.push_back({k, std::move(own)});
  }
  for (size_t b = 0; b < ring.size(); ++b)
    if (!ring[b].empty()) taken.push_back({int64_t(b), ring[b]});
  // A point the piece's blocks hold comes from them (their arrays'
  // values, as at fewer levels), any other from a block that reaches it.
  std::vector<uint8_t> held(size_t(table.numPoints), 0);
  for (int64_t k = first; k < last; ++k)
    for (int64_t p : table.pointIds[size_t(k)]) held[size_t(p)] = 1;
  for (const auto& [b, cells] : taken) {
    const PolygonCells& c = blocks[size_t(b)]->cells();
    for (int64_t cell : cells)
      for (int64_t q = c.offsets[size_t(cell)]; q < c.offsets[size_t(cell) + 1]; ++q)
        layout.pointIds.push_back(table.localPointIds[size_t(b)][size_t(c.connectivity[size_t(q)])]);
  }
  std::sort(layout.pointIds.begin(), layout.pointIds.end());
  layout.pointIds.erase(std::unique(layout.pointIds.begin(), layout.pointIds.end()), layout.pointIds.end());
  std::vector<int64_t> where;  // per block point: its index in the layout, or -1
  for (auto& [b, cells] : taken) {
    PieceLayout::Part part;
    part.block = b;
    const std::vector<int64_t>& ids = table.localPointIds[size_t(b)];
    where.resize(ids.size());
    part.at.resize(ids.size());
    for (size_t v = 0; v < ids.size(); ++v) {
      where[v] = layoutIndex(layout, ids[v]);
      part.at[v] = inPiece(b) || !held[size_t(ids[v])] ? where[v] : -1;
    }
    const PolygonCells& c = blocks[size_t(b)]->cells();
    for (int64_t cell : cells) {
      for (int64_t q = c.offsets[size_t(cell)]; q < c.offsets[size_t(cell) + 1]; ++q)
        layout.cells.connectivity.push_back(where[size_t(c.connectivity[size_t(q)])]);
      layout.cells.offsets.push_back(int64_t(layout.cells.connectivity.size()));
      layout.cellIds.push_back(table.cellIds[size_t(b)][size_t(cell)]);
      layout.ghostCell.push_back(inPiece(b) ? 0 : 1);
    }
    part.cells = std::move(cells);
    layout.parts.push_back(std::move(part));
  }
  finishLayout(first, last, ghostLevels, layout);
}

} // namespace awc
