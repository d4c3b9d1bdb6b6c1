#include "SeriesWriter.h"

#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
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

vtkSmartPointer<vtkFloatArray> floatArray(const char* name, const std::vector<float>& values) {
  auto a = vtkSmartPointer<vtkFloatArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(values.size() / 3));
  std::memcpy(a->GetPointer(0), values.data(), values.size() * sizeof(float));
  return a;
}

bool sameFloats(vtkDataArray* a, const std::vector<float>& expected) {
  if (!a || a->GetDataType() != VTK_FLOAT || a->GetNumberOfComponents() != 3 ||
      static_cast<size_t>(a->GetNumberOfValues()) != expected.size())
    return false;
  auto* f = vtkFloatArray::SafeDownCast(a);
  return f && std::memcmp(f->GetPointer(0), expected.data(), expected.size() * sizeof(float)) == 0;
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

SeriesWriter::SeriesWriter(std::string dir, std::string name, int64_t numPoints,
                           std::vector<std::array<int64_t, 3>> triangles, int numFrames)
  : dir_(std::move(dir)), name_(std::move(name)), numPoints_(numPoints),
    triangles_(std::move(triangles)) {
  digits_ = 4;
  for (int n = numFrames - 1; n >= 10000; n /= 10) ++digits_;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw std::runtime_error("cannot create output folder '" + dir_ + "': " + ec.message());
  // A .pvd of an earlier run would list frames this run overwrites; the new
  // one appears only once every frame is written and checked.
  fs::remove(pvdPath(), ec);
  thread_ = std::thread([this] { run(); });
}

SeriesWriter::~SeriesWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SeriesWriter::rethrow() {
  if (error_) {
    std::exception_ptr e = error_;
    std::rethrow_exception(e);
  }
}

void SeriesWriter::writeFrame(double time, std::vector<float> xyz, std::vector<float> velocity) {
  const size_t n3 = static_cast<size_t>(numPoints_) * 3;
  if (xyz.size() != n3 || velocity.size() != n3)
    throw std::runtime_error("writeFrame: wrong array sizes");
  std::unique_lock<std::mutex> lock(mutex_);
  // A short queue: the simulation may run a few frames ahead, no more.
  changed_.wait(lock, [this] { return queue_.size() < 4 || error_; });
  rethrow();
  queue_.push_back(Frame{queued_++, time, std::move(xyz), std::move(velocity)});
  changed_.notify_all();
}

void SeriesWriter::run() {
  for (;;) {
    Frame frame;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return; // closing, nothing left
      frame = std::move(queue_.front());
    }
    try {
      if (!error_) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = threadCpuSeconds();
        writeOne(frame);
        writeCpuSeconds_ += threadCpuSeconds() - c0;
        writeSeconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.pop_front();
    }
    changed_.notify_all();
  }
}

std::string SeriesWriter::pvdPath() const { return (fs::path(dir_) / (name_ + ".pvd")).string(); }

void SeriesWriter::writeOne(const Frame& frame) {
  const std::vector<float>& xyz = frame.xyz;
  const std::vector<float>& velocity = frame.velocity;
  char index[32];
  std::snprintf(index, sizeof index, "%0*d", digits_, frame.index);
  const std::string fileName = name_ + "_" + index + ".vtp";
  const std::string path = (fs::path(dir_) / fileName).string();

  // Same cells, rebuilt from the one triangle list each frame.
  vtkNew<vtkCellArray> polys;
  {
    vtkNew<vtkIdTypeArray> offsets, connectivity;
    offsets->SetNumberOfValues(static_cast<vtkIdType>(triangles_.size() + 1));
    connectivity->SetNumberOfValues(static_cast<vtkIdType>(triangles_.size() * 3));
    for (size_t i = 0; i < triangles_.size(); ++i) {
      offsets->SetValue(static_cast<vtkIdType>(i), static_cast<vtkIdType>(3 * i));
      for (int k = 0; k < 3; ++k)
        connectivity->SetValue(static_cast<vtkIdType>(3 * i + k), triangles_[i][k]);
    }
    offsets->SetValue(static_cast<vtkIdType>(triangles_.size()),
                      static_cast<vtkIdType>(3 * triangles_.size()));
    polys->SetData(offsets, connectivity);
  }
  vtkNew<vtkPoints> points;
  points->SetData(floatArray("Points", xyz));
  vtkNew<vtkPolyData> mesh;
  mesh->SetPoints(points);
  mesh->SetPolys(polys);
  mesh->GetPointData()->AddArray(floatArray("Velocity", velocity));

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

  // Read back and compare with what went in.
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
  if (back->GetNumberOfPoints() != numPoints_) fail("point count");
  if (!back->GetPoints() || !sameFloats(back->GetPoints()->GetData(), xyz)) fail("points");
  if (!sameFloats(back->GetPointData()->GetArray("Velocity"), velocity)) fail("Velocity");
  vtkCellArray* cells = back->GetPolys();
  if (!cells || cells->GetNumberOfCells() != static_cast<vtkIdType>(triangles_.size()) ||
      back->GetNumberOfVerts() != 0 || back->GetNumberOfLines() != 0 ||
      back->GetNumberOfStrips() != 0)
    fail("cell count");
  {
    vtkNew<vtkIdTypeArray> conn;
    cells->ExportLegacyFormat(conn);
    if (conn->GetNumberOfValues() != static_cast<vtkIdType>(4 * triangles_.size()))
      fail("cell sizes");
    for (size_t i = 0; i < triangles_.size(); ++i) {
      const vtkIdType* c = conn->GetPointer(static_cast<vtkIdType>(4 * i));
      if (c[0] != 3 || c[1] != triangles_[i][0] || c[2] != triangles_[i][1] ||
          c[3] != triangles_[i][2])
        fail("connectivity");
    }
  }

  bytes_ += static_cast<uint64_t>(fs::file_size(path));
  frames_.emplace_back(frame.time, fileName);
}

void SeriesWriter::finish() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return queue_.empty(); });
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
