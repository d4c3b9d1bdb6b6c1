// SequenceModel: everything encoder and decoder derive from the static part,
// built by one function so both sides agree bit for bit: the parametric mesh
// (dequantized), its hierarchy, the transform, and the layout of a frame's
// coefficient vector for the bit-plane coder.
//
// A frame's coefficient vector is [base | details] in coding order (base
// vertices first, then levels coarse to fine), each entry the difference to
// the frame's reference: base coordinates times their normalization scale,
// details as the transform gives them (already normalized).
#pragma once

#include "awc/BitplaneCoder.h"
#include "awc/EncoderOptions.h"
#include "awc/ProgressiveHierarchy.h"
#include "awc/TriangleMesh.h"
#include "awc/WaveletTransform.h"

#include <vector>

namespace awc {

struct SequenceModel {
  TriangleMesh mesh;  // M_par, dequantized
  ProgressiveHierarchy hierarchy;
  WaveletTransform transform;
  BitplaneLayout layout;
  std::vector<double> parametricBase;  // M_par's base coordinates: the I-frame reference

  size_t numBase3() const { return 3 * size_t(transform.numBase()); }
  size_t numDetail3() const { return 3 * size_t(transform.numDetails()); }
  size_t numCoefficients() const { return numBase3() + numDetail3(); }

  // c = [ (base - refBase) * scale | det - refDet ]
  void toCoefficients(const double* base, const double* det, const double* refBase, const double* refDet,
                      double* c) const;
  // base = refBase + c / scale, det = refDet + c
  void fromCoefficients(const double* c, const double* refBase, const double* refDet, double* base,
                        double* det) const;
};

// The context classes of the coefficient layout.
BitplaneLayout coefficientLayout(const WaveletTransform& w, ContextModel model);

// mesh: M_par with dequantized positions; hierarchy: stored or just built.
SequenceModel makeSequenceModel(TriangleMesh mesh, ProgressiveHierarchy hierarchy, PredictorWeights weights,
                                ContextModel contexts);

} // namespace awc
