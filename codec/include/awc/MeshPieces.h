// MeshPieces: one mesh from the pieces that parallel ranks hold.
//
// Under MPI, ParaView hands each rank a piece of the mesh: a share of the
// cells with the points they use, so that a point on a seam between pieces
// is held by every piece that touches it.  An .awc file stores one mesh, so
// the writer gathers the pieces and merges them here:
//   - points with global ids (every non-empty piece has them) are one point
//     per id, in increasing id order, which is the user's order when the ids
//     are the serial point indices; without ids, a point of one piece that
//     lies exactly where a point of another piece lies is the same point
//     (never two points of the same piece: a tear's twins stay two), piece
//     by piece in each piece's point order;
//   - cells with global ids are in increasing id order, a cell held by two
//     pieces once; without, the pieces' cells one piece after the other;
//   - every array follows its points and cells, from the first piece that
//     holds a point, preferring a piece that owns it over a ghost copy.
// Pieces must agree on the arrays (name, association, type, components), and
// a global id must mean one position: anything else is an error naming the
// pieces, since merging it would silently make a different mesh.
#pragma once

#include "awc/DataArray.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace awc {

struct MeshPiece {
  std::vector<double> positions;          // 3 per point
  PolygonCells cells;                     // indices into this piece's points
  std::vector<DataArray> arrays;          // point arrays a tuple per point, cell arrays per cell
  std::vector<int64_t> globalPointIds;    // empty, or one per point
  std::vector<int64_t> globalCellIds;     // empty, or one per cell
  std::vector<uint8_t> ghostPoint;        // empty, or 1 where another piece owns the point
  bool empty() const { return positions.empty() && cells.numCells() == 0; }
};

struct MergeReport {
  int64_t piecesMerged = 0;     // non-empty pieces
  int64_t sharedPoints = 0;     // point copies folded into another piece's point
  int64_t duplicateCells = 0;   // cells dropped because another piece held the same global id
  bool byGlobalPointIds = false;
  bool byGlobalCellIds = false;
};

// The merged mesh (its global id and ghost fields empty).  `pieces` is
// consumed: its arrays are moved from.
MeshPiece mergePieces(std::vector<MeshPiece>& pieces, MergeReport* report = nullptr);

// A piece as bytes, for the rank that merges (the writer under MPI sends
// them instead of VTK data objects, which VTK marshals through its legacy
// format).  decodeMeshPiece checks every count against the bytes and names
// a short or inconsistent buffer; mergePieces checks what the piece says.
std::vector<uint8_t> encodeMeshPiece(const MeshPiece& piece);
MeshPiece decodeMeshPiece(const uint8_t* data, size_t size);

} // namespace awc
