// Writes a time series of one triangle mesh with fixed connectivity as VTK
// XML: one .vtp per frame (binary, base64 inline, zlib-compressed, Float32
// points and a 3-component Float32 point array "Velocity") plus a .pvd
// collection whose timesteps are the frames' simulation times.  Every .vtp is
// read back with vtkXMLPolyDataReader and compared with what was written.
//
// Writing and checking run on a thread of their own, so that they overlap
// the simulation of the next frames; VTK is used on that thread only.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace awc_sim {

class SeriesWriter {
public:
  // Files are dir/<name>.pvd and dir/<name>_NNNN.vtp (at least 4 digits,
  // more when numFrames needs them).  dir is created if missing.
  SeriesWriter(std::string dir, std::string name, int64_t numPoints,
               std::vector<std::array<int64_t, 3>> triangles, int numFrames);
  ~SeriesWriter();
  SeriesWriter(const SeriesWriter&) = delete;
  SeriesWriter& operator=(const SeriesWriter&) = delete;

  // Queues the next frame; xyz and velocity: 3 * numPoints floats each.
  // Throws the first failure of an earlier frame (a file that could not be
  // written or does not read back identical).
  void writeFrame(double time, std::vector<float> xyz, std::vector<float> velocity);

  // Waits for every queued frame, then writes the .pvd listing them all.
  // Throws on any failure.
  void finish();

  std::string pvdPath() const;
  uint64_t bytesWritten() const { return bytes_; }
  // Seconds the writing thread spent writing and checking files.
  double writeSeconds() const { return writeSeconds_; }
  double writeCpuSeconds() const { return writeCpuSeconds_; }

private:
  struct Frame {
    int index;
    double time;
    std::vector<float> xyz, velocity;
  };
  void run();                       // the writing thread
  void writeOne(const Frame& frame); // VTK write + read-back check
  void rethrow();

  std::string dir_, name_;
  int64_t numPoints_;
  std::vector<std::array<int64_t, 3>> triangles_;
  int digits_;
  std::vector<std::pair<double, std::string>> frames_; // time, file name
  uint64_t bytes_ = 0;
  double writeSeconds_ = 0, writeCpuSeconds_ = 0;

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Frame> queue_;
  bool closing_ = false;
  std::exception_ptr error_;
  int queued_ = 0;
  std::thread thread_;
};

} // namespace awc_sim
