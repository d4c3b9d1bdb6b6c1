// The prediction stencil of one removed vertex (DESIGN 2.2): the affine
// weights of P[g](v) = sum_j a_vj g(j) / A_v, from minimizing the weighted sum
// of squared second differences that involve g(v) on its level.
#pragma once

#include "mesh/LevelMesh.h"
#include "transform/WaveletTransform.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace awc {

struct StencilResult {
  std::vector<std::pair<int32_t, double>> weights;  // (vertex, weight), sum 1
  bool fallback = false;  // one-ring mean used: no usable second differences
};

// v: removed vertex at this level; ring: its ordered one-ring (open when
// boundary).  positions: M_par.  Never produces a non-finite weight.
void buildPredictionStencil(const LevelMesh& level, const double* positions, int32_t v,
                            const std::vector<int32_t>& ring, bool boundary, const TransformOptions& options,
                            StencilResult& out);

} // namespace awc
