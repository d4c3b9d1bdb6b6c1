#include "vtkAWCMeshAdapter.h"

#include "awc/Error.h"

#include "vtkAOSDataArrayTemplate.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"

#include <algorithm>
#include <string>

namespace awc_vtk {

namespace {

// Fast path for the usual contiguous float/double arrays (the test data is
// Float32); returns false for any other storage so the caller falls back.
template <typename T>
bool copyContiguous(vtkDataArray* data, std::vector<double>& out) {
  auto* typed = vtkAOSDataArrayTemplate<T>::FastDownCast(data);
  if (!typed || typed->GetNumberOfComponents() != 3) {
    return false;
  }
  const T* begin = typed->GetPointer(0);
  std::copy(begin, begin + out.size(), out.begin());
  return true;
}

// vtkCellArray stores either 32- or 64-bit ids; the codec always takes 64.
template <typename ArrayT>
void copyIds(ArrayT* ids, std::vector<int64_t>& out) {
  const auto* begin = ids->GetPointer(0);
  out.assign(begin, begin + ids->GetNumberOfValues());
}

} // namespace

std::vector<double> pointsAsDoubles(vtkPoints* points) {
  if (!points) {
    return {};
  }
  const vtkIdType n = points->GetNumberOfPoints();
  std::vector<double> out(size_t(n) * 3);
  vtkDataArray* data = points->GetData();
  if (copyContiguous<float>(data, out) || copyContiguous<double>(data, out)) {
    return out;
  }
  for (vtkIdType i = 0; i < n; ++i) {
    points->GetPoint(i, out.data() + 3 * size_t(i));
  }
  return out;
}

awc::PolygonCells polygonCells(vtkCellArray* cells) {
  awc::PolygonCells out;
  if (!cells || cells->GetNumberOfCells() == 0) {
    return out; // offsets stays {0}: zero cells
  }
  if (cells->IsStorage64Bit()) {
    copyIds(cells->GetOffsetsArray64(), out.offsets);
    copyIds(cells->GetConnectivityArray64(), out.connectivity);
  } else {
    copyIds(cells->GetOffsetsArray32(), out.offsets);
    copyIds(cells->GetConnectivityArray32(), out.connectivity);
  }
  return out;
}

PolyDataMesh meshFromPolyData(vtkPolyData* polyData) {
  PolyDataMesh mesh;
  if (!polyData) {
    throw awc::Error("mesh input: no vtkPolyData given");
  }
  if (const vtkIdType strips = polyData->GetNumberOfStrips(); strips > 0) {
    throw awc::Error("mesh input: " + std::to_string(strips) +
                     " triangle strip(s) found; the codec takes polygons only, "
                     "apply Triangulate (vtkTriangleFilter) first");
  }
  mesh.points = pointsAsDoubles(polyData->GetPoints());
  mesh.numPoints = int64_t(mesh.points.size() / 3);
  mesh.cells = polygonCells(polyData->GetPolys());
  return mesh;
}

} // namespace awc_vtk
