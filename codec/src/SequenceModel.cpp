#include "SequenceModel.h"

namespace awc {

BitplaneLayout coefficientLayout(const WaveletTransform& w, ContextModel model) {
  BitplaneLayout l;
  const size_t n = 3 * size_t(w.numBase() + w.numDetails());
  l.context.assign(n, 0);
  if (model == ContextModel::Single) {
    l.numContexts = 1;
    return l;
  }
  // 4 axes (tangent 1, tangent 2, normal, base xyz) x 6 level classes (base,
  // coarse, and the four finest levels one by one: they hold most details
  // and their statistics differ most).
  l.numContexts = 24;
  for (size_t i = 0; i < 3 * size_t(w.numBase()); ++i) l.context[i] = 3;
  const int32_t L = w.numLevels();
  for (int32_t lev = 0; lev < L; ++lev) {
    const int32_t fromFinest = L - 1 - lev;
    const int levelClass = fromFinest < 4 ? 5 - fromFinest : 1;
    for (int32_t i = w.levelOffsets()[size_t(lev)]; i < w.levelOffsets()[size_t(lev) + 1]; ++i)
      for (int a = 0; a < 3; ++a) l.context[3 * size_t(w.numBase() + i) + size_t(a)] = uint8_t(a + 4 * levelClass);
  }
  return l;
}

SequenceModel makeSequenceModel(TriangleMesh mesh, ProgressiveHierarchy hierarchy, PredictorWeights weights,
                                ContextModel contexts) {
  SequenceModel s;
  s.mesh = std::move(mesh);
  s.hierarchy = std::move(hierarchy);
  TransformOptions o;
  o.weights = weights;
  s.transform = WaveletTransform::build(s.mesh, s.hierarchy, o);
  s.layout = coefficientLayout(s.transform, contexts);
  const auto& bv = s.transform.baseVertex();
  s.parametricBase.resize(3 * bv.size());
  for (size_t k = 0; k < bv.size(); ++k)
    for (int d = 0; d < 3; ++d) s.parametricBase[3 * k + size_t(d)] = s.mesh.positions()[3 * size_t(bv[k]) + size_t(d)];
  return s;
}

void SequenceModel::toCoefficients(const double* base, const double* det, const double* refBase,
                                   const double* refDet, double* c) const {
  const auto& bs = transform.baseScale();
  for (size_t i = 0; i < numBase3(); ++i) c[i] = (base[i] - refBase[i]) * bs[i / 3];
  double* cd = c + numBase3();
  for (size_t i = 0; i < numDetail3(); ++i) cd[i] = det[i] - refDet[i];
}

void SequenceModel::fromCoefficients(const double* c, const double* refBase, const double* refDet, double* base,
                                     double* det) const {
  const auto& bs = transform.baseScale();
  for (size_t i = 0; i < numBase3(); ++i) base[i] = refBase[i] + c[i] / bs[i / 3];
  const double* cd = c + numBase3();
  for (size_t i = 0; i < numDetail3(); ++i) det[i] = refDet[i] + cd[i];
}

} // namespace awc
