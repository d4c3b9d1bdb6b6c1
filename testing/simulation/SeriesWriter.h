// Writes a time series of triangle meshes as VTK XML: one .vtp per frame
// (binary, base64 inline, zlib-compressed, Float32 points, triangles, any
// number of named point and cell arrays) plus a .pvd collection whose
// timesteps are the frames' simulation times.  Each frame has a mesh of its
// own (point count and triangles; frames of an unchanged mesh share one
// triangle list), and the same arrays.  Every .vtp is read back with
// vtkXMLPolyDataReader and compared with what was written, every array bit
// for bit.
//
// Writing and checking run on threads of their own (one per frame at a
// time), so that they overlap the simulation of the next frames; VTK is used
// on those threads only, each with its own writer and reader.
#pragma once

#include <array>
#include <condition_variable>
#include <memory>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

namespace awc_sim {

// One named array of a frame: tuples x components values, stored in the file
// as Float32, Float64, Int32 or UInt8 (the element type of the vector).
struct DataArray {
  using Values = std::variant<std::vector<float>, std::vector<double>, std::vector<int32_t>,
                              std::vector<uint8_t>>;
  std::string name;
  int components = 1;
  Values values;
};

using Triangles = std::vector<std::array<int64_t, 3>>;

// What one .vtp holds.
struct FrameData {
  std::vector<float> xyz;                     // 3 * numPoints
  std::shared_ptr<const Triangles> triangles; // point ids, each in [0, numPoints)
  std::vector<DataArray> pointArrays;         // numPoints tuples each
  std::vector<DataArray> cellArrays;          // one tuple per triangle each
};

// The array with that name, or nullptr.
DataArray* findArray(std::vector<DataArray>& arrays, const std::string& name);

class SeriesWriter {
public:
  // Files are dir/<name>.pvd and dir/<name>_NNNN.vtp (at least 4 digits,
  // more when numFrames needs them).  dir is created if missing.  threads:
  // frames written at the same time; 0: one per core beyond the caller's,
  // 1 to 3.  The files do not depend on it.
  SeriesWriter(std::string dir, std::string name, int numFrames, int threads = 0);
  ~SeriesWriter();
  SeriesWriter(const SeriesWriter&) = delete;
  SeriesWriter& operator=(const SeriesWriter&) = delete;

  // Queues the next frame.  Every frame must carry the same arrays (names,
  // types, components, order) as the first; names are unique and non-empty
  // within the point and within the cell arrays; there is at least one
  // triangle, and every point id is in range.  Throws on a wrong frame,
  // and the first failure of an earlier frame (a file that could not be
  // written or does not read back identical).
  void writeFrame(double time, FrameData frame);

  // Waits for every queued frame, then writes the .pvd listing them all.
  // Throws on any failure.
  void finish();

  std::string pvdPath() const;
  int threads() const { return static_cast<int>(threads_.size()); }
  uint64_t bytesWritten() const { return bytes_; }
  // Seconds the writing threads spent writing and checking files, summed
  // over the threads.
  double writeSeconds() const { return writeSeconds_; }
  double writeCpuSeconds() const { return writeCpuSeconds_; }

private:
  struct Frame {
    int index;
    FrameData data;
  };
  // Name, element type (the variant's index) and components of each array.
  struct Layout {
    std::vector<std::string> names;
    std::vector<std::pair<size_t, int>> kinds;
    bool operator==(const Layout& o) const { return names == o.names && kinds == o.kinds; }
  };
  Layout layoutOf(const std::vector<DataArray>& arrays, size_t tuples, const char* where) const;
  void run();                            // a writing thread
  uint64_t writeOne(const Frame& frame); // VTK write + read-back check; file size
  std::string fileName(int index) const;
  void rethrow();

  std::string dir_, name_;
  int digits_;
  bool haveLayout_ = false;
  Layout pointLayout_, cellLayout_;
  std::vector<std::pair<double, std::string>> frames_; // time, file name of each queued frame
  uint64_t bytes_ = 0;
  double writeSeconds_ = 0, writeCpuSeconds_ = 0;

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Frame> queue_;
  int pending_ = 0; // queued and not yet written
  bool closing_ = false;
  std::exception_ptr error_;
  int queued_ = 0;
  std::vector<std::thread> threads_;
};

} // namespace awc_sim
