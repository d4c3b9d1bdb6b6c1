#include "vtkAWCEncodeAhead.h"

#include <utility>

namespace awc_vtk {

EncodeAhead::~EncodeAhead() {
  this->drop();
}

void EncodeAhead::addFrame(awc::Encoder& encoder, double time, std::vector<double> positions,
                           std::vector<awc::DataArray> arrays) {
  this->wait();
  positions_ = std::move(positions);
  arrays_ = std::move(arrays);
  worker_ = std::thread([this, &encoder, time] {
    try {
      encoder.addFrame(time, positions_.data(), arrays_);
    } catch (...) {
      error_ = std::current_exception();
    }
  });
}

void EncodeAhead::wait() {
  if (worker_.joinable()) {
    worker_.join();
  }
  positions_.clear();
  arrays_.clear();
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void EncodeAhead::drop() noexcept {
  try {
    this->wait();
  } catch (...) {  // the write is abandoned: its error is not wanted
  }
}

} // namespace awc_vtk
