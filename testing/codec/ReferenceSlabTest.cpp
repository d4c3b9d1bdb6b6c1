// ReferenceSlab: a kept reference's slot must not overlap another's, and a
// chunk must hold whole slots (a slot straddling two chunks would be
// written past its chunk's end).
#include "sequence/ReferenceSlab.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

using awc::ReferenceSlab;

TEST(ReferenceSlab, SlotsAreDisjointAndEachLiesInOneChunk) {
  // The 16k-vertex cloth's reference (5 per 2 MiB chunk), one larger than
  // a huge page (1 per chunk), and a small one (many per chunk).
  for (const size_t slot : {size_t(49152), size_t(300000), size_t(3000)}) {
    ReferenceSlab slab;
    slab.reset(slot);
    const size_t perChunk = (size_t(2) << 20) / (slot * sizeof(double));
    std::vector<double*> slots;
    for (int k = 0; k < 12; ++k) slots.push_back(slab.take());
    // Whole huge pages per chunk, as many slots as fit.
    const size_t expectChunks = perChunk == 0 ? 12 : (12 + perChunk - 1) / perChunk;
    EXPECT_EQ(slab.chunks(), expectChunks) << "slot " << slot;
    for (size_t k = 0; k < slots.size(); ++k)
      for (size_t i = 0; i < slot; ++i) slots[k][i] = double(k) + 1e-9 * double(i);
    for (size_t k = 0; k < slots.size(); ++k) {
      EXPECT_EQ(reinterpret_cast<uintptr_t>(slots[k]) % alignof(double), 0u);
      for (size_t i = 0; i < slot; i += 97) ASSERT_EQ(slots[k][i], double(k) + 1e-9 * double(i)) << "slot " << k;
      ASSERT_EQ(slots[k][slot - 1], double(k) + 1e-9 * double(slot - 1)) << "slot " << k;
    }
    slab.reset(slot);
    EXPECT_EQ(slab.chunks(), 0u);
  }
}
