// vtkAWCSurfaceCells: the cells of a vtkPolyData that an .awc file keeps,
// and where each of them came from.
//
// The codec takes polygons only.  The writer keeps polys as they are and
// turns triangle strips into triangles (after the polys, strip by strip),
// so that strip data can still be written; vertex and line cells are not
// part of a surface and are left out.  `sourceCell` maps every kept cell to
// its input cell id so that cell data follows the cells.  (The hierarchy
// filter refuses strips instead, through meshFromPolyData: it annotates the
// input's own points and has no cells to rewrite.)
#pragma once

#include "AWCFiltersModule.h" // export macro

#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

class vtkPolyData;

namespace awc_vtk {

struct SurfaceCells {
  awc::PolygonCells cells;
  // Input cell id of each kept cell; empty when the kept cells are exactly
  // the input's cells in order (only polys in the input).
  std::vector<int64_t> sourceCell;
  int64_t numStrips = 0;          // strips in the input
  int64_t stripTriangles = 0;     // triangles made from them (degenerate ones dropped)
  int64_t droppedVertexCells = 0; // vertex cells left out
  int64_t droppedLineCells = 0;   // line cells left out
  // A later step whose cells are the previous step's (keepsTheSameCells):
  // `cells` is left empty, the writer's encoder holds them.
  bool sameAsPrevious = false;
};

AWCFILTERS_EXPORT SurfaceCells surfaceCells(vtkPolyData* polyData);

// Whether the cells surfaceCells(polyData) would keep are exactly `cells`
// (polys only, the same ones in the same order), read from the VTK cells
// in place: a writer checks every later step against the first without a
// copy of each step's cells (67 MB at two million triangles).  False where
// anything differs, or where the input has vertex, line or strip cells
// (surfaceCells then says what it keeps).
AWCFILTERS_EXPORT bool keepsTheSameCells(vtkPolyData* polyData, const awc::PolygonCells& cells);

} // namespace awc_vtk
