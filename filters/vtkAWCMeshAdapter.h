// vtkAWCMeshAdapter: converts a vtkPolyData surface into the codec's input,
// interleaved double xyz points plus awc::PolygonCells.
//
// Kept apart from any filter because every VTK entry point into the codec
// (the hierarchy filter now, the .awc writer later) must hand the codec
// exactly the same mesh, or files would not match what the user previewed.
// Plain functions, not a vtkObject: nothing here has state or a pipeline.
#pragma once

#include "AWCFiltersModule.h" // export macro

#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

class vtkCellArray;
class vtkPoints;
class vtkPolyData;

namespace awc_vtk {

// The codec's view of a vtkPolyData.
struct PolyDataMesh {
  std::vector<double> points; // 3 * numPoints doubles, x y z interleaved
  int64_t numPoints = 0;
  awc::PolygonCells cells;    // the polys, in the input's cell order
};

// All points, converted to double whatever the input precision.  A null
// vtkPoints gives an empty vector.
AWCFILTERS_EXPORT std::vector<double> pointsAsDoubles(vtkPoints* points);

// A cell array copied into the codec's (64-bit) offsets/connectivity layout,
// cell for cell.  A null cell array gives zero cells.
AWCFILTERS_EXPORT awc::PolygonCells polygonCells(vtkCellArray* cells);

// The surface of a poly data: its points and its polys.  Vertex and line
// cells are not part of a surface and are left out (their points stay, as
// vertices in no polygon).  Throws awc::Error for triangle strips, which the
// codec does not take: the user has to triangulate them first.  Everything
// else (non-manifold edges, bad indices, ...) is for the codec to judge.
AWCFILTERS_EXPORT PolyDataMesh meshFromPolyData(vtkPolyData* polyData);

} // namespace awc_vtk
