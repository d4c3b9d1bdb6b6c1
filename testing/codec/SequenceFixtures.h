// Small generated sequences for the sequence-codec tests: an open cloth-like
// grid with quads that bends, waves and drifts, and rigid motions of a mesh.
#pragma once

#include "MeshFixtures.h"

#include "awc/Error.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>
#include <unistd.h>

namespace awc_test {

struct Sequence {
  PolyMesh mesh;  // frame 0 and the cells
  std::vector<std::vector<double>> frames;
  std::vector<double> times;
};

inline Sequence wavingCloth(int nx = 24, int ny = 20, int frames = 12) {
  Sequence s;
  s.mesh = clothGrid(nx, ny, true, 0.2, 0.05);
  for (int f = 0; f < frames; ++f) {
    const double t = 0.1 * f;
    std::vector<double> p = s.mesh.points;
    for (size_t i = 0; i < p.size(); i += 3) {
      const double x = s.mesh.points[i], y = s.mesh.points[i + 1];
      p[i + 2] += 0.15 * std::sin(4 * x - 6 * t) * y + 0.2 * t * x * x;
      p[i] += 0.05 * t;  // drift
    }
    s.frames.push_back(std::move(p));
    s.times.push_back(0.25 + 0.04 * f);
  }
  return s;
}

inline Sequence rigidlyMoving(const PolyMesh& mesh, int frames) {
  Sequence s;
  s.mesh = mesh;
  for (int f = 0; f < frames; ++f) {
    std::vector<double> p = mesh.points;
    const double axis[3] = {0.0, 0.6, 0.8}, t[3] = {0.3 * f, -0.1 * f, 0.05 * f};
    rigidMotion(p, axis, 0.15 * f, t);
    s.frames.push_back(std::move(p));
    s.times.push_back(double(f));
  }
  return s;
}

// A series whose mesh changes twice, as a simulation's does when bodies
// appear or a sheet is remeshed: a waving cloth (frames 0-4), the cloth
// with a sphere dropped beside it (5-9), then the cloth remeshed finer
// with the sphere (10-13).  meshOf[f] is frame f's mesh.
struct ChangingSequence {
  std::vector<PolyMesh> meshes;
  std::vector<int> meshOf;
  std::vector<std::vector<double>> frames;
  std::vector<double> times;
  const PolyMesh& meshAt(size_t f) const { return meshes[size_t(meshOf[f])]; }
  int64_t pointsAt(size_t f) const { return meshAt(f).numPoints(); }
};

inline ChangingSequence changingMesh() {
  ChangingSequence s;
  s.meshes.push_back(clothGrid(16, 12, true, 0.2, 0.05));
  PolyMesh withBody = s.meshes[0];
  append(withBody, icosphere(2, 0.2, 0.5, 0.5, 0.6));
  s.meshes.push_back(withBody);
  PolyMesh finer = clothGrid(24, 18, false, 0.1, 0.05, 7);
  append(finer, icosphere(2, 0.2, 0.5, 0.5, 0.6));
  s.meshes.push_back(finer);
  const int clothPoints[3] = {16 * 12, 16 * 12, 24 * 18};
  for (int f = 0; f < 14; ++f) {
    const int m = f < 5 ? 0 : f < 10 ? 1 : 2;
    const double t = 0.1 * f;
    std::vector<double> p = s.meshes[size_t(m)].points;
    for (size_t i = 0; i < p.size(); i += 3) {
      const bool cloth = int(i / 3) < clothPoints[m];
      const double x = p[i], y = p[i + 1];
      if (cloth) p[i + 2] += 0.15 * std::sin(4 * x - 6 * t) * y + 0.2 * t * x * x;
      else p[i + 2] -= 0.02 * (f - 5) * (f - 5);  // the sphere falls
    }
    s.meshOf.push_back(m);
    s.frames.push_back(std::move(p));
    s.times.push_back(0.5 + 0.04 * f);
  }
  return s;
}

// A cloth that tears the way Bullet's cutLink tears one: a slit grows up
// from the bottom edge along the middle column (by default at frame 4 four
// vertices deep, at frame 8 eight); each cut vertex gets a twin appended after the
// existing points, which the cells right of the slit use, and the two
// sides are pulled apart.  Every old vertex keeps its index.  (nx, ny,
// stage: the grid and the frames per stage; the slit is ny/3 and 2ny/3
// deep.)
inline ChangingSequence tearingCloth(int nx = 16, int ny = 14, int stage = 4) {
  const int c = nx / 2;
  ChangingSequence s;
  const PolyMesh grid = clothGrid(nx, ny, false, 0.1, 0.05, 3);
  for (int depth : {0, ny / 3, 2 * ny / 3}) {
    PolyMesh m = grid;
    std::vector<int64_t> twin(size_t(nx * ny), -1);
    for (int j = 0; j < depth; ++j) {
      const int64_t v = int64_t(j) * nx + c;
      twin[size_t(v)] = m.numPoints();
      m.points.insert(m.points.end(), grid.points.begin() + 3 * v, grid.points.begin() + 3 * v + 3);
    }
    for (int64_t k = 0; k < m.cells.numCells(); ++k) {
      const int64_t b = m.cells.offsets[size_t(k)], e = m.cells.offsets[size_t(k) + 1];
      double x = 0;
      for (int64_t i = b; i < e; ++i) x += grid.points[3 * size_t(m.cells.connectivity[size_t(i)])] / double(e - b);
      if (x <= grid.points[3 * size_t(c)]) continue;  // left of the slit
      for (int64_t i = b; i < e; ++i) {
        int64_t& v = m.cells.connectivity[size_t(i)];
        if (twin[size_t(v)] >= 0) v = twin[size_t(v)];
      }
    }
    s.meshes.push_back(std::move(m));
  }
  const double xc = grid.points[3 * size_t(c)];
  for (int f = 0; f < 3 * stage; ++f) {
    const int m = f / stage;
    const PolyMesh& mesh = s.meshes[size_t(m)];
    std::vector<double> p = mesh.points;
    // Which side a point is on: twins are right of the slit.
    for (int64_t v = 0; v < mesh.numPoints(); ++v) {
      const bool right = v >= int64_t(nx * ny) || p[3 * size_t(v)] > xc;
      const double y = p[3 * size_t(v) + 1], pull = 0.02 * f * (1 - y);
      p[3 * size_t(v)] += right ? pull : -pull;
      p[3 * size_t(v) + 2] += 0.1 * std::sin(3 * p[3 * size_t(v)] - 0.4 * f) * y;
    }
    s.meshOf.push_back(m);
    s.frames.push_back(std::move(p));
    s.times.push_back(0.1 * f);
  }
  return s;
}

// The message of the awc::Error fn throws, or "" when it throws none.
template <class F>
std::string errorOf(F fn) {
  try {
    fn();
  } catch (const awc::Error& e) {
    return e.what();
  }
  return "";
}

// A whole file's bytes (empty when it cannot be read), and bytes written
// as a file.
inline std::vector<uint8_t> fileBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), {});
}

inline void writeFileBytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

// A temporary directory removed with the object.
struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/awc-test-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() {
    std::string cmd = "rm -rf '" + path + "'";
    if (std::system(cmd.c_str()) != 0) {
    }
  }
  std::string file(const std::string& name) const { return path + "/" + name; }
};

} // namespace awc_test
