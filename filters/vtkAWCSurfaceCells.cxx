#include "vtkAWCSurfaceCells.h"

#include "vtkAWCMeshAdapter.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"

#include <algorithm>
#include <numeric>

namespace awc_vtk {

SurfaceCells surfaceCells(vtkPolyData* polyData) {
  SurfaceCells out;
  if (!polyData) {
    return out;
  }
  out.cells = polygonCells(polyData->GetPolys());
  out.droppedVertexCells = polyData->GetNumberOfVerts();
  out.droppedLineCells = polyData->GetNumberOfLines();
  out.numStrips = polyData->GetNumberOfStrips();
  if (out.droppedVertexCells == 0 && out.droppedLineCells == 0 && out.numStrips == 0) {
    return out; // identity: cell data is copied as it is
  }

  // VTK numbers cells verts, lines, polys, strips.
  const int64_t firstPoly = out.droppedVertexCells + out.droppedLineCells;
  out.sourceCell.resize(size_t(out.cells.numCells()));
  std::iota(out.sourceCell.begin(), out.sourceCell.end(), firstPoly);
  if (out.numStrips == 0) {
    return out;
  }

  // Strip (p0 p1 p2 p3 ...) -> (p0 p1 p2), (p2 p1 p3), ...: every other
  // triangle swaps its first two points so all keep the strip's orientation.
  // Triangles with a repeated point (strips are often joined that way) are
  // not part of the surface.
  const int64_t firstStrip = firstPoly + out.cells.numCells();
  auto strip = vtkSmartPointer<vtkCellArrayIterator>::Take(polyData->GetStrips()->NewIterator());
  int64_t index = 0;
  for (strip->GoToFirstCell(); !strip->IsDoneWithTraversal(); strip->GoToNextCell(), ++index) {
    vtkIdType n;
    const vtkIdType* p;
    strip->GetCurrentCell(n, p);
    for (vtkIdType k = 0; k + 2 < n; ++k) {
      vtkIdType a = p[k], b = p[k + 1];
      const vtkIdType c = p[k + 2];
      if (k % 2 == 1) {
        std::swap(a, b);
      }
      if (a == b || b == c || a == c) {
        continue;
      }
      out.cells.connectivity.insert(out.cells.connectivity.end(), {a, b, c});
      out.cells.offsets.push_back(int64_t(out.cells.connectivity.size()));
      out.sourceCell.push_back(firstStrip + index);
      ++out.stripTriangles;
    }
  }
  return out;
}

namespace {

template <class Offsets, class Connectivity>
bool sameArrays(Offsets* offsets, Connectivity* connectivity, const awc::PolygonCells& cells) {
  const size_t numOffsets = size_t(offsets->GetNumberOfValues());
  const size_t numIds = size_t(connectivity->GetNumberOfValues());
  if (numOffsets != cells.offsets.size() || numIds != cells.connectivity.size()) {
    return false;
  }
  const auto* o = offsets->GetPointer(0);
  const auto* c = connectivity->GetPointer(0);
  return std::equal(cells.offsets.begin(), cells.offsets.end(), o, [](int64_t a, auto b) { return a == int64_t(b); }) &&
    std::equal(cells.connectivity.begin(), cells.connectivity.end(), c, [](int64_t a, auto b) { return a == int64_t(b); });
}

} // namespace

bool keepsTheSameCells(vtkPolyData* polyData, const awc::PolygonCells& cells) {
  if (!polyData || polyData->GetNumberOfVerts() > 0 || polyData->GetNumberOfLines() > 0 ||
      polyData->GetNumberOfStrips() > 0) {
    return false;
  }
  vtkCellArray* polys = polyData->GetPolys();
  if (!polys) {
    return cells.numCells() == 0;
  }
  // VTK keeps offsets 0, e_1, ..., e_n as PolygonCells does.
  if (cells.offsets.empty()) {
    return polys->GetNumberOfCells() == 0;
  }
  return polys->IsStorage64Bit()
    ? sameArrays(polys->GetOffsetsArray64(), polys->GetConnectivityArray64(), cells)
    : sameArrays(polys->GetOffsetsArray32(), polys->GetConnectivityArray32(), cells);
}

} // namespace awc_vtk
