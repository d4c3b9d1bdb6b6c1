// awc_vtk::EncodeAhead: the writer's frames coded on a thread of their own,
// one frame deep, so that the pipeline reads (or computes) the next step
// while the codec codes this one.  Reading a step is one thread's work
// (a 1M-vertex .vtp takes 0.55-0.65 s here) that the pipeline otherwise
// does while the codec's threads wait.  Only addFrame runs on the thread;
// the caller waits for it before anything else touches the encoder
// (startSegment, finish, destruction), and a frame's error comes back from
// the next wait(), naming its step as the codec's messages do.
#pragma once

#include "awc/DataArray.h"
#include "awc/Encoder.h"

#include <exception>
#include <thread>
#include <vector>

namespace awc_vtk {

class EncodeAhead {
public:
  EncodeAhead() = default;
  ~EncodeAhead();  // waits; an error nobody asked for is dropped
  EncodeAhead(const EncodeAhead&) = delete;
  EncodeAhead& operator=(const EncodeAhead&) = delete;

  // Waits for the frame before (rethrowing its error), then starts coding
  // this one; the positions and arrays are the thread's until it is done.
  void addFrame(awc::Encoder& encoder, double time, std::vector<double> positions,
                std::vector<awc::DataArray> arrays);
  // The frame given last is coded; its error, if any, is thrown here once.
  void wait();
  // wait() without the error (the write is abandoned anyway).
  void drop() noexcept;

private:
  std::thread worker_;
  std::exception_ptr error_;
  std::vector<double> positions_;
  std::vector<awc::DataArray> arrays_;
};

} // namespace awc_vtk
