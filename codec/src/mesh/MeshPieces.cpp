#include "awc/MeshPieces.h"

#include "awc/Error.h"
#include "awc/FieldCoding.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace awc {

namespace {

std::string pieceName(size_t p) { return "piece " + std::to_string(p); }

std::string formatPoint(const double* x) {
  return "(" + formatNumber(x[0]) + ", " + formatNumber(x[1]) + ", " + formatNumber(x[2]) + ")";
}

// Sizes that must agree before anything is indexed with them.
void checkPiece(const MeshPiece& piece, size_t p) {
  const std::string where = pieceName(p);
  if (piece.positions.size() % 3 != 0) {
    throw Error(where + ": " + std::to_string(piece.positions.size()) + " coordinates is not 3 per point");
  }
  const int64_t numPoints = int64_t(piece.positions.size() / 3);
  const int64_t numCells = piece.cells.numCells();
  const PolygonCells& c = piece.cells;
  if (c.offsets.empty() || c.offsets.front() != 0 || c.offsets.back() != int64_t(c.connectivity.size())) {
    throw Error(where + ": cell offsets do not span the connectivity");
  }
  for (int64_t k = 0; k < numCells; ++k) {
    if (c.offsets[size_t(k) + 1] < c.offsets[size_t(k)]) {
      throw Error(where + ": cell " + std::to_string(k) + " has a negative size");
    }
  }
  for (int64_t v : c.connectivity) {
    if (v < 0 || v >= numPoints) {
      throw Error(where + ": a cell uses point " + std::to_string(v) + " of " + std::to_string(numPoints));
    }
  }
  auto sized = [&](size_t n, int64_t expected, const char* what) {
    if (n != 0 && int64_t(n) != expected) {
      throw Error(where + ": " + std::to_string(n) + " " + what + " for " + std::to_string(expected));
    }
  };
  sized(piece.globalPointIds.size(), numPoints, "global point ids");
  sized(piece.ghostPoint.size(), numPoints, "ghost point flags");
  sized(piece.globalCellIds.size(), numCells, "global cell ids");
  for (const DataArray& a : piece.arrays) {
    const int64_t tuples = a.association == Association::Point ? numPoints : numCells;
    const size_t bytes = size_t(tuples) * size_t(a.components) * size_t(valueTypeSize(a.type));
    if (a.tuples != tuples || a.bytes.size() != bytes || a.components < 1) {
      throw Error(where + ": " + describeArray(fieldInfoOf(a)) + " has " + std::to_string(a.tuples) +
                  " tuples for " + std::to_string(tuples));
    }
  }
}

// arrayOf[p][k]: the index in piece p of the first used piece's array k.
std::vector<std::vector<size_t>> matchArrays(const std::vector<MeshPiece>& pieces, const std::vector<size_t>& used) {
  const std::vector<DataArray>& reference = pieces[used.front()].arrays;
  std::vector<std::vector<size_t>> arrayOf(pieces.size());
  for (size_t p : used) {
    const std::vector<DataArray>& arrays = pieces[p].arrays;
    if (arrays.size() != reference.size()) {
      throw Error(pieceName(p) + " has " + std::to_string(arrays.size()) + " arrays, " +
                  pieceName(used.front()) + " " + std::to_string(reference.size()) +
                  "; every piece must carry the same arrays");
    }
    for (const DataArray& r : reference) {
      const auto same = std::find_if(arrays.begin(), arrays.end(), [&](const DataArray& a) {
        return a.name == r.name && a.association == r.association;
      });
      if (same == arrays.end()) {
        throw Error(pieceName(p) + " has no " + describeArray(fieldInfoOf(r)) + ", which " +
                    pieceName(used.front()) + " has");
      }
      if (same->type != r.type || same->components != r.components) {
        throw Error(describeArray(fieldInfoOf(*same)) + " of " + pieceName(p) + " differs from " +
                    describeArray(fieldInfoOf(r)) + " of " + pieceName(used.front()));
      }
      arrayOf[p].push_back(size_t(same - arrays.begin()));
    }
  }
  return arrayOf;
}

struct Source {
  uint32_t piece;
  int64_t index;
};

struct PositionKey {
  double x, y, z;
  bool operator==(const PositionKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PositionHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (double d : {k.x + 0.0, k.y + 0.0, k.z + 0.0}) { // +0.0: -0 hashes as 0, as it compares
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
      h ^= h >> 29;
    }
    return size_t(h);
  }
};

bool ghost(const MeshPiece& piece, int64_t i) { return !piece.ghostPoint.empty() && piece.ghostPoint[size_t(i)]; }

// One merged point per global id, in id order; map[p][i] is the merged
// index of piece p's point i.
std::vector<Source> mergeByPointIds(const std::vector<MeshPiece>& pieces, const std::vector<size_t>& used,
                                    std::vector<std::vector<int64_t>>& map, int64_t& shared) {
  struct Entry {
    int64_t id;
    uint8_t ghost;
    uint32_t piece;
    int64_t index;
  };
  std::vector<Entry> entries;
  for (size_t p : used) {
    const MeshPiece& piece = pieces[p];
    for (int64_t i = 0; i < int64_t(piece.globalPointIds.size()); ++i) {
      const int64_t id = piece.globalPointIds[size_t(i)];
      if (id < 0) {
        throw Error(pieceName(p) + ": point " + std::to_string(i) + " has the negative global id " +
                    std::to_string(id));
      }
      entries.push_back({id, uint8_t(ghost(piece, i) ? 1 : 0), uint32_t(p), i});
    }
  }
  // An owned copy sorts before ghost copies, then pieces in order.
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.id != b.id ? a.id < b.id : a.ghost != b.ghost ? a.ghost < b.ghost
                                      : a.piece != b.piece ? a.piece < b.piece
                                                           : a.index < b.index;
  });
  std::vector<Source> sources;
  for (size_t k = 0; k < entries.size(); ++k) {
    const Entry& e = entries[k];
    if (k > 0 && entries[k - 1].id == e.id) {
      const Source& s = sources.back();
      const double* a = &pieces[s.piece].positions[3 * size_t(s.index)];
      const double* b = &pieces[e.piece].positions[3 * size_t(e.index)];
      if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2]) {
        throw Error("global point id " + std::to_string(e.id) + " is at " + formatPoint(a) + " in " +
                    pieceName(s.piece) + " and at " + formatPoint(b) + " in " + pieceName(e.piece) +
                    ": the point ids are not global");
      }
      ++shared;
    } else {
      sources.push_back({e.piece, e.index});
    }
    map[e.piece][size_t(e.index)] = int64_t(sources.size()) - 1;
  }
  return sources;
}

// Without ids: a point lying exactly on a point of an earlier piece is that
// point, each merged point taken at most once by each piece.
std::vector<Source> mergeByPosition(const std::vector<MeshPiece>& pieces, const std::vector<size_t>& used,
                                    std::vector<std::vector<int64_t>>& map, int64_t& shared) {
  std::unordered_map<PositionKey, int64_t, PositionHash> first; // position -> first merged point there
  std::vector<int64_t> nextSame;   // chain of merged points at one position
  std::vector<uint32_t> claimedBy; // last piece mapped onto the merged point
  std::vector<Source> sources;
  for (size_t p : used) {
    const MeshPiece& piece = pieces[p];
    const int64_t n = int64_t(piece.positions.size() / 3);
    for (int64_t i = 0; i < n; ++i) {
      const double* x = &piece.positions[3 * size_t(i)];
      const auto [at, inserted] = first.try_emplace(PositionKey{x[0], x[1], x[2]}, int64_t(sources.size()));
      int64_t m = inserted ? -1 : at->second, last = -1;
      while (m >= 0 && claimedBy[size_t(m)] == uint32_t(p)) {
        last = m;
        m = nextSame[size_t(m)];
      }
      if (m >= 0) {
        claimedBy[size_t(m)] = uint32_t(p);
        if (ghost(pieces[sources[size_t(m)].piece], sources[size_t(m)].index) && !ghost(piece, i)) {
          sources[size_t(m)] = {uint32_t(p), i}; // the owner's values, not a ghost copy's
        }
        ++shared;
      } else {
        m = int64_t(sources.size());
        sources.push_back({uint32_t(p), i});
        nextSame.push_back(-1);
        claimedBy.push_back(uint32_t(p));
        if (last >= 0) {
          nextSame[size_t(last)] = m;
        }
      }
      map[p][size_t(i)] = m;
    }
  }
  return sources;
}

// Copies tuple sources[k] of each piece's array into tuple k of `out`.
void gatherArray(const std::vector<MeshPiece>& pieces, const std::vector<std::vector<size_t>>& arrayOf, size_t k,
                 const std::vector<Source>& sources, DataArray& out) {
  const size_t tupleBytes = size_t(out.components) * size_t(valueTypeSize(out.type));
  out.tuples = int64_t(sources.size());
  out.bytes.resize(sources.size() * tupleBytes);
  for (size_t t = 0; t < sources.size(); ++t) {
    const DataArray& in = pieces[sources[t].piece].arrays[arrayOf[sources[t].piece][k]];
    std::memcpy(out.bytes.data() + t * tupleBytes, in.bytes.data() + size_t(sources[t].index) * tupleBytes,
                tupleBytes);
  }
}

bool increasing(const std::vector<int64_t>& ids) {
  return std::adjacent_find(ids.begin(), ids.end(), [](int64_t a, int64_t b) { return a >= b; }) == ids.end() &&
         (ids.empty() || ids.front() >= 0);
}

} // namespace

MeshPiece mergePieces(std::vector<MeshPiece>& pieces, MergeReport* report) {
  MergeReport local;
  MergeReport& r = report ? *report : local;
  r = MergeReport{};
  std::vector<size_t> used;
  for (size_t p = 0; p < pieces.size(); ++p) {
    checkPiece(pieces[p], p);
    if (!pieces[p].empty()) {
      used.push_back(p);
    }
  }
  r.piecesMerged = int64_t(used.size());
  if (used.empty()) {
    return MeshPiece{};
  }
  const auto all = [&](auto has) { return std::all_of(used.begin(), used.end(), [&](size_t p) { return has(pieces[p]); }); };
  r.byGlobalPointIds = all([](const MeshPiece& m) { return !m.globalPointIds.empty() || m.positions.empty(); });
  r.byGlobalCellIds = all([](const MeshPiece& m) { return !m.globalCellIds.empty() || m.cells.numCells() == 0; });
  const std::vector<std::vector<size_t>> arrayOf = matchArrays(pieces, used);

  // One piece already in id order (or without ids) is the mesh as it is:
  // the serial case, and a run whose data sits on one rank.
  if (used.size() == 1) {
    MeshPiece& only = pieces[used.front()];
    if ((!r.byGlobalPointIds || increasing(only.globalPointIds)) &&
        (!r.byGlobalCellIds || increasing(only.globalCellIds))) {
      MeshPiece out;
      out.positions = std::move(only.positions);
      out.cells = std::move(only.cells);
      out.arrays = std::move(only.arrays);
      return out;
    }
  }

  std::vector<std::vector<int64_t>> map(pieces.size());
  for (size_t p : used) {
    map[p].assign(pieces[p].positions.size() / 3, -1);
  }
  const std::vector<Source> points = r.byGlobalPointIds ? mergeByPointIds(pieces, used, map, r.sharedPoints)
                                                        : mergeByPosition(pieces, used, map, r.sharedPoints);

  // Cells: in global id order (a cell two pieces hold, once) or piece by piece.
  struct CellEntry {
    int64_t id;
    uint32_t piece;
    int64_t index;
  };
  std::vector<CellEntry> cellOrder;
  for (size_t p : used) {
    for (int64_t c = 0; c < pieces[p].cells.numCells(); ++c) {
      cellOrder.push_back({r.byGlobalCellIds ? pieces[p].globalCellIds[size_t(c)] : 0, uint32_t(p), c});
    }
  }
  if (r.byGlobalCellIds) {
    std::stable_sort(cellOrder.begin(), cellOrder.end(),
                     [](const CellEntry& a, const CellEntry& b) { return a.id < b.id; });
  }
  MeshPiece out;
  out.positions.resize(3 * points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    std::memcpy(&out.positions[3 * k], &pieces[points[k].piece].positions[3 * size_t(points[k].index)],
                3 * sizeof(double));
  }
  std::vector<Source> cells;
  auto cornersOf = [&](const CellEntry& e, std::vector<int64_t>& corners) {
    const PolygonCells& c = pieces[e.piece].cells;
    corners.clear();
    for (int64_t k = c.offsets[size_t(e.index)]; k < c.offsets[size_t(e.index) + 1]; ++k) {
      corners.push_back(map[e.piece][size_t(c.connectivity[size_t(k)])]);
    }
  };
  std::vector<int64_t> corners, previous;
  for (size_t k = 0; k < cellOrder.size(); ++k) {
    const CellEntry& e = cellOrder[k];
    cornersOf(e, corners);
    if (r.byGlobalCellIds && k > 0 && cellOrder[k - 1].id == e.id) {
      cornersOf(cellOrder[k - 1], previous);
      if (previous != corners) {
        throw Error("global cell id " + std::to_string(e.id) + " is a different cell in " +
                    pieceName(cellOrder[k - 1].piece) + " and " + pieceName(e.piece) +
                    ": the cell ids are not global");
      }
      ++r.duplicateCells;
      continue;
    }
    out.cells.connectivity.insert(out.cells.connectivity.end(), corners.begin(), corners.end());
    out.cells.offsets.push_back(int64_t(out.cells.connectivity.size()));
    cells.push_back({e.piece, e.index});
  }

  for (size_t k = 0; k < arrayOf[used.front()].size(); ++k) {
    const DataArray& reference = pieces[used.front()].arrays[k];
    DataArray merged;
    merged.name = reference.name;
    merged.association = reference.association;
    merged.type = reference.type;
    merged.components = reference.components;
    gatherArray(pieces, arrayOf, k, reference.association == Association::Point ? points : cells, merged);
    out.arrays.push_back(std::move(merged));
  }
  return out;
}

} // namespace awc
