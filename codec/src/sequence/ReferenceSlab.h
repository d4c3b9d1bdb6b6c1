// ReferenceSlab: the memory of a ReferenceStore's kept references, in
// fixed-size slots (one reference's base coordinates and details) carved
// out of large chunks that the kernel may back with transparent huge pages
// (madvise).  A store that keeps more references than playback's few
// (Decoder::setReferenceMemory) maps fresh memory for each new one; in
// 4 KiB pages that was a page fault per 4 KiB, which on the 2-core VM
// cost more than decoding the frame (16k-vertex cloth: 1.46 -> 2.38 ms a
// step in a first playback pass, 95 faults each), in 2 MiB pages a fault
// per few references.  Slots are never returned one by one: a released
// reference keeps its slot for the next (ReferenceStore's spare entries);
// reset() frees every chunk.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <vector>

namespace awc {

class ReferenceSlab {
public:
  // Frees every chunk; slots are then `slotDoubles` doubles.
  void reset(size_t slotDoubles);
  // A new slot (uninitialized), valid until reset().
  double* take();
  size_t chunks() const { return chunks_.size(); }

private:
  struct Free {
    void operator()(double* p) const { std::free(p); }
  };
  std::vector<std::unique_ptr<double, Free>> chunks_;
  size_t slot_ = 0, perChunk_ = 0, usedInLast_ = 0;
};

} // namespace awc
