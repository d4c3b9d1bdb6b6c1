// ReferenceChain: the reference a frame's coefficients are differences to,
// kept the same way by the encoder and the decoder (DESIGN, "Frame coding"):
// before an I-frame M_par's base coordinates and zero details; after each
// frame, that frame reconstructed from its coefficients at the reference
// cut.  One implementation, so the two sides cannot drift apart.
#pragma once

#include "sequence/SequenceModel.h"

#include <vector>

namespace awc {

class ReferenceChain {
public:
  // Sizes for the model; the chain starts as before an I-frame.
  void init(const SequenceModel& m);
  // The reference of an I-frame: M_par's base, zero details.
  void restart(const SequenceModel& m);
  // base/det of the frame whose coefficients are c, on this reference.
  void reconstruct(const SequenceModel& m, const double* c, double* base, double* det) const {
    m.fromCoefficients(c, base_.data(), detail_.data(), base, det);
  }
  // The frame with coefficients c becomes the reference of the next one.
  void advance(const SequenceModel& m, const double* c);
  // As advance(), for a frame already reconstructed into base/det (which
  // receive the old reference: they are scratch to the caller).
  void adopt(std::vector<double>& base, std::vector<double>& det) {
    base_.swap(base);
    detail_.swap(det);
  }
  const double* base() const { return base_.data(); }
  const double* detail() const { return detail_.data(); }

private:
  std::vector<double> base_, detail_, scratchBase_, scratchDetail_;
};

} // namespace awc
