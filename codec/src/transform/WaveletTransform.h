// WaveletTransform: the analysis W and synthesis W^-1 of the paper (section 3.2)
// over a ProgressiveHierarchy, with the anisotropic second-difference predictor
// (DESIGN 2.2) and detail vectors in local frames, area-normalized (DESIGN 2.3).
//
// Everything that depends only on M_par -- prediction weights, one-ring masks
// for the frames, normalization scales -- is precomputed into flat CSR arrays
// at build time, so the per-frame work is a sparse product per batch and no
// allocation.  Coefficients are ordered coarse to fine: batch numBatches-1
// (removed last) first, and by ascending vertex inside a batch.
#pragma once

#include "awc/ProgressiveHierarchy.h"
#include "awc/TransformOptions.h"
#include "awc/TriangleMesh.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace awc {

struct LevelRings;

struct TransformStatistics {
  int64_t fallbackStencils = 0;  // vertices predicted by the one-ring mean
  int64_t fallbackFrames = 0;    // vertices whose Loop frame was degenerate in M_par
  int64_t boundaryDetails = 0;
};

class WaveletTransform {
public:
  WaveletTransform() = default;

  // parametric: M_par (its positions define the filters).
  static WaveletTransform build(const TriangleMesh& parametric, const ProgressiveHierarchy& hierarchy,
                                const TransformOptions& options = {});
  // The same from the hierarchy's recorded levels (no replay).
  static WaveletTransform build(const TriangleMesh& parametric, const ProgressiveHierarchy& hierarchy,
                                const LevelRings& rings, const TransformOptions& options = {});

  int32_t numVertices() const { return numVertices_; }
  int32_t numBase() const { return int32_t(baseVertex_.size()); }
  int32_t numDetails() const { return int32_t(detailVertex_.size()); }
  int32_t numLevels() const { return int32_t(levelOffsets_.size()) - 1; }

  // positions: 3 * numVertices.  base: 3 * numBase (world coordinates of the
  // base vertices in baseVertex() order).  details: 3 * numDetails, each
  // (tangent1, tangent2, normal) in the local frame, times scale.
  void analyze(const double* positions, double* base, double* details) const;
  // The details alone, the same values (analyze runs it too: the WorkPool,
  // not OpenMP, whose threads spin; DESIGN.md, "Threads").
  void analyzeDetailsOnPool(const double* positions, double* details) const;
  // Inverse of analyze; vertices of a level in any order, levels of at least
  // kMinParallelLevel coefficients split across the WorkPool's threads in
  // chunks of kParallelGrain.
#ifdef AWC_FUZZ_THRESHOLDS  // LevelMesh::kParallelBatch says why
  static constexpr int32_t kMinParallelLevel = 4;
  static constexpr int32_t kParallelGrain = 2;
#else
  static constexpr int32_t kMinParallelLevel = 2048;
  static constexpr int32_t kParallelGrain = 1024;
#endif
  void synthesize(const double* base, const double* details, double* positions) const;
  // The same, one vertex at a time in coefficient order; the reference the
  // parallel version is tested against.
  void synthesizeSequential(const double* base, const double* details, double* positions) const;

  const std::vector<int32_t>& baseVertex() const { return baseVertex_; }
  // Coefficient i belongs to vertex detailVertex()[i]; level l (0 = coarsest)
  // holds coefficients [levelOffsets()[l], levelOffsets()[l+1]).
  const std::vector<int32_t>& detailVertex() const { return detailVertex_; }
  const std::vector<int32_t>& levelOffsets() const { return levelOffsets_; }
  const std::vector<double>& detailScale() const { return scale_; }
  // 1 / detailScale(), what synthesis multiplies by (the field transforms
  // share it: 8 MB per component count at a million vertices).
  const std::vector<double>& inverseDetailScale() const { return invScale_; }
  // The same normalization for base vertices (their one-ring on the base
  // mesh; 1 for a vertex in no triangle), for coders that code base
  // coordinates beside the details.
  const std::vector<double>& baseScale() const { return baseScale_; }
  const TransformStatistics& statistics() const { return stats_; }
  // Ordered one-ring of coefficient i's vertex (CSR), starting at the vertex
  // it collapsed onto in the hierarchy.
  const std::vector<int32_t>& ringOffsets() const { return ringOffsets_; }
  const std::vector<int32_t>& ringVertices() const { return ringVertex_; }

  // CSR prediction stencil of coefficient i: weights sum to one.
  const std::vector<int32_t>& stencilOffsets() const { return stencilOffsets_; }
  const std::vector<int32_t>& stencilVertices() const { return stencilVertex_; }
  const std::vector<double>& stencilWeights() const { return stencilWeight_; }

  // Prediction of coefficient i's vertex from values g (one double per vertex).
  double predictScalar(int32_t i, const double* g) const;

private:
  void synthesizeOne(int32_t i, const double* details, double* positions) const;
  void analyzeOne(int32_t i, const double* positions, double* details) const;
  void predictionAndFrame(int32_t i, const double* positions, double p[3], double e[3][3]) const;

  int32_t numVertices_ = 0;
  std::vector<int32_t> baseVertex_;
  std::vector<int32_t> detailVertex_;
  std::vector<int32_t> levelOffsets_{0};
  std::vector<double> scale_;
  std::vector<double> invScale_;  // 1 / scale_, so synthesis does not divide per vertex
  std::vector<double> baseScale_;
  // prediction weights
  std::vector<int32_t> stencilOffsets_{0};
  std::vector<int32_t> stencilVertex_;
  std::vector<double> stencilWeight_;
  // frame masks: t1 = sum alpha_k p_k, t2 = sum beta_k p_k over the one-ring
  std::vector<int32_t> ringOffsets_{0};
  std::vector<int32_t> ringVertex_;
  // The masks depend on the ring's size and whether it is open only, so
  // each distinct (size, boundary) pair is stored once and coefficient i's
  // masks start at maskStart_[i] (16 bytes per ring entry per coefficient
  // were a tenth of a million-vertex decoder's memory).
  std::vector<int32_t> maskStart_;
  std::vector<double> maskAlpha_;
  std::vector<double> maskBeta_;
  std::vector<double> frameTiny_;  // per coefficient, see localFrame()
  TransformStatistics stats_;
};

} // namespace awc
