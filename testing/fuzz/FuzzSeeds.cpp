// Writes small valid .awc files as the fuzzer's seed corpus: I- and P-frames,
// quads and triangles, integer (lossless) arrays, lossy point arrays
// (wavelet streams) and lossy cell arrays (quantized).
#include "awc/Encoder.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

void write(const std::string& path, int nx, int ny, bool quads, awc::FrameMode mode, int frames) {
  std::vector<double> p;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) p.insert(p.end(), {double(i) / nx, double(j) / ny, 0.1 * std::sin(i + 2.0 * j)});
  awc::PolygonCells cells;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int64_t a = j * nx + i;
      if (quads) {
        cells.connectivity.insert(cells.connectivity.end(), {a, a + 1, a + nx + 1, a + nx});
        cells.offsets.push_back(int64_t(cells.connectivity.size()));
      } else {
        cells.connectivity.insert(cells.connectivity.end(), {a, a + 1, a + nx + 1});
        cells.offsets.push_back(int64_t(cells.connectivity.size()));
        cells.connectivity.insert(cells.connectivity.end(), {a, a + nx + 1, a + nx});
        cells.offsets.push_back(int64_t(cells.connectivity.size()));
      }
    }
  awc::EncoderOptions o;
  o.frameMode = mode;
  o.bitsPerVertex = 6;
  o.keyframeInterval = 3;
  const int64_t V = int64_t(nx) * ny;
  awc::DataArray id{"id", awc::Association::Point, awc::ValueType::Int32, 1, V, std::vector<uint8_t>(4 * V, 7)};
  awc::DataArray t{"t", awc::Association::Cell, awc::ValueType::Float32, 1, cells.numCells(), {}};
  awc::DataArray v{"v", awc::Association::Point, awc::ValueType::Float32, 3, V, {}};
  awc::Encoder e;
  e.open(path, p.data(), V, cells, o, {awc::fieldInfoOf(id), awc::fieldInfoOf(t), awc::fieldInfoOf(v)});
  for (int f = 0; f < frames; ++f) {
    std::vector<double> q = p;
    for (size_t k = 2; k < q.size(); k += 3) q[k] += 0.05 * f * q[k - 2];
    std::vector<float> tv(size_t(cells.numCells())), vv(3 * size_t(V));
    for (size_t c = 0; c < tv.size(); ++c) tv[c] = float(std::sin(0.3 * double(c) + f));
    for (size_t k = 0; k < vv.size(); ++k) vv[k] = float(q[k] * q[k] + 0.1 * f);
    t.bytes.assign(reinterpret_cast<uint8_t*>(tv.data()), reinterpret_cast<uint8_t*>(tv.data() + tv.size()));
    v.bytes.assign(reinterpret_cast<uint8_t*>(vv.data()), reinterpret_cast<uint8_t*>(vv.data() + vv.size()));
    e.addFrame(0.5 * f, q.data(), f == 0 ? std::vector<awc::DataArray>{id, t, v} : std::vector<awc::DataArray>{t, v});
  }
  e.finish();
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: awc_fuzz_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  write(dir + "/quads-p.awc", 6, 5, true, awc::FrameMode::PFrames, 5);
  write(dir + "/tris-i.awc", 5, 5, false, awc::FrameMode::IOnly, 3);
  write(dir + "/one-frame.awc", 4, 4, true, awc::FrameMode::PFrames, 1);
  return 0;
}
