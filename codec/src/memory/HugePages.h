// Large buffers in huge pages.  A buffer filled right after it is allocated
// faults its memory in one 4 KiB page at a time, and on a virtual machine a
// fault costs microseconds (9 us on the 2-core VM of docs/BENCHMARKS.md):
// a million-vertex start-up spent 12-19 % of its time there.  Linux gives a
// transparent huge page (2 MiB, one fault) only where asked (the "madvise"
// setting, Debian's default), so the few buffers sized by the mesh ask,
// before they are first written.  Advice only: where huge pages are off or
// none is free, the same 4 KiB pages.  Values never depend on it.
#pragma once

#include <cstddef>
#include <vector>

namespace awc {

// Asks for huge pages on the whole 2 MiB pages inside [p, p + bytes); does
// nothing below kHugePageMinBytes or off Linux.
void adviseHugePages(const void* p, size_t bytes);
constexpr size_t kHugePageMinBytes = size_t(4) << 20;

// v.reserve(n), then the advice on the capacity: for buffers about to be
// filled (push_back, insert, assign or resize up to n).
template <class T, class A>
void reserveLarge(std::vector<T, A>& v, size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  adviseHugePages(v.data(), v.capacity() * sizeof(T));
}

// v.resize(n) (new elements value-initialized) on advised memory.
template <class T, class A>
void resizeLarge(std::vector<T, A>& v, size_t n) {
  reserveLarge(v, n);
  v.resize(n);
}

// v.assign(n, x) on advised memory.
template <class T, class A>
void assignLarge(std::vector<T, A>& v, size_t n, const T& x) {
  v.clear();
  reserveLarge(v, n);
  v.assign(n, x);
}

} // namespace awc
