#include "sequence/ReferenceSlab.h"

#include <algorithm>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace awc {
namespace {

constexpr size_t kHugePage = size_t(2) << 20;

size_t roundUp(size_t bytes, size_t to) { return (bytes + to - 1) / to * to; }

} // namespace

void ReferenceSlab::reset(size_t slotDoubles) {
  chunks_.clear();
  slot_ = slotDoubles;
  // A chunk is whole huge pages holding at least one slot: 5 references of
  // the 16k-vertex cloth per 2 MiB, one per 26 MiB at a million vertices.
  const size_t slotBytes = std::max<size_t>(1, slot_ * sizeof(double));
  perChunk_ = roundUp(slotBytes, kHugePage) / slotBytes;
  usedInLast_ = perChunk_;
}

double* ReferenceSlab::take() {
  if (usedInLast_ == perChunk_) {
    const size_t bytes = roundUp(std::max<size_t>(1, perChunk_ * slot_ * sizeof(double)), kHugePage);
    void* p = std::aligned_alloc(kHugePage, bytes);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    // Advice only: where huge pages are off or none is free, 4 KiB pages.
    madvise(p, bytes, MADV_HUGEPAGE);
#endif
    chunks_.emplace_back(static_cast<double*>(p));
    usedInLast_ = 0;
  }
  return chunks_.back().get() + (usedInLast_++) * slot_;
}

} // namespace awc
