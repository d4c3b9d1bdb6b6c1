// Small helpers the benchmark programs share: wall-clock timing, medians,
// printf-style number formatting for the Markdown tables they print, and the
// cells of the generated grids they measure when there is no shared data.
#pragma once

#include "awc/TriangleMesh.h"

#include <cstdint>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace awc_bench {

using Clock = std::chrono::steady_clock;

inline double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
inline double since(Clock::time_point t) { return seconds(t, Clock::now()); }

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

inline std::string fmt(const char* format, double x) {
  char b[64];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

// Quads of an n x n vertex grid, vertex j * n + i, row by row.
inline awc::PolygonCells gridQuads(int n) {
  awc::PolygonCells cells;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int64_t a = int64_t(j) * n + i;
      cells.connectivity.insert(cells.connectivity.end(), {a, a + 1, a + n + 1, a + n});
      cells.offsets.push_back(int64_t(cells.connectivity.size()));
    }
  return cells;
}

} // namespace awc_bench
