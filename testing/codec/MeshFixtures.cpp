#include "MeshFixtures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>

namespace awc_test {

PolyMesh clothGrid(int nx, int ny, bool quads, double jitter, double waveAmplitude, unsigned seed) {
  PolyMesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double hx = 1.0 / (nx - 1), hy = 1.0 / (ny - 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double x = i * hx, y = j * hy;
      if (i > 0 && j > 0 && i < nx - 1 && j < ny - 1 && jitter > 0) {
        x += jitter * hx * u(rng);
        y += jitter * hy * u(rng);
      }
      m.points.insert(m.points.end(), {x, y, waveAmplitude * std::sin(3 * x) * std::cos(2 * y)});
    }
  auto id = [&](int i, int j) { return int64_t(j) * nx + i; };
  m.cells.offsets = {0};
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      if (quads) {
        m.cells.connectivity.insert(m.cells.connectivity.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
        m.cells.offsets.push_back(int64_t(m.cells.connectivity.size()));
      } else {
        m.cells.connectivity.insert(m.cells.connectivity.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.cells.offsets.push_back(int64_t(m.cells.connectivity.size()));
        m.cells.connectivity.insert(m.cells.connectivity.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        m.cells.offsets.push_back(int64_t(m.cells.connectivity.size()));
      }
    }
  return m;
}

PolyMesh icosphere(int subdivisions, double r, double cx, double cy, double cz) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int64_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                           {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                           {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                           {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  auto normalize = [](std::array<double, 3> p) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return std::array<double, 3>{p[0] / l, p[1] / l, p[2] / l};
  };
  for (auto& p : v) p = normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int64_t, int64_t>, int64_t> mid;
    auto midpoint = [&](int64_t a, int64_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalize({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2}));
      return mid[key] = int64_t(v.size()) - 1;
    };
    std::vector<std::array<int64_t, 3>> g;
    for (auto& tri : f) {
      const int64_t a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f.swap(g);
  }
  PolyMesh m;
  for (auto& p : v) m.points.insert(m.points.end(), {cx + r * p[0], cy + r * p[1], cz + r * p[2]});
  for (auto& tri : f) {
    m.cells.connectivity.insert(m.cells.connectivity.end(), tri.begin(), tri.end());
    m.cells.offsets.push_back(int64_t(m.cells.connectivity.size()));
  }
  return m;
}

void append(PolyMesh& a, const PolyMesh& b) {
  const int64_t shift = a.numPoints();
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  for (size_t c = 0; c + 1 < b.cells.offsets.size(); ++c) {
    for (int64_t k = b.cells.offsets[c]; k < b.cells.offsets[c + 1]; ++k)
      a.cells.connectivity.push_back(b.cells.connectivity[size_t(k)] + shift);
    a.cells.offsets.push_back(int64_t(a.cells.connectivity.size()));
  }
}

PolyMesh multiComponentMesh() {
  PolyMesh m = clothGrid(24, 20, true, 0.2);
  PolyMesh s = icosphere(3, 0.3, 0.5, 0.5, 1.0);
  append(m, s);
  PolyMesh g = clothGrid(12, 12, false, 0.1, 0.05, 7);
  for (size_t i = 0; i < g.points.size(); i += 3) g.points[i] += 2.0;
  append(m, g);
  return m;
}

void rigidMotion(std::vector<double>& p, const double axis[3], double angle, const double t[3]) {
  const double c = std::cos(angle), s = std::sin(angle), C = 1 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  const double R[3][3] = {{c + x * x * C, x * y * C - z * s, x * z * C + y * s},
                          {y * x * C + z * s, c + y * y * C, y * z * C - x * s},
                          {z * x * C - y * s, z * y * C + x * s, c + z * z * C}};
  for (size_t i = 0; i < p.size(); i += 3) {
    const double q[3] = {p[i], p[i + 1], p[i + 2]};
    for (int r = 0; r < 3; ++r) p[i + r] = R[r][0] * q[0] + R[r][1] * q[1] + R[r][2] * q[2] + t[r];
  }
}

} // namespace awc_test
