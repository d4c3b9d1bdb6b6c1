#include "PvdSeries.h"

#include "vtkAWCArrayAdapter.h"
#include "vtkAWCMeshAdapter.h"

#include "awc/Error.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkNew.h"
#include "vtkCellData.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkXMLDataElement.h"
#include "vtkXMLDataParser.h"
#include "vtkXMLPolyDataReader.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace fs = std::filesystem;

namespace awc_testing {

namespace {

struct Entry {
  double time;
  fs::path file;
};

// VTK readers report problems through ErrorEvent rather than by throwing;
// collecting the text lets the awc::Error say why, and keeps it off stderr.
struct ErrorCollector {
  std::string text;
  vtkNew<vtkCallbackCommand> command;
  ErrorCollector() {
    command->SetClientData(this);
    command->SetCallback([](vtkObject*, unsigned long, void* self, void* callData) {
      auto* collector = static_cast<ErrorCollector*>(self);
      if (callData) {
        collector->text += static_cast<const char*>(callData);
      }
    });
  }
  void watch(vtkObject* object) {
    object->AddObserver(vtkCommand::ErrorEvent, command);
    object->AddObserver(vtkCommand::WarningEvent, command);
  }
};

std::vector<Entry> readCollection(const fs::path& pvd) {
  std::error_code ec;
  if (!fs::is_regular_file(pvd, ec)) {
    throw awc::Error("pvd series: " + pvd.string() + ": no such file");
  }
  ErrorCollector errors; // outlives the parser that calls back into it
  vtkNew<vtkXMLDataParser> parser;
  errors.watch(parser);
  parser->SetFileName(pvd.string().c_str());
  if (!parser->Parse() || !parser->GetRootElement()) {
    throw awc::Error("pvd series: " + pvd.string() + ": not valid XML " + errors.text);
  }
  vtkXMLDataElement* collection = parser->GetRootElement()->FindNestedElementWithName("Collection");
  if (!collection) {
    throw awc::Error("pvd series: " + pvd.string() + ": no <Collection> element");
  }

  std::vector<Entry> entries;
  for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* dataSet = collection->GetNestedElement(i);
    if (std::string(dataSet->GetName()) != "DataSet") {
      continue;
    }
    const char* file = dataSet->GetAttribute("file");
    double time = 0.0;
    if (!file || !dataSet->GetScalarAttribute("timestep", time)) {
      throw awc::Error("pvd series: " + pvd.string() + ": DataSet entry " + std::to_string(i) +
                       " lacks a file or timestep attribute");
    }
    int part = 0;
    if (dataSet->GetScalarAttribute("part", part) && part != 0) {
      // One surface per time step is all the codec handles.
      throw awc::Error("pvd series: " + pvd.string() + ": multi-part collections are not supported");
    }
    const fs::path path = fs::path(file).is_absolute() ? fs::path(file) : pvd.parent_path() / file;
    entries.push_back({time, path});
  }
  if (entries.empty()) {
    throw awc::Error("pvd series: " + pvd.string() + ": no DataSet entries");
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.time < b.time; });
  return entries;
}

awc_vtk::PolyDataMesh readFrame(const fs::path& vtp, std::vector<awc::DataArray>* arrays = nullptr) {
  std::error_code ec;
  if (!fs::is_regular_file(vtp, ec)) {
    throw awc::Error("pvd series: " + vtp.string() + ": no such file");
  }
  ErrorCollector errors; // outlives the reader that calls back into it
  vtkNew<vtkXMLPolyDataReader> reader;
  errors.watch(reader);
  reader->SetFileName(vtp.string().c_str());
  reader->Update();
  vtkPolyData* polyData = reader->GetOutput();
  if (!errors.text.empty() || !polyData || polyData->GetNumberOfPoints() == 0) {
    throw awc::Error("pvd series: " + vtp.string() + ": cannot read as VTK XML PolyData " +
                     errors.text);
  }
  if (arrays) {
    const int64_t cells = polyData->GetNumberOfCells();
    if (polyData->GetNumberOfPolys() != cells && polyData->GetCellData()->GetNumberOfArrays() > 0) {
      throw awc::Error("pvd series: " + vtp.string() + ": cell arrays on a mesh with non-polygon cells");
    }
    for (auto [data, association] : {std::make_pair(static_cast<vtkFieldData*>(polyData->GetPointData()), awc::Association::Point),
                                      std::make_pair(static_cast<vtkFieldData*>(polyData->GetCellData()), awc::Association::Cell)}) {
      for (int i = 0; i < data->GetNumberOfArrays(); ++i) {
        awc::DataArray a;
        if (awc_vtk::toCodecArray(data->GetAbstractArray(i), association, {}, a)) {
          arrays->push_back(std::move(a));
        }
      }
    }
  }
  try {
    return awc_vtk::meshFromPolyData(polyData);
  } catch (const awc::Error& e) {
    throw awc::Error("pvd series: " + vtp.string() + ": " + e.what());
  }
}

} // namespace

Series loadPvdSeries(const std::string& pvdPath, int maxFrames, bool withArrays) {
  const fs::path pvd(pvdPath);
  std::vector<Entry> entries = readCollection(pvd);
  if (maxFrames >= 0 && size_t(maxFrames) < entries.size()) {
    entries.resize(size_t(maxFrames));
  }

  Series series;
  series.name = pvd.stem().string();
  for (const Entry& entry : entries) {
    std::vector<awc::DataArray> arrays;
    awc_vtk::PolyDataMesh frame = readFrame(entry.file, withArrays ? &arrays : nullptr);
    if (withArrays) {
      series.arrays.push_back(std::move(arrays));
    }
    if (series.frames.empty()) {
      series.numPoints = frame.numPoints;
      series.cells = std::move(frame.cells);
    } else if (frame.numPoints != series.numPoints) {
      throw awc::Error("pvd series: " + entry.file.string() + ": " +
                       std::to_string(frame.numPoints) + " points, the first frame has " +
                       std::to_string(series.numPoints));
    } else if (frame.cells.offsets != series.cells.offsets ||
               frame.cells.connectivity != series.cells.connectivity) {
      // The codec compresses one connectivity for the whole sequence.
      throw awc::Error("pvd series: " + entry.file.string() +
                       ": connectivity differs from the first frame");
    }
    series.times.push_back(entry.time);
    series.frames.push_back(std::move(frame.points));
  }
  return series;
}

std::string sharedDataDir() {
  if (const char* env = std::getenv("AWC_SHARED_DATA"); env && *env) {
    return env;
  }
  const fs::path candidate = fs::path(AWC_SOURCE_DIR) / ".." / "shared" / "data";
  std::error_code ec;
  if (fs::is_directory(candidate, ec)) {
    const fs::path tidy = fs::weakly_canonical(candidate, ec); // drop the ".."
    return (ec ? candidate : tidy).string();
  }
  return {};
}

} // namespace awc_testing
