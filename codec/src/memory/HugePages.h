// std::vector helpers over awc::adviseHugePages (awc/HugePages.h says why).
#pragma once

#include "awc/HugePages.h"

#include <cstddef>
#include <vector>

namespace awc {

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
