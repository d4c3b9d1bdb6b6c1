#include "sequence/ReferenceStore.h"

#include "awc/Error.h"

#include <algorithm>

namespace awc {

void ReferenceStore::init(const SequenceModel& m, const double* parametric, bool finestBParts) {
  nb_ = m.numBase3(), nd_ = m.numDetail3();
  finestBParts_ = finestBParts;
  intraBase_ = m.parametricBase;
  parametric_ = parametric;
  parametricDetail_.clear();
  // Only P-frames with a second-order part and B-frames compute a
  // prediction: a plain chain never allocates one (25 MB at 1M vertices).
  predBase_.clear();
  predDetail_.clear();
  live_.clear();
  spare_.clear();
  slab_.reset(nb_ + nd_);
  base_ = intraBase_.data(), detail_ = nullptr;
}

void ReferenceStore::clear() {
  while (!live_.empty()) release(live_.back().get());
}

uint32_t ReferenceStore::allParts(const SequenceModel& m) {
  const int32_t parts = std::min<int32_t>(1 + m.transform.numLevels(), 32);
  return parts >= 32 ? 0xffffffffu : (uint32_t(1) << parts) - 1;
}

StoredReference* ReferenceStore::find(int64_t frame, const Budget& budget) {
  for (auto& r : live_)
    if (r->frame == frame && r->budget == budget) return r.get();
  return nullptr;
}

StoredReference* ReferenceStore::find(int64_t frame) {
  for (auto& r : live_)
    if (r->frame == frame) return r.get();
  return nullptr;
}

StoredReference& ReferenceStore::acquire(int64_t frame) {
  std::unique_ptr<StoredReference> r;
  if (!spare_.empty()) {
    r = std::move(spare_.back());
    spare_.pop_back();
  } else {
    r.reset(new StoredReference);
    double* slot = slab_.take();
    r->base = CoefficientSpan{slot, nb_};
    r->det = CoefficientSpan{slot + nb_, nd_};
  }
  r->frame = frame;
  r->budget = Budget{};
  r->drift = r->referencesDrift = false;
  r->lastUse = 0;
  live_.push_back(std::move(r));
  return *live_.back();
}

void ReferenceStore::release(StoredReference* r) {
  auto at = std::find_if(live_.begin(), live_.end(), [&](const auto& p) { return p.get() == r; });
  if (at == live_.end()) return;
  spare_.push_back(std::move(*at));
  live_.erase(at);
}

void ReferenceStore::predictIntra(const SequenceModel& m, uint32_t mask) {
  base_ = intraBase_.data(), detail_ = nullptr;
  if (mask == 0) return;
  if (!validIntraMask(m, mask))
    throw Error("reference: an I-frame's mask names the base or hierarchy levels the model does not have");
  ensureParametricDetail(m);
  if ((mask & allLevels(m)) == allLevels(m)) {
    detail_ = parametricDetail_.data();
    return;
  }
  predDetail_.assign(nd_, 0.0);
  copyParametricLevels(m, mask);
  detail_ = predDetail_.data();
}

void ReferenceStore::predictP(const SequenceModel& m, const StoredReference& r0, const StoredReference* r00,
                              uint32_t mask, double factor) {
  base_ = r0.base.data(), detail_ = r0.det.data();
  if (mask == 0) return;
  if (!r00 || (mask & ~allParts(m)))
    throw Error("reference: a second-order predictor needs two earlier frames and existing levels");
  auto extrapolate = [&](const CoefficientSpan& last, const CoefficientSpan& before, std::vector<double>& out,
                         size_t from, size_t to) {
    if (factor < 0)
      for (size_t i = from; i < to; ++i) out[i] = 2.0 * last[i] - before[i];
    else
      for (size_t i = from; i < to; ++i) out[i] = last[i] + factor * (last[i] - before[i]);
  };
  predBase_.assign(r0.base.begin(), r0.base.end());
  if (mask & 1u) extrapolate(r0.base, r00->base, predBase_, 0, nb_);
  predDetail_.assign(r0.det.begin(), r0.det.end());
  const auto& lo = m.transform.levelOffsets();
  for (int32_t l = 0; l + 1 < int32_t(lo.size()) && l < 31; ++l)
    if (mask & (uint32_t(1) << (l + 1)))
      extrapolate(r0.det, r00->det, predDetail_, 3 * size_t(lo[size_t(l)]), 3 * size_t(lo[size_t(l) + 1]));
  base_ = predBase_.data(), detail_ = predDetail_.data();
}

void ReferenceStore::predictB(const SequenceModel& m, const StoredReference& r0, const StoredReference& r1, double w,
                              uint32_t choice, const StoredReference* r2, const double* q) {
  if (usesQuadratic(choice) && (!r2 || !q)) throw Error("reference: a quadratic B-frame part needs a third reference");
  auto blend = [&](const CoefficientSpan& a, const CoefficientSpan& b, const CoefficientSpan* c, std::vector<double>& out,
                   size_t from, size_t to, uint32_t code) {
    if (code == 1) std::copy(a.begin() + from, a.begin() + to, out.begin() + from);
    else if (code == 2) std::copy(b.begin() + from, b.begin() + to, out.begin() + from);
    else if (code == 3)
      for (size_t i = from; i < to; ++i) out[i] = q[0] * a[i] + q[1] * b[i] + q[2] * (*c)[i];
    else
      for (size_t i = from; i < to; ++i) out[i] = a[i] + w * (b[i] - a[i]);
  };
  predBase_.resize(nb_);
  predDetail_.resize(nd_);
  blend(r0.base, r1.base, r2 ? &r2->base : nullptr, predBase_, 0, nb_, choice & 3u);
  const auto& lo = m.transform.levelOffsets();
  size_t done = 0;
  for (int32_t l = 0; l + 1 < int32_t(lo.size()); ++l) {
    const int32_t part = bPart(l, m.transform.numLevels());
    const uint32_t code = part >= 0 ? (choice >> (2 * part)) & 3u : 0u;  // part < 16
    blend(r0.det, r1.det, r2 ? &r2->det : nullptr, predDetail_, 3 * size_t(lo[size_t(l)]),
          3 * size_t(lo[size_t(l) + 1]), code);
    done = 3 * size_t(lo[size_t(l) + 1]);
  }
  blend(r0.det, r1.det, nullptr, predDetail_, done, nd_, 0);
  base_ = predBase_.data(), detail_ = predDetail_.data();
}

bool ReferenceStore::validBChoice(const SequenceModel& m, uint32_t choice, bool quadratic) const {
  const int32_t L = m.transform.numLevels();
  uint32_t used = 3u;  // the base
  for (int32_t l = 0; l < L; ++l)
    if (const int32_t p = bPart(l, L); p >= 0) used |= 3u << (2 * p);
  if (choice & ~used) return false;
  return quadratic || !usesQuadratic(choice);
}

void ReferenceStore::takeParametricLevels(const SequenceModel& m, uint32_t mask) {
  if (!mask) return;
  if (!validIntraMask(m, mask))
    throw Error("reference: a parametric mask names the base or hierarchy levels the model does not have");
  ensureParametricDetail(m);
  if (detail_ != predDetail_.data()) {  // a kept reference's own details: not to be changed
    predDetail_.assign(detail_, detail_ + nd_);
    detail_ = predDetail_.data();
  }
  copyParametricLevels(m, mask);
}

void ReferenceStore::copyParametricLevels(const SequenceModel& m, uint32_t mask) {
  const auto& lo = m.transform.levelOffsets();
  for (int32_t l = 0; l < m.transform.numLevels(); ++l)
    if (mask & intraPart(l))
      std::copy(parametricDetail_.begin() + 3 * ptrdiff_t(lo[size_t(l)]),
                parametricDetail_.begin() + 3 * ptrdiff_t(lo[size_t(l) + 1]), predDetail_.begin() + 3 * ptrdiff_t(lo[size_t(l)]));
}

uint32_t ReferenceStore::allLevels(const SequenceModel& m) {
  uint32_t all = 0;
  for (int32_t l = 0; l < m.transform.numLevels(); ++l) all |= intraPart(l);
  return all;
}

void ReferenceStore::ensureParametricDetail(const SequenceModel& m) {
  if (parametricDetail_.empty() && nd_ > 0) {
    parametricDetail_.resize(nd_);
    m.transform.analyzeDetailsOnPool(parametric_, parametricDetail_.data());
  }
}

} // namespace awc
