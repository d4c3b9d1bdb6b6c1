// Encoder::Impl's choice of a frame's predictor, part by part (base, each
// detail level): first or second order for a P-frame (choosePredictor),
// the interpolation or one reference for a B-frame (chooseBPredictor),
// zero or M_par's details for an I-frame (chooseIntraPredictor), all from
// estimated coding costs (partCosts); and a
// P-frame's reference under the chosen mask (predictP).
#include "sequence/EncoderImpl.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace awc {

namespace {

// The mask bits whose levels cost 5 % less on M_par's details (costs of
// parts: [0] the base, [1 + l] level l; levels sharing a bit add up).
uint32_t cheaperLevels(int32_t levels, const double* without, const double* with) {
  double off[32] = {}, on[32] = {};
  uint32_t used = 0;
  for (int32_t l = 0; l < levels; ++l) {
    const int bit = ReferenceStore::intraBit(l);
    off[bit] += without[size_t(l) + 1], on[bit] += with[size_t(l) + 1];
    used |= uint32_t(1) << bit;
  }
  uint32_t mask = 0;
  for (int bit = 1; bit < 32; ++bit)
    if (on[bit] < 0.95 * off[bit]) mask |= uint32_t(1) << bit;
  return mask & used;
}

} // namespace

// A P-frame's temporal predictor, part by part (base, each detail level):
// second order (2 R(t-1) - R(t-2)) where it codes cheaper.  The cost of a
// part is estimated as sum 1/2 log2(1 + (c / D)^2) over its residual
// coefficients c, the rate of a Gaussian source at distortion D (D: the
// previous frame's stored RMSE, what this frame will be coded to): a
// residual below the coding noise costs nothing either way, so the
// extrapolation, which doubles the previous frames' noise, wins only
// where the motion it predicts is larger than that noise (smooth motion
// at coarse levels).  It must be 5 % cheaper to be chosen.  Comparing plain
// residual energies instead made chicken crossing 7 % larger at RMSE 1e-4
// (alternating choices); this rule leaves it within 0.5 % of first order
// and makes the simulated scenes 3-5 % smaller (docs/BENCHMARKS.md).
// Leaves coef to be overwritten by the caller.
uint32_t Encoder::Impl::choosePredictor(const FrameRole& role, double time) {
  if (!options.secondOrderPrediction || role.type != FrameType::P || recordOf(role.ref0).type != FrameType::P) return 0;
  const SequenceModel& m = model;
  const uint32_t all = ReferenceStore::allParts(m);
  const size_t parts = m.transform.levelOffsets().size();  // [0] base, [1 + l] level l
  std::vector<double> first(parts), second(parts);
  predictP(role, 0, time);
  partCosts(role.ref0, parts, first.data());
  predictP(role, all, time);
  partCosts(role.ref0, parts, second.data());
  uint32_t mask = 0;
  for (size_t p = 0; p < first.size() && p < 32; ++p)
    if (second[p] < 0.95 * first[p]) mask |= uint32_t(1) << p;
  return mask & all;
}

// The coefficients of the analysed frame (base, det) on the predicted
// reference, and the estimated cost of the first `parts` parts (base, then
// each detail level): sum log(1 + (c / D)^2) over a part's coefficients,
// D the stored RMSE of frame j (the reference; what this frame will be
// coded to).  Natural units: costs are only compared.
void Encoder::Impl::partCosts(int64_t j, size_t parts, double* out) {
  const float stored = recordOf(j).table.back().rmse;
  partCosts(stored > 0 ? double(stored) : 1e-12 * diagonal(), parts, out);
}

void Encoder::Impl::partCosts(double d, size_t parts, double* out) {
  const SequenceModel& m = model;
  const size_t off = m.numMotion3() + m.numBase3();
  const auto& lo = m.transform.levelOffsets();
  const double inv2 = 1.0 / (d * d);
  m.toCoefficients(base.data(), det.data(), refs.base(), refs.detail(), coef.data());
  auto cost = [&](double c) { return std::log1p(c * c * inv2); };
  std::fill(out, out + parts, 0.0);
  for (size_t i = 0; i < off; ++i) out[0] += cost(coef[i]);
  for (size_t l = 0; l + 1 < parts; ++l)
    for (size_t i = off + 3 * size_t(lo[l]); i < off + 3 * size_t(lo[l + 1]); ++i) out[l + 1] += cost(coef[i]);
}

// An I-frame's reference, part by part (each detail level; the base is
// always M_par's): M_par's own details where they code cheaper than zero
// details (format 11).  A surface's details in local frames are what a
// deformation leaves of its shape, so the parametric frame's predict a
// later pose's, and the segment's first frame, of which M_par is the
// quantized copy, costs little more than M_par's rounding (horse gallop:
// 6.0 -> 0.01 bits per vertex).  Costs as in choosePredictor, D the stored
// RMSE of the segment's last coded frame (the first frame: half M_par's
// grid step, its rounding); M_par's details must be 5 % cheaper.  Flat
// parametric frames (the simulated cloths) have zero details and keep the
// zero mask.
uint32_t Encoder::Impl::chooseIntraPredictor() {
  const SequenceModel& m = model;
  const int32_t levels = m.transform.numLevels();
  if (!options.parametricDetails || levels == 0) return 0;
  const size_t parts = size_t(levels) + 1;
  const bool earlier = int64_t(records.size()) > segmentFirst;
  const double d = earlier && records.back().table.back().rmse > 0 ? double(records.back().table.back().rmse)
                                                                   : 0.5 * quantizer.step;
  std::vector<double> zero(parts), parametric(parts);
  refs.predictIntra(m, 0);
  partCosts(d, parts, zero.data());
  refs.predictIntra(m, ReferenceStore::allLevels(m));
  partCosts(d, parts, parametric.data());
  return cheaperLevels(levels, zero.data(), parametric.data());
}

// A P-frame's levels on M_par's details (format 11), on top of its
// temporal prediction (refs holds it, as choosePredictor left it): where
// the rate estimate is 5 % lower than the temporal one's, D the reference
// frame's stored RMSE.  Where the previous anchor is farther from the
// frame's shape than M_par is, which on the ball (a soft body that keeps
// its shape while its last anchor wobbled) saved 9 % of the file, horse
// gallop 2.7 % (its anchors are 8 frames apart), and nothing where the
// motion is smooth.  Leaves refs to be predicted again by the caller.
uint32_t Encoder::Impl::chooseParametricLevels(const FrameRole& role) {
  const SequenceModel& m = model;
  const int32_t levels = m.transform.numLevels();
  if (!options.parametricDetails || levels == 0) return 0;
  const size_t parts = size_t(levels) + 1;
  std::vector<double> temporal(parts), parametric(parts);
  partCosts(role.ref0, parts, temporal.data());
  refs.takeParametricLevels(m, ReferenceStore::allLevels(m));
  partCosts(role.ref0, parts, parametric.data());
  return cheaperLevels(levels, temporal.data(), parametric.data());
}

// A P-frame's reference under `mask`: its reference frame R0, extrapolated
// from R0's own reference on the masked parts (ReferenceStore.h).
void Encoder::Impl::predictP(const FrameRole& role, uint32_t mask, double time) {
  const StoredReference* r0 = refs.find(role.ref0);
  if (!r0) throw Error("encoder: internal error: reference frame " + std::to_string(role.ref0) + " not kept");
  const StoredReference* r00 = nullptr;
  double factor = -1;
  if (mask) {
    const int64_t j00 = recordOf(role.ref0).reference;
    r00 = refs.find(j00);
    if (usesGroups(options)) factor = extrapolationFactor(time, recordOf(role.ref0).time, recordOf(j00).time);
  }
  refs.predictP(model, *r0, r00, mask, factor);
}

// A B-frame's predictor, part by part (bPart: from format 12 the finest
// levels one by one): the interpolation, one of its two references alone
// where that codes cheaper (motion that is not smooth across the span: a
// limb that stops, a body that starts moving), or (format 12) the
// quadratic through its third reference r2 (weights q) where the motion
// curves.  Costs as in choosePredictor, D the earlier reference's stored
// RMSE.  Another code must be 1 % cheaper than the interpolation (5 %
// before; since format 12 the parts are single fine levels, whose many
// coefficients make the estimate close): at RMSE 1e-4, 0.99 against 0.95
// took every benchmark sequence 0.1-1.7 % lower, and 0.90, 0.97, 0.98 and
// 1.0 measured worse (docs/DESIGN.md).  On the five benchmark sequences the
// single references put the B-frames' cost 1-12 % lower (chicken crossing
// and the ball most); the finest levels' parts and the quadratic took a
// whole file at RMSE 1e-4 0.6-13.7 % lower (docs/BENCHMARKS.md).
uint32_t Encoder::Impl::chooseBPredictor(const FrameRole& role, const StoredReference& r0, const StoredReference& r1,
                                         double w, const StoredReference* r2, const double* q) {
  if (!options.secondOrderPrediction) return 0;
  const SequenceModel& m = model;
  const int32_t L = m.transform.numLevels();
  const uint32_t codes = r2 ? 4 : 3;
  double cost[4][ReferenceStore::kBChoiceParts] = {};
  std::vector<double> levelCost(size_t(L) + 1);
  for (uint32_t code = 0; code < codes; ++code) {
    uint32_t all = 0;
    for (int p = 0; p < ReferenceStore::kBChoiceParts; ++p) all |= code << (2 * p);
    refs.predictB(m, r0, r1, w, all, r2, q);
    partCosts(role.ref0, size_t(L) + 1, levelCost.data());
    cost[code][0] = levelCost[0];
    for (int32_t l = 0; l < L; ++l)
      if (const int32_t part = refs.bPart(l, L); part >= 0) cost[code][part] += levelCost[size_t(l) + 1];
  }
  uint32_t mask = 0;
  for (int p = 0; p < ReferenceStore::kBChoiceParts; ++p) {
    uint32_t best = 0;
    for (uint32_t code = 1; code < codes; ++code)
      if (cost[code][p] < 0.99 * cost[0][p] && cost[code][p] < cost[best][p]) best = code;
    mask |= best << (2 * p);
  }
  return mask;
}

} // namespace awc
