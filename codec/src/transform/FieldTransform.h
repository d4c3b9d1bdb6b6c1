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

#include "entropy/BitplaneCoder.h"
#include "awc/FieldCoding.h"
#include "transform/WaveletTransform.h"
#include "parallel/WorkPool.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

namespace awc {

class FieldTransform {
public:
  FieldTransform() = default;
  FieldTransform(const WaveletTransform* geometry, int components);

  size_t numCoefficients() const { return size_t(w_->numBase() + w_->numDetails()) * size_t(k_); }

  // values: numVertices x k (VTK's tuple order); c: numCoefficients().
  void analyze(const double* values, double* c) const;
  void synthesize(const double* c, double* values) const;

  // The closed-loop counterpart of analyze/synthesize, for error-bounded
  // quantization on the hierarchy.  Values are visited in coefficient order
  // (base values, then details coarse to fine); each is predicted from
  // values already reconstructed -- the stencil over this frame's coarser
  // vertices, plus, given the previous frame's reconstruction, that frame's
  // detail at the vertex (0 for base values: the previous value itself) --
  // and out[value] = reconstruct(coefficient, value, prediction).  Levels
  // of at least kMinParallelLevel coefficients run in parallel, so
  // reconstruct must be safe to call concurrently for different values.
  // temporalWeight scales the previous frame's detail in the prediction of
  // details (1: all of it; base values always predict from the previous
  // value itself).  previous: float or double (a decoder reads its state
  // in the array's own type; the values are the same).
  template <class Prev, class Reconstruct>
  void predictClosedLoop(const Prev* previous, double* out, Reconstruct reconstruct,
                         double temporalWeight = 1.0) const;
  // The least-squares weight of the previous frame's details in this
  // frame's (open loop, both from the values given), clamped to [0, 1].
  double temporalWeight(const double* values, const double* previous) const;

  // Bit-plane layout: a detail's significance is coded under its parent's
  // (the vertex it collapsed onto) same component and its own previous
  // component, as the geometry does.
  const BitplaneLayout& layout() const { return layout_; }

private:
  void synthesizeOne(int32_t i, const double* det, double* values) const;
  const WaveletTransform* w_ = nullptr;
  int k_ = 1;
  std::vector<double> invBaseScale_;  // 1 / the geometry's baseScale() (the details' inverse is the geometry's)
  BitplaneLayout layout_;
};

// The field transforms of one file, one per component count (they share the
// geometry's stencils and differ only in their layout).
class FieldTransformSet {
public:
  // The transform field f is coded with; nullptr for cell, integer and
  // lossless arrays, which have none.
  const FieldTransform* forField(const WaveletTransform& geometry, const FieldInfo& f);

private:
  std::map<int, std::unique_ptr<FieldTransform>> byComponents_;
};

// Parent/sibling significance contexts of the details of a coefficient
// vector that holds k values per vertex from entry `first` on, coarse to
// fine: a detail's parent is the same component of the detail of the vertex
// it collapsed onto (the first of its ring, on a coarser level, so coded
// earlier), its sibling its own previous component.  The geometry (k = 3,
// after base motion and base residuals) and the fields share it.
void addParentContexts(const WaveletTransform& w, size_t first, size_t k, BitplaneLayout& layout);

template <class Prev, class Reconstruct>
void FieldTransform::predictClosedLoop(const Prev* previous, double* out, Reconstruct reconstruct,
                                       double temporalWeight) const {
  const size_t k = size_t(k_), nb = size_t(w_->numBase());
  const auto& bv = w_->baseVertex();
  const auto& so = w_->stencilOffsets();
  const auto& sv = w_->stencilVertices();
  const auto& sw = w_->stencilWeights();
  const auto& dv = w_->detailVertex();
  const auto& lo = w_->levelOffsets();
  for (size_t i = 0; i < nb; ++i)
    for (size_t a = 0; a < k; ++a) {
      const size_t value = k * size_t(bv[i]) + a;
      out[value] = reconstruct(k * i + a, value, previous ? double(previous[value]) : 0.0);
    }
  auto one = [&](int32_t i) {
    // One walk over the stencil for every component (k <= 9: vectors and
    // tensors), as synthesize does.
    double p[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, q[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    const size_t kk = std::min<size_t>(k, 9);
    for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) {
      const size_t at = k * size_t(sv[size_t(s)]);
      const double w = sw[size_t(s)];
      for (size_t a = 0; a < kk; ++a) p[a] += w * out[at + a];
      if (previous)
        for (size_t a = 0; a < kk; ++a) q[a] += w * double(previous[at + a]);
    }
    const size_t base = k * size_t(dv[size_t(i)]);
    for (size_t a = 0; a < k; ++a) {
      double pa = p[a < 9 ? a : 0], qa = q[a < 9 ? a : 0];
      if (a >= 9) {  // wide arrays: their own walk per component
        pa = qa = 0;
        for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) {
          const size_t at = k * size_t(sv[size_t(s)]) + a;
          pa += sw[size_t(s)] * out[at];
          if (previous) qa += sw[size_t(s)] * double(previous[at]);
        }
      }
      const size_t value = base + a;
      out[value] =
          reconstruct(k * (nb + size_t(i)) + a, value, previous ? pa + temporalWeight * (double(previous[value]) - qa) : pa);
    }
  };
  const int32_t L = w_->numLevels();
  for (int32_t l = 0; l < L; ++l) {
    const int32_t b = lo[size_t(l)], e = lo[size_t(l) + 1];
    if (e - b < WaveletTransform::kMinParallelLevel) {
      for (int32_t i = b; i < e; ++i) one(i);
      continue;
    }
    WorkPool::shared().parallelFor(
        e - b, WaveletTransform::kParallelGrain,
        [&](int64_t s, int64_t t) {
          for (int64_t i = b + s; i < b + t; ++i) one(int32_t(i));
        },
        WorkPool::Split::ByThread);
  }
}

} // namespace awc
