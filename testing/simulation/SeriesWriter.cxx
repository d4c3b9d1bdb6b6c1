#include "SeriesWriter.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include <time.h>

namespace fs = std::filesystem;

namespace awc_sim {

namespace {

// Turns VTK's error and warning events into a flag plus the message, instead
// of only text on stderr.
class ErrorCatcher : public vtkCommand {
public:
  static ErrorCatcher* New() { return new ErrorCatcher; }
  void Execute(vtkObject*, unsigned long, void* data) override {
    failed = true;
    if (data) message += static_cast<const char*>(data);
  }
  bool failed = false;
  std::string message;
};

// The VTK array class of each element type DataArray can hold.
template <class T> struct VtkArrayOf;
template <> struct VtkArrayOf<float> { using type = vtkFloatArray; };
template <> struct VtkArrayOf<double> { using type = vtkDoubleArray; };
template <> struct VtkArrayOf<int32_t> { using type = vtkIntArray; };
template <> struct VtkArrayOf<uint8_t> { using type = vtkUnsignedCharArray; };
static_assert(sizeof(int) == sizeof(int32_t), "vtkIntArray must hold 32-bit integers");

template <class T>
vtkSmartPointer<vtkDataArray> makeArray(const char* name, int components,
                                        const std::vector<T>& values) {
  auto a = vtkSmartPointer<typename VtkArrayOf<T>::type>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size() / static_cast<size_t>(components)));
  std::memcpy(a->GetPointer(0), values.data(), values.size() * sizeof(T));
  return a;
}

vtkSmartPointer<vtkDataArray> makeArray(const DataArray& d) {
  return std::visit([&](const auto& v) { return makeArray(d.name.c_str(), d.components, v); },
                    d.values);
}

// a holds exactly these values: same element type, components and count,
// same bits.
template <class T>
bool sameValues(vtkDataArray* a, int components, const std::vector<T>& expected) {
  auto* typed = VtkArrayOf<T>::type::SafeDownCast(a);
  return typed && a->GetNumberOfComponents() == components &&
         static_cast<size_t>(a->GetNumberOfValues()) == expected.size() &&
         std::memcmp(typed->GetPointer(0), expected.data(), expected.size() * sizeof(T)) == 0;
}

bool sameValues(vtkDataArray* a, const DataArray& d) {
  return std::visit([&](const auto& v) { return sameValues(a, d.components, v); }, d.values);
}

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string pvdEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

} // namespace

SeriesWriter::SeriesWriter(std::string dir, std::string name, int numFrames, int threads)
  : dir_(std::move(dir)), name_(std::move(name)) {
  digits_ = 4;
  for (int n = numFrames - 1; n >= 10000; n /= 10) ++digits_;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw std::runtime_error("cannot create output folder '" + dir_ + "': " + ec.message());
  // A .pvd of an earlier run would list frames this run overwrites; the new
  // one appears only once every frame is written and checked.
  fs::remove(pvdPath(), ec);
  // Writing and checking a frame costs more than simulating it (VTK's
  // ranges, zlib, base64 and parsing): spare cores take several at a time.
  if (threads <= 0)
    threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()) - 1, 1, 3);
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { run(); });
}

SeriesWriter::~SeriesWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  for (std::thread& t : threads_)
    if (t.joinable()) t.join();
}

void SeriesWriter::rethrow() {
  if (error_) {
    std::exception_ptr e = error_;
    std::rethrow_exception(e);
  }
}

DataArray* findArray(std::vector<DataArray>& arrays, const std::string& name) {
  for (DataArray& a : arrays)
    if (a.name == name) return &a;
  return nullptr;
}

SeriesWriter::Layout SeriesWriter::layoutOf(const std::vector<DataArray>& arrays, size_t tuples,
                                            const char* where) const {
  Layout layout;
  std::unordered_set<std::string> seen;
  for (const DataArray& a : arrays) {
    const std::string what = std::string("writeFrame: ") + where + " array '" + a.name + "'";
    if (a.name.empty()) throw std::runtime_error(std::string("writeFrame: a ") + where + " array without a name");
    if (!seen.insert(a.name).second) throw std::runtime_error(what + " given twice");
    if (a.components < 1) throw std::runtime_error(what + ": no components");
    const size_t size = std::visit([](const auto& v) { return v.size(); }, a.values);
    if (size != tuples * static_cast<size_t>(a.components))
      throw std::runtime_error(what + ": " + std::to_string(size) + " values, expected " +
                               std::to_string(tuples) + " x " + std::to_string(a.components));
    layout.names.push_back(a.name);
    layout.kinds.emplace_back(a.values.index(), a.components);
  }
  return layout;
}

void SeriesWriter::writeFrame(double time, FrameData data) {
  const std::string frameName = "writeFrame: frame " + std::to_string(queued_);
  if (data.xyz.size() % 3 != 0 || data.xyz.empty())
    throw std::runtime_error(frameName + ": " + std::to_string(data.xyz.size()) +
                             " coordinates, not 3 per point");
  const size_t numPoints = data.xyz.size() / 3;
  if (!data.triangles || data.triangles->empty())
    throw std::runtime_error(frameName + ": no triangles");
  for (const auto& t : *data.triangles)
    for (int64_t id : t)
      if (id < 0 || static_cast<size_t>(id) >= numPoints)
        throw std::runtime_error(frameName + ": point id " + std::to_string(id) +
                                 " out of range (" + std::to_string(numPoints) + " points)");
  const Layout points = layoutOf(data.pointArrays, numPoints, "point");
  const Layout cells = layoutOf(data.cellArrays, data.triangles->size(), "cell");
  // Every .vtp of a series carries the same arrays.
  if (!haveLayout_) {
    pointLayout_ = points;
    cellLayout_ = cells;
    haveLayout_ = true;
  } else if (!(points == pointLayout_) || !(cells == cellLayout_)) {
    throw std::runtime_error("writeFrame: frame " + std::to_string(queued_) +
                             " has other arrays than frame 0 (names, types or components)");
  }
  std::unique_lock<std::mutex> lock(mutex_);
  // A short queue: the simulation may run a few frames ahead, no more.
  changed_.wait(lock, [this] { return pending_ < 3 + threads() || error_; });
  rethrow();
  frames_.emplace_back(time, fileName(queued_));
  queue_.push_back(Frame{queued_++, std::move(data)});
  ++pending_;
  changed_.notify_all();
}

void SeriesWriter::run() {
  for (;;) {
    Frame frame;
    bool skip;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return; // closing, nothing left
      frame = std::move(queue_.front());
      queue_.pop_front();
      skip = error_ != nullptr; // after a failure, the rest is not written
    }
    uint64_t bytes = 0;
    double wall = 0, cpu = 0;
    std::exception_ptr failure;
    if (!skip) {
      try {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = threadCpuSeconds();
        bytes = writeOne(frame);
        cpu = threadCpuSeconds() - c0;
        wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } catch (...) {
        failure = std::current_exception();
      }
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (failure && !error_) error_ = failure;
      bytes_ += bytes;
      writeSeconds_ += wall;
      writeCpuSeconds_ += cpu;
      --pending_;
    }
    changed_.notify_all();
  }
}

std::string SeriesWriter::fileName(int index) const {
  char digits[32];
  std::snprintf(digits, sizeof digits, "%0*d", digits_, index);
  return name_ + "_" + digits + ".vtp";
}

std::string SeriesWriter::pvdPath() const { return (fs::path(dir_) / (name_ + ".pvd")).string(); }

uint64_t SeriesWriter::writeOne(const Frame& frame) {
  const FrameData& data = frame.data;
  const Triangles& triangles = *data.triangles;
  const vtkIdType numPoints = static_cast<vtkIdType>(data.xyz.size() / 3);
  const std::string path = (fs::path(dir_) / fileName(frame.index)).string();

  vtkNew<vtkCellArray> polys;
  {
    vtkNew<vtkIdTypeArray> offsets, connectivity;
    offsets->SetNumberOfValues(static_cast<vtkIdType>(triangles.size() + 1));
    connectivity->SetNumberOfValues(static_cast<vtkIdType>(triangles.size() * 3));
    for (size_t i = 0; i < triangles.size(); ++i) {
      offsets->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(3 * i));
      for (int k = 0; k < 3; ++k)
        connectivity->SetValue(static_cast<vtkIdType>(3 * i + k), triangles[i][k]);
    }
    offsets->SetValue(static_cast<vtkIdType>(triangles.size()),
                      static_cast<vtkIdType>(3 * triangles.size()));
    polys->SetData(offsets, connectivity);
  }
  vtkNew<vtkPoints> points;
  points->SetData(makeArray("Points", 3, data.xyz));
  vtkNew<vtkPolyData> mesh;
  mesh->SetPoints(points);
  mesh->SetPolys(polys);
  for (const DataArray& a : data.pointArrays) mesh->GetPointData()->AddArray(makeArray(a));
  for (const DataArray& a : data.cellArrays) mesh->GetCellData()->AddArray(makeArray(a));

  vtkNew<ErrorCatcher> writeErrors;
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->AddObserver(vtkCommand::ErrorEvent, writeErrors);
  writer->SetFileName(path.c_str());
  writer->SetInputData(mesh);
  // Binary inline (base64) data: Debian's ParaView 5.11 fails to read raw
  // appended data back, so no appended section at all.
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToZLib();
  // Level 1: a few percent larger than the default 5 (the float arrays hardly
  // compress at all) and much faster.
  writer->SetCompressionLevel(1);
  writer->SetHeaderTypeToUInt64();
  if (writer->Write() != 1 || writeErrors->failed)
    throw std::runtime_error("cannot write '" + path + "': " + writeErrors->message);

  // Read back and compare with what went in: the points and every array bit
  // for bit, no array more, the triangles.
  vtkNew<ErrorCatcher> readErrors;
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->AddObserver(vtkCommand::ErrorEvent, readErrors);
  reader->AddObserver(vtkCommand::WarningEvent, readErrors);
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* back = reader->GetOutput();
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("'" + path + "' does not read back: " + what + " " +
                             readErrors->message);
  };
  if (readErrors->failed || !back) fail("reader error");
  if (back->GetNumberOfPoints() != numPoints) fail("point count");
  if (!back->GetPoints() || !sameValues(back->GetPoints()->GetData(), 3, data.xyz)) fail("points");
  auto sameArrays = [&](vtkFieldData* got, const std::vector<DataArray>& expected,
                        const char* where) {
    if (got->GetNumberOfArrays() != static_cast<int>(expected.size()))
      fail(std::string("number of ") + where + " arrays");
    for (const DataArray& a : expected)
      if (!sameValues(got->GetArray(a.name.c_str()), a))
        fail(std::string(where) + " array '" + a.name + "'");
  };
  sameArrays(back->GetPointData(), data.pointArrays, "point");
  sameArrays(back->GetCellData(), data.cellArrays, "cell");
  vtkCellArray* cells = back->GetPolys();
  if (!cells || cells->GetNumberOfCells() != static_cast<vtkIdType>(triangles.size()) ||
      back->GetNumberOfVerts() != 0 || back->GetNumberOfLines() != 0 ||
      back->GetNumberOfStrips() != 0)
    fail("cell count");
  {
    vtkNew<vtkIdTypeArray> conn;
    cells->ExportLegacyFormat(conn);
    if (conn->GetNumberOfValues() != static_cast<vtkIdType>(4 * triangles.size()))
      fail("cell sizes");
    for (size_t i = 0; i < triangles.size(); ++i) {
      const vtkIdType* c = conn->GetPointer(static_cast<vtkIdType>(4 * i));
      if (c[0] != 3 || c[1] != triangles[i][0] || c[2] != triangles[i][1] ||
          c[3] != triangles[i][2])
        fail("connectivity");
    }
  }

  return static_cast<uint64_t>(fs::file_size(path));
}

void SeriesWriter::finish() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return pending_ == 0; });
    rethrow();
  }
  const std::string path = pvdPath();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp + "'");
    out << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<Collection>\n";
    char t[64];
    for (const auto& [time, file] : frames_) {
      std::snprintf(t, sizeof t, "%.17g", time);
      out << "<DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\""
          << pvdEscape(file) << "\"/>\n";
    }
    out << "</Collection>\n</VTKFile>\n";
    if (!out.flush()) throw std::runtime_error("cannot write '" + tmp + "'");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp + "': " + ec.message());
  bytes_ += static_cast<uint64_t>(fs::file_size(path));
}

} // namespace awc_sim
