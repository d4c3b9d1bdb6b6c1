// FieldTransform: the geometry's wavelet transform applied to a per-vertex
// field of k components (scalars, vectors, tensors), one scalar transform
// per component in world axes.  It reuses the WaveletTransform's prediction
// stencils and area normalization (everything that depends only on M_par),
// so a field costs no extra static data; there is no local frame, because a
// field's components are not a direction on the surface.
//
// Coefficient vector of one frame, in coding order (coarse to fine):
//   [ base values (numBase x k) | details (numDetails x k) ]
// components interleaved per vertex; base values times the base scale,
// details d_i = scale_i (f(v_i) - P[f](v_i)).
#pragma once

#include "awc/BitplaneCoder.h"
#include "awc/WaveletTransform.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace awc {

class FieldTransform {
public:
  FieldTransform() = default;
  FieldTransform(const WaveletTransform* geometry, int components);

  int components() const { return k_; }
  size_t numBaseValues() const { return size_t(w_->numBase()) * size_t(k_); }
  size_t numCoefficients() const { return size_t(w_->numBase() + w_->numDetails()) * size_t(k_); }

  // values: numVertices x k (VTK's tuple order); c: numCoefficients().
  void analyze(const double* values, double* c) const;
  void synthesize(const double* c, double* values) const;

  // Bit-plane layout: a detail's significance is coded under its parent's
  // (the vertex it collapsed onto) same component and its own previous
  // component, as the geometry does.
  const BitplaneLayout& layout() const { return layout_; }

private:
  void synthesizeOne(int32_t i, const double* det, double* values) const;
  const WaveletTransform* w_ = nullptr;
  int k_ = 1;
  std::vector<double> invScale_, invBaseScale_;
  BitplaneLayout layout_;
};

} // namespace awc
