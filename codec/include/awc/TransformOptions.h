// TransformOptions: the predictor and detail-scale settings of the wavelet
// transform.  They change every decoded coefficient, so the encoder stores
// them in the file's header (format 4) and the decoder builds its transform
// from the stored values, never from these defaults (docs/FORMAT.md).
#pragma once

#include <cstdint>

namespace awc {

enum class PredictorWeights : uint8_t { Anisotropic = 0, Isotropic = 1 };

struct TransformOptions {
  PredictorWeights weights = PredictorWeights::Anisotropic;
  double epsilonW = 0.1;  // w_e = epsilonW + exp(-theta_e^2 / (2 sigmaW^2))
  double sigmaW = 0.3;    // radians
  // A stencil whose weights add up to more than this in absolute value
  // extrapolates: coefficient errors at its vertices are amplified by about
  // that factor at every level.  Such vertices are predicted by the one-ring
  // mean instead.  8 was best by rate-distortion on both shared sequences
  // (docs/DESIGN.md); 50 let a few stencils blow I-frame errors up 5x.
  double maxStencilMass = 8.0;
  // Detail scale: sqrt of the area a coefficient moves, in some unit.
  //  LocalArea (default): the vertex's one-ring at its level over its own
  //    one-ring on the finest level -- about the number of finest vertices it
  //    moves, which matches per-vertex error measures on unevenly sampled
  //    meshes (small features are not starved of bits).
  //  GlobalArea: over the finest level's mean one-ring (DESIGN 2.3 as written;
  //    equal L2 surface error per coefficient error).
  //  None: no scaling.
  enum class Normalization : uint8_t { LocalArea = 0, GlobalArea = 1, None = 2 };
  Normalization normalization = Normalization::LocalArea;
  // The scale is (area ratio)^scaleExponent (format 13; 0.5, the square
  // root, before).  0.5 weighs a coefficient by the number of vertices it
  // moves as if each moved as far as the coefficient; a detail's synthesis
  // basis falls off across its support, so the coarser levels' errors cost
  // less than that.  0.35 measured best over the five benchmark sequences
  // (0.3, 0.35, 0.4, 0.5, 0.6 tried; docs/DESIGN.md).  In (0, 1].
  double scaleExponent = 0.35;
};

} // namespace awc
