// The parametric frame's geometry (DESIGN 2): quantized to `bits` per
// coordinate on a uniform grid over frame 0's bounding box, then coded vertex
// by vertex in hierarchy order -- base vertices first, then each level from
// coarse to fine -- each predicted from vertices already sent.  From format
// 14 a blend of its ring's mean, its parallelograms and the vertex it
// collapsed onto, with the residual in the ring's tangent plane (the normal
// axis against the plane through the prediction); before, the mean of the
// parallelogram predictions (the ring's mean where it has none), axis by
// axis.  Residuals go through the range coder (adaptive bit-length
// symbols, raw low bits and sign).  docs/FORMAT.md section 4.3.
#pragma once

#include "awc/ProgressiveHierarchy.h"
#include "awc/TriangleMesh.h"
#include "mesh/LevelRings.h"

#include <cstdint>
#include <vector>

namespace awc {

struct ParametricQuantizer {
  double origin[3] = {0, 0, 0};
  double step = 1;
  int32_t bits = 20;
  static ParametricQuantizer fit(const double* points, int64_t numPoints, int32_t bits);
  std::vector<int64_t> quantize(const double* points, int64_t numPoints) const;
  std::vector<double> dequantize(const std::vector<int64_t>& q) const;
};

// ParametricBits 0 (the default): the coarsest grid that still resolves the
// mesh, 10..20 bits per coordinate.  The parametric frame only shapes the
// predictor (stencil weights, scales) and the I-frames' base reference;
// every frame's details are coded against it, not from it, so a finer grid
// buys nothing once the stencils see the triangles' shapes.  Measured on
// the five benchmark sequences (docs/BENCHMARKS.md, "Static part"), 12-14
// bits made whole files 1-5 % smaller than 20; 9-10 bits lost on most.
// The rule: a median edge spans at least 2^7 steps and the 1st-percentile
// edge 2^2, from the largest extent of the bounding box.  Format 11's
// I-frames predict their details from M_par's, so under an error target
// M_par's rounding should stay below what the frames are coded to: the
// encoder also asks for a step of at most `largestStep` (0: no bound;
// DESIGN.md, "Static part").
constexpr int32_t kMinAutomaticParametricBits = 10;
constexpr int32_t kMaxAutomaticParametricBits = 20;
int32_t automaticParametricBits(const TriangleMesh& mesh, double largestStep = 0);  // mesh: the first frame's positions

// rings: the hierarchy's levels (LevelRings.h), which order and predict
// the coding (coarse to fine, parallelograms across each ring edge).
std::vector<uint8_t> encodeParametricGeometry(const std::vector<int64_t>& q, const ProgressiveHierarchy& hierarchy,
                                              const LevelRings& rings, int32_t bits);
// major: the file's format version (14 changed the prediction and models).
std::vector<int64_t> decodeParametricGeometry(const uint8_t* data, size_t size, const ProgressiveHierarchy& hierarchy,
                                              const LevelRings& rings, int32_t bits, uint16_t major);

} // namespace awc
