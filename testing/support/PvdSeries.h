// PvdSeries: loads the shared reference sequences (a .pvd collection of .vtp
// frames with fixed connectivity) into plain arrays for codec tests and
// benchmarks, so those never touch VTK themselves.
#pragma once

#include "awc/DataArray.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <string>
#include <vector>

namespace awc_testing {

struct Series {
  std::vector<double> times;               // one per frame, ascending
  std::vector<std::vector<double>> frames; // each 3 * numPoints doubles, xyz
  int64_t numPoints = 0;
  awc::PolygonCells cells;                 // shared by every frame
  std::string name;                        // the .pvd file name without extension
  // Per frame, its numeric point and cell arrays (loadPvdSeries withArrays).
  std::vector<std::vector<awc::DataArray>> arrays;
};

// Reads a .pvd collection: every DataSet entry's timestep and file (relative
// to the .pvd's folder), each .vtp through vtkXMLPolyDataReader, in timestep
// order.  Throws awc::Error naming the file on any problem (unreadable .pvd,
// missing or unreadable .vtp, a frame whose point count or connectivity
// differs from the first).  maxFrames < 0: all frames; else at most that many.
// withArrays: also every frame's numeric point and cell arrays (cell data
// of series whose cells are all polygons).
Series loadPvdSeries(const std::string& pvdPath, int maxFrames = -1, bool withArrays = false);

// The shared data directory: $AWC_SHARED_DATA if set, else
// <source>/../shared/data if it exists; an empty string if neither.
std::string sharedDataDir();

} // namespace awc_testing
