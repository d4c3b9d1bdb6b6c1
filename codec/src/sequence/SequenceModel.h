// SequenceModel: everything encoder and decoder derive from the static part,
// built by one function so both sides agree bit for bit: the parametric mesh
// (dequantized), its hierarchy, the transform, and the layout of a frame's
// coefficient vector for the bit-plane coder.
//
// A frame's coefficient vector, in coding order, holds differences to the
// frame's reference (M_par for I-frames, the previous reconstruction for
// P-frames): [ base motion (BaseMotion) | base residuals | details, coarse
// to fine ].
#pragma once

#include "transform/BaseMotion.h"
#include "entropy/BitplaneCoder.h"
#include "awc/EncoderOptions.h"
#include "awc/ProgressiveHierarchy.h"
#include "awc/TriangleMesh.h"
#include "mesh/LevelRings.h"
#include "transform/WaveletTransform.h"

#include <vector>

namespace awc {

struct SequenceModel {
  TriangleMesh mesh;  // M_par, dequantized
  ProgressiveHierarchy hierarchy;
  WaveletTransform transform;
  BitplaneLayout layout;
  std::vector<double> parametricBase;  // M_par's base coordinates: the I-frame reference

  BaseMotion motion;

  size_t numBase3() const { return 3 * size_t(transform.numBase()); }
  size_t numDetail3() const { return 3 * size_t(transform.numDetails()); }
  size_t numMotion3() const { return motion.numCoefficients(); }
  size_t numCoefficients() const { return numMotion3() + numBase3() + numDetail3(); }

  // refDet nullptr: zero details (an I-frame's reference, not stored).
  void toCoefficients(const double* base, const double* det, const double* refBase, const double* refDet,
                      double* c) const;
  void fromCoefficients(const double* c, const double* refBase, const double* refDet, double* base,
                        double* det) const;
};

// The context classes of the coefficient layout; `motion` entries first.
BitplaneLayout coefficientLayout(const WaveletTransform& w, size_t motion, ContextModel model);

// mesh: M_par with dequantized positions; hierarchy: stored or just built.
// rings: the hierarchy's levels on mesh (from deserialize or LevelRings::build).
SequenceModel makeSequenceModel(TriangleMesh mesh, ProgressiveHierarchy hierarchy, const LevelRings& rings,
                                const TransformOptions& transform, ContextModel contexts);

} // namespace awc
