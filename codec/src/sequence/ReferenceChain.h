// ReferenceChain: the reference a frame's coefficients are differences to,
// kept the same way by the encoder and the decoder (DESIGN, "Frame coding"):
// before an I-frame M_par's base coordinates and zero details; after each
// frame, that frame reconstructed from its coefficients at the reference
// cut.  One implementation, so the two sides cannot drift apart.
//
// Format 6: a P-frame may predict parts of itself to second order, as the
// linear extrapolation 2 R(t-1) - R(t-2) of the two previous
// reconstructions (smooth motion: a swinging cloth, a rolling ball), part
// by part as its predictor mask says: bit 0 the base coordinates, bit 1 + l
// detail level l (coarse to fine).  predict() applies a frame's mask before
// reconstruct(); advance() / adopt() then make that frame R(t-1).
#pragma once

#include "sequence/SequenceModel.h"

#include <cstdint>
#include <vector>

namespace awc {

class ReferenceChain {
public:
  // Sizes for the model; the chain starts as before an I-frame.
  void init(const SequenceModel& m);
  // The reference of an I-frame: M_par's base, zero details.
  void restart(const SequenceModel& m);
  // Frames reconstructed since the last restart: a mask needs two.
  int depth() const { return depth_; }
  // The bits a mask may use for this model (base, then each detail level).
  static uint32_t allParts(const SequenceModel& m);
  // The next frame's reference under `mask` (0: first order, R(t-1) itself).
  // Needs depth() >= 2 for a nonzero mask, and mask within allParts(m).
  void predict(const SequenceModel& m, uint32_t mask);
  // base/det of the frame whose coefficients are c, on the predicted reference.
  void reconstruct(const SequenceModel& m, const double* c, double* base, double* det) const {
    m.fromCoefficients(c, base_, detail_, base, det);
  }
  // The frame with coefficients c becomes R(t-1) (the previous one R(t-2)).
  void advance(const SequenceModel& m, const double* c);
  // As advance(), for a frame already reconstructed into base/det (which
  // receive old buffers: they are scratch to the caller).
  void adopt(std::vector<double>& base, std::vector<double>& det);
  // The predicted reference.
  const double* base() const { return base_; }
  const double* detail() const { return detail_; }

private:
  std::vector<double> lastBase_, lastDetail_;      // R(t-1)
  std::vector<double> beforeBase_, beforeDetail_;  // R(t-2)
  std::vector<double> predBase_, predDetail_;      // a second-order prediction
  std::vector<double> scratchBase_, scratchDetail_;
  const double* base_ = nullptr;
  const double* detail_ = nullptr;
  int depth_ = 0;
  void firstOrder() { base_ = lastBase_.data(), detail_ = lastDetail_.data(); }
};

} // namespace awc
