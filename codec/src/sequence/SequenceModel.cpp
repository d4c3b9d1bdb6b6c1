#include "sequence/SequenceModel.h"

#include "transform/FieldTransform.h"
#include "container/FormatConstants.h"

#include <algorithm>
#include <cmath>

namespace awc {

BitplaneLayout coefficientLayout(const WaveletTransform& w, size_t motion, ContextModel model) {
  BitplaneLayout l;
  const size_t n = motion + 3 * size_t(w.numBase() + w.numDetails());
  l.context.assign(n, 0);
  if (model == ContextModel::Single) {
    l.numContexts = 1;
    return l;
  }
  if (model == ContextModel::Parent) {
    // Base vertices (motion and residuals) have no parent or sibling.
    l.numContexts = 1;
    addParentContexts(w, motion + 3 * size_t(w.numBase()), 3, l);
    return l;
  }
  // 4 axes (tangent 1, tangent 2, normal, base xyz) x 6 level classes (base,
  // coarse, and the four finest levels one by one: they hold most details
  // and their statistics differ most).
  l.numContexts = format::kAxisLevelContexts;
  for (size_t i = 0; i < motion + 3 * size_t(w.numBase()); ++i) l.context[i] = 3;
  const int32_t L = w.numLevels();
  for (int32_t lev = 0; lev < L; ++lev) {
    const int32_t fromFinest = L - 1 - lev;
    const int levelClass = fromFinest < format::kFinestLevelClasses ? 5 - fromFinest : 1;
    for (int32_t i = w.levelOffsets()[size_t(lev)]; i < w.levelOffsets()[size_t(lev) + 1]; ++i)
      for (int a = 0; a < 3; ++a) l.context[motion + 3 * size_t(w.numBase() + i) + size_t(a)] = uint8_t(a + 4 * levelClass);
  }
  return l;
}

SequenceModel makeSequenceModel(TriangleMesh mesh, ProgressiveHierarchy hierarchy, const LevelRings& rings,
                                const TransformOptions& transform, ContextModel contexts) {
  SequenceModel s;
  s.mesh = std::move(mesh);
  s.hierarchy = std::move(hierarchy);
  s.transform = WaveletTransform::build(s.mesh, s.hierarchy, rings, transform);
  const auto& bv = s.transform.baseVertex();
  s.parametricBase.resize(3 * bv.size());
  for (size_t k = 0; k < bv.size(); ++k)
    for (int d = 0; d < 3; ++d) s.parametricBase[3 * k + size_t(d)] = s.mesh.positions()[3 * size_t(bv[k]) + size_t(d)];

  // Groups: connected components, numbered by first appearance among the
  // base vertices; isolated vertices share one group.  Scales: sqrt of the
  // number of vertices each moves (the area measure of the normalization,
  // in units of the finest mean one-ring).
  const auto& comp = s.mesh.vertexComponent();
  std::vector<int32_t> groupOfComponent(size_t(std::max(s.mesh.diagnostics().components, 0)) + 1, -1);
  std::vector<double> members;
  for (int32_t v : bv) {
    const size_t key = comp[size_t(v)] < 0 ? groupOfComponent.size() - 1 : size_t(comp[size_t(v)]);
    if (groupOfComponent[key] < 0) {
      groupOfComponent[key] = int32_t(members.size());
      members.push_back(0);
    }
    s.motion.group.push_back(groupOfComponent[key]);
  }
  for (int32_t c : comp) {
    const size_t key = c < 0 ? groupOfComponent.size() - 1 : size_t(c);
    if (groupOfComponent[key] >= 0) members[size_t(groupOfComponent[key])] += 1;
  }
  for (double m : members) s.motion.groupScale.push_back(std::sqrt(std::max(m, 1.0)));
  s.motion.globalScale = std::sqrt(double(std::max<int32_t>(s.mesh.numVertices(), 1)));
  s.layout = coefficientLayout(s.transform, s.numMotion3(), contexts);
  return s;
}

void SequenceModel::toCoefficients(const double* base, const double* det, const double* refBase,
                                   const double* refDet, double* c) const {
  motion.analyze(base, refBase, transform.baseScale().data(), c, c + numMotion3());
  double* cd = c + numMotion3() + numBase3();
  if (refDet)
    for (size_t i = 0; i < numDetail3(); ++i) cd[i] = det[i] - refDet[i];
  else
    for (size_t i = 0; i < numDetail3(); ++i) cd[i] = det[i] - 0.0;
}

void SequenceModel::fromCoefficients(const double* c, const double* refBase, const double* refDet, double* base,
                                     double* det) const {
  motion.synthesize(c, c + numMotion3(), refBase, transform.baseScale().data(), base);
  const double* cd = c + numMotion3() + numBase3();
  if (refDet)
    for (size_t i = 0; i < numDetail3(); ++i) det[i] = refDet[i] + cd[i];
  else  // zero details (an I-frame's reference), summed as a zero array would be
    for (size_t i = 0; i < numDetail3(); ++i) det[i] = 0.0 + cd[i];
}

} // namespace awc
