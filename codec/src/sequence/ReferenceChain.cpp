#include "sequence/ReferenceChain.h"

#include <algorithm>

namespace awc {

void ReferenceChain::init(const SequenceModel& m) {
  scratchBase_.assign(m.numBase3(), 0.0);
  scratchDetail_.assign(m.numDetail3(), 0.0);
  restart(m);
}

void ReferenceChain::restart(const SequenceModel& m) {
  base_ = m.parametricBase;
  detail_.assign(m.numDetail3(), 0.0);
}

void ReferenceChain::advance(const SequenceModel& m, const double* c) {
  reconstruct(m, c, scratchBase_.data(), scratchDetail_.data());
  adopt(scratchBase_, scratchDetail_);
}

} // namespace awc
