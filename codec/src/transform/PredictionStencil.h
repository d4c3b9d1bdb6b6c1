// The prediction stencil of one removed vertex (DESIGN 2.2): the affine
// weights of P[g](v) = sum_j a_vj g(j) / A_v, from minimizing the weighted sum
// of squared second differences that involve g(v) on its level.
#pragma once

#include "transform/WaveletTransform.h"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace awc {

struct StencilResult {
  std::vector<std::pair<int32_t, double>> weights;  // (vertex, weight), sum 1
  bool fallback = false;  // one-ring mean used: no usable second differences
};

// A removed vertex v on its level (LevelRings.h): its ordered one-ring of
// n vertices (one fan; open when boundary) and, per ring edge k, whether it
// is a hinge and the vertex across it; on the boundary the other boundary
// neighbours of ring[0] and ring[n-1] (-1: none).
struct RingView {
  int32_t v = -1;
  const int32_t* ring = nullptr;
  const int32_t* across = nullptr;
  const uint8_t* hinge = nullptr;
  int32_t n = 0;
  bool boundary = false;
  std::array<int32_t, 2> ends{-1, -1};
};

// positions: M_par.  Never produces a non-finite weight.
void buildPredictionStencil(const RingView& ring, const double* positions, const TransformOptions& options,
                            StencilResult& out);

} // namespace awc
