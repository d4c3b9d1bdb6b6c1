// TriangleMesh: the indexed triangle mesh the hierarchy and the transform run
// on.  It is built from polygon cells exactly as a user gave them; polygons are
// triangulated for the codec only and every triangle remembers its cell.
//
// What it does with imperfect input (see docs/DESIGN.md, "Mesh input"):
//  - non-finite coordinates, out-of-range indices, cells with < 3 vertices,
//    edges shared by more than two triangles, non-orientable components:
//    refused with an awc::Error that names the vertex / cell / edge;
//  - triangles with a repeated vertex, and repeated triangles: left out of the
//    triangulation (the original cell is untouched), counted in diagnostics;
//  - isolated vertices and non-manifold ("bow-tie") vertices: kept, flagged,
//    never removed by the hierarchy (they become base vertices);
//  - inconsistent orientation inside a component: triangles are re-oriented.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace awc {

// Polygon cells in VTK's layout: cell c uses connectivity[offsets[c] ..
// offsets[c+1]).  offsets.size() == numCells + 1.
struct PolygonCells;

// Number of distinct vertices the cells use.  A file's point count is checked
// against it before anything of that size is allocated: at most
// maxUnusedPoints(used) points may be in no cell, so a forged point count
// cannot make a reader allocate without bound.
int64_t countUsedVertices(const PolygonCells& cells);
inline int64_t maxPointsFor(int64_t usedVertices) { return 2 * usedVertices + 1024; }

struct PolygonCells {
  std::vector<int64_t> offsets{0};
  std::vector<int64_t> connectivity;
  int64_t numCells() const { return offsets.empty() ? 0 : int64_t(offsets.size()) - 1; }
};

struct MeshDiagnostics {
  int64_t skippedDegenerateTriangles = 0; // a vertex repeated in the triangle
  int64_t skippedDuplicateTriangles = 0;  // same vertex set as an earlier one
  int64_t reorientedTriangles = 0;
  int64_t isolatedVertices = 0;
  int64_t nonManifoldVertices = 0;
  int64_t boundaryVertices = 0;
  int32_t components = 0;
};

enum VertexFlag : uint8_t {
  kBoundary = 1,     // on a boundary edge
  kIsolated = 2,     // in no triangle
  kNonManifold = 4,  // its triangles form more than one fan
};

class TriangleMesh {
public:
  TriangleMesh() = default;

  // points: 3 * numPoints doubles (x, y, z interleaved).  Throws awc::Error.
  // quadSplits: if given, the diagonal of the k-th quad (0: 0-2, 1: 1-3), as a
  // decoder has it from the file before it has positions; otherwise each quad
  // is split along its shorter diagonal.  quadSplits() tells the choice.
  static TriangleMesh fromPolygons(const double* points, int64_t numPoints,
                                   const PolygonCells& cells,
                                   const std::vector<uint8_t>* quadSplits = nullptr);
  static TriangleMesh fromTriangles(const double* points, int64_t numPoints,
                                    const int32_t* triangles, int64_t numTriangles);

  int32_t numVertices() const { return int32_t(positions_.size() / 3); }
  int32_t numTriangles() const { return int32_t(triangles_.size() / 3); }
  const std::vector<double>& positions() const { return positions_; }
  const std::vector<int32_t>& triangles() const { return triangles_; }
  const std::vector<int64_t>& triangleToCell() const { return triangleToCell_; }
  const std::vector<uint8_t>& vertexFlags() const { return flags_; }
  const std::vector<int32_t>& vertexComponent() const { return component_; } // -1: isolated
  const MeshDiagnostics& diagnostics() const { return diagnostics_; }

  const std::vector<uint8_t>& quadSplits() const { return quadSplits_; }

  // Replaces the positions (same vertex count; finite); connectivity stays.
  void setPositions(const double* points);

  // Length of the bounding-box diagonal of positions().
  double boundingBoxDiagonal() const;

private:
  void finalize();  // adjacency checks, orientation, flags, components: the passes below
  std::vector<int32_t> edgeAdjacency();
  std::vector<int32_t> orientComponents(std::vector<int32_t>& across);
  void classifyVertices(const std::vector<int32_t>& across, const std::vector<int32_t>& triComponent);

  std::vector<double> positions_;
  std::vector<int32_t> triangles_;
  std::vector<int64_t> triangleToCell_;
  std::vector<uint8_t> quadSplits_;
  std::vector<uint8_t> flags_;
  std::vector<int32_t> component_;
  MeshDiagnostics diagnostics_;
};

} // namespace awc
