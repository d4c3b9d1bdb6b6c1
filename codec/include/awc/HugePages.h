// Large buffers in huge pages (the codec's own, and the VTK arrays the
// reader fills).  A buffer filled right after it is allocated faults its
// memory in one 4 KiB page at a time, and on a virtual machine a fault
// costs microseconds (9 us on the 2-core VM of docs/BENCHMARKS.md): a
// million-vertex start-up spent 12-19 % of its time there, and a step
// through the reader, whose output arrays are fresh memory every step
// (ParaView frees the last step's), about half of its own.  Linux gives a
// transparent huge page (2 MiB, one fault) only where asked (the "madvise"
// setting, Debian's default).  Advice only: where huge pages are off or
// none is free, the same 4 KiB pages.  Values never depend on it.
#pragma once

#include <cstddef>

namespace awc {

// Asks for huge pages on the whole 2 MiB pages inside [p, p + bytes), for
// memory not written yet; does nothing below kHugePageMinBytes or off Linux.
void adviseHugePages(const void* p, size_t bytes);
constexpr size_t kHugePageMinBytes = size_t(4) << 20;

} // namespace awc
