#include "sequence/ReferenceChain.h"

#include "awc/Error.h"

#include <algorithm>

namespace awc {

void ReferenceChain::init(const SequenceModel& m) {
  scratchBase_.assign(m.numBase3(), 0.0);
  scratchDetail_.assign(m.numDetail3(), 0.0);
  beforeBase_.assign(m.numBase3(), 0.0);
  beforeDetail_.assign(m.numDetail3(), 0.0);
  predBase_.assign(m.numBase3(), 0.0);
  predDetail_.assign(m.numDetail3(), 0.0);
  restart(m);
}

void ReferenceChain::restart(const SequenceModel& m) {
  lastBase_ = m.parametricBase;
  lastDetail_.assign(m.numDetail3(), 0.0);
  depth_ = 0;
  firstOrder();
}

uint32_t ReferenceChain::allParts(const SequenceModel& m) {
  const int32_t parts = std::min<int32_t>(1 + m.transform.numLevels(), 32);
  return parts >= 32 ? 0xffffffffu : (uint32_t(1) << parts) - 1;
}

void ReferenceChain::predict(const SequenceModel& m, uint32_t mask) {
  firstOrder();
  if (mask == 0) return;
  if (depth_ < 2 || (mask & ~allParts(m)))
    throw Error("reference: a second-order predictor needs two earlier frames and existing levels");
  auto extrapolate = [](const std::vector<double>& last, const std::vector<double>& before, std::vector<double>& out,
                        size_t from, size_t to) {
    for (size_t i = from; i < to; ++i) out[i] = 2.0 * last[i] - before[i];
  };
  predBase_ = lastBase_;
  if (mask & 1u) extrapolate(lastBase_, beforeBase_, predBase_, 0, predBase_.size());
  predDetail_ = lastDetail_;
  const auto& lo = m.transform.levelOffsets();
  for (int32_t l = 0; l + 1 < int32_t(lo.size()) && l < 31; ++l)
    if (mask & (uint32_t(1) << (l + 1))) extrapolate(lastDetail_, beforeDetail_, predDetail_, 3 * size_t(lo[size_t(l)]), 3 * size_t(lo[size_t(l) + 1]));
  base_ = predBase_.data(), detail_ = predDetail_.data();
}

void ReferenceChain::advance(const SequenceModel& m, const double* c) {
  reconstruct(m, c, scratchBase_.data(), scratchDetail_.data());
  adopt(scratchBase_, scratchDetail_);
}

void ReferenceChain::adopt(std::vector<double>& base, std::vector<double>& det) {
  // R(t-2) <- R(t-1) <- this frame; the caller gets R(t-2)'s old buffers.
  beforeBase_.swap(lastBase_);
  beforeDetail_.swap(lastDetail_);
  lastBase_.swap(base);
  lastDetail_.swap(det);
  if (base.size() != lastBase_.size()) base.assign(lastBase_.size(), 0.0);
  if (det.size() != lastDetail_.size()) det.assign(lastDetail_.size(), 0.0);
  ++depth_;
  firstOrder();
}

} // namespace awc
