// Writes small valid .awc files as the decoder fuzzer's seed corpus: I- and
// P-frames, quads and triangles, integer (lossless) arrays, lossy point
// arrays (wavelet streams), lossy cell arrays (quantized) and a mesh that
// changes (two segments), and a file of three spatial blocks (format 9, or 8 before).
// With --encoder: the encoder fuzzer's seeds instead, valid series in its
// input encoding (EncoderInput.h), three of them with segments (a tear, a
// remesh, the same mesh).
#include "awc/Encoder.h"

#include "EncoderInput.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

struct Grid {
  std::vector<double> p;
  awc::PolygonCells cells;
  int64_t V = 0;
};

Grid grid(int nx, int ny, bool quads) {
  Grid g;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) g.p.insert(g.p.end(), {double(i) / nx, double(j) / ny, 0.1 * std::sin(i + 2.0 * j)});
  awc::PolygonCells& cells = g.cells;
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
  g.V = int64_t(nx) * ny;
  return g;
}

// segmentAt >= 1: from that frame on the grid has two more columns (a new
// segment, format 5).
void write(const std::string& path, int nx, int ny, bool quads, awc::FrameMode mode, int frames, int segmentAt = -1,
           int blocks = 1) {
  Grid g = grid(nx, ny, quads);
  awc::EncoderOptions o;
  o.blocks = blocks;
  o.frameMode = mode;
  o.bitsPerVertex = 6;
  o.keyframeInterval = 3;
  auto arraysFor = [](const Grid& g) {
    return std::vector<awc::DataArray>{
        {"id", awc::Association::Point, awc::ValueType::Int32, 1, g.V, std::vector<uint8_t>(4 * g.V, 7)},
        {"t", awc::Association::Cell, awc::ValueType::Float32, 1, g.cells.numCells(), {}},
        {"v", awc::Association::Point, awc::ValueType::Float32, 3, g.V, {}}};
  };
  std::vector<awc::DataArray> a = arraysFor(g);
  awc::Encoder e;
  e.open(path, g.p.data(), g.V, g.cells, o, {awc::fieldInfoOf(a[0]), awc::fieldInfoOf(a[1]), awc::fieldInfoOf(a[2])});
  for (int f = 0; f < frames; ++f) {
    const bool starts = f == segmentAt;
    if (starts) {
      g = grid(nx + 2, ny, quads);
      a = arraysFor(g);
    }
    std::vector<double> q = g.p;
    for (size_t k = 2; k < q.size(); k += 3) q[k] += 0.05 * f * q[k - 2];
    if (starts) e.startSegment(q.data(), g.V, g.cells);
    std::vector<float> tv(size_t(g.cells.numCells())), vv(3 * size_t(g.V));
    for (size_t c = 0; c < tv.size(); ++c) tv[c] = float(std::sin(0.3 * double(c) + f));
    for (size_t k = 0; k < vv.size(); ++k) vv[k] = float(q[k] * q[k] + 0.1 * f);
    a[1].bytes.assign(reinterpret_cast<uint8_t*>(tv.data()), reinterpret_cast<uint8_t*>(tv.data() + tv.size()));
    a[2].bytes.assign(reinterpret_cast<uint8_t*>(vv.data()), reinterpret_cast<uint8_t*>(vv.data() + vv.size()));
    e.addFrame(0.5 * f, q.data(), f == 0 || starts ? a : std::vector<awc::DataArray>{a[1], a[2]});
  }
  e.finish();
}

awc_fuzz::ArraySpec array(uint8_t assoc, uint8_t type, uint8_t comps, uint8_t where, uint8_t mode, uint8_t target,
                          uint8_t pattern) {
  awc_fuzz::ArraySpec a;
  a.assoc = assoc, a.type = type, a.comps = comps, a.codingWhere = where, a.codingMode = mode;
  a.codingTarget = target, a.pattern = pattern;
  return a;
}

awc_fuzz::FrameSpec frame(uint8_t motion, uint8_t amp) {
  awc_fuzz::FrameSpec f;
  f.motion = motion, f.amp = amp;
  return f;
}

// Choices are indices into EncoderInput.h's tables (0: the default); grid
// sizes as dim() reads them (2 + b % 6, or 2 + b % 16 from 192 on).
void writeEncoderSeeds(const std::string& dir) {
  using awc_fuzz::Spec;
  std::vector<std::pair<std::string, Spec>> seeds;
  std::vector<uint8_t> noise;
  for (int k = 0; k < 32; ++k) noise.push_back(uint8_t((k * 97 + 13) % 256));
  {  // triangles, defaults, a point and an integer cell array
    Spec s;
    s.meshKind = 0, s.nx = 5, s.ny = 5, s.noise = noise;
    s.frames = {frame(0, 0), frame(5, 1), frame(8, 0)};
    s.arrays = {array(0, 0, 0, 0, 0, 0, 0), array(4, 7, 0, 0, 0, 0, 2)};
    seeds.push_back({"tris-default", s});
  }
  {  // the same in three spatial blocks, an RMSE target
    Spec s;
    s.meshKind = 0, s.nx = 7, s.ny = 6, s.rateMode = 1, s.noise = noise, s.blocks = 2;
    s.frames = {frame(0, 0), frame(5, 1), frame(8, 0)};
    s.arrays = {array(0, 0, 0, 0, 0, 0, 0), array(4, 7, 0, 0, 0, 0, 2)};
    seeds.push_back({"tris-blocks", s});
  }
  {  // quads, max error 1e-3, I-frames, float64 vectors and a lossy cell array
    Spec s;
    s.meshKind = 2, s.nx = 5, s.ny = 2, s.rateMode = 3, s.target = 1, s.frameMode = 2, s.noise = noise;
    s.frames = {frame(5, 1), frame(2, 1), frame(4, 0), frame(5, 1)};
    s.arrays = {array(0, 1, 1, 1, 1, 1, 0), array(4, 0, 0, 1, 2, 0, 3)};
    seeds.push_back({"quads-maxerror", s});
  }
  {  // torus, RMSE target, keyframes every 2, per-axis contexts, lossless and bpv arrays
    Spec s;
    s.meshKind = 5, s.nx = 206, s.ny = 6, s.rateMode = 1, s.keyframe = 2, s.contexts = 2, s.noise = noise;
    s.frames = {frame(0, 0), frame(3, 1), frame(8, 1)};
    s.arrays = {array(0, 0, 2, 1, 4, 0, 0), array(1, 0, 0, 1, 3, 0, 5)};
    seeds.push_back({"torus-rmse", s});
  }
  {  // lat-long sphere (equal pole vertices), KG target, reference budget
    Spec s;
    s.meshKind = 7, s.nx = 5, s.ny = 4, s.rateMode = 2, s.target = 2, s.refBpv = 4, s.noise = noise;
    s.frames = {frame(1, 0), frame(4, 0), frame(4, 1)};
    seeds.push_back({"sphere-kg", s});
  }
  {  // mixed quads and triangles, 8 bpv, three arrays, one left out later
    Spec s;
    s.meshKind = 3, s.nx = 205, s.ny = 205, s.bpv = 1, s.contexts = 1, s.noise = noise;
    s.frames = {frame(0, 0), frame(5, 0), frame(5, 1), frame(2, 0)};
    s.frames[2].omit = 2;
    s.arrays = {array(0, 0, 1, 0, 0, 0, 7), array(4, 3, 0, 0, 0, 0, 6), array(0, 1, 0, 1, 0, 1, 4)};
    seeds.push_back({"mixed-bpv", s});
  }
  {  // cells straight from bytes: a tetrahedron
    Spec s;
    s.meshKind = 6, s.nx = 1, s.ny = 0, s.noise = noise;
    const int tetra[4][3] = {{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {0, 2, 3}};
    for (const auto& t : tetra) {
      s.rawCells.push_back(3);
      for (int k = 0; k < 3; ++k) s.rawCells.push_back(0), s.rawCells.push_back(uint8_t(t[k]));
    }
    s.frames = {frame(0, 0), frame(1, 1)};
    seeds.push_back({"raw-tetra", s});
  }
  // Segments (EncoderSegments.h).  dim(5) x dim(4) = 7 x 6 grid, V = 42:
  // cut 19 puts the pivot at vertex 3 (column 3 of 7), the middle.
  auto segment = [](uint8_t kind, uint8_t flags, uint8_t cut, uint8_t depth, uint8_t pull, uint8_t meshKind = 0,
                    uint8_t nx = 0, uint8_t ny = 0) {
    awc_fuzz::SegmentSpec g;
    g.kind = kind, g.flags = flags, g.cut = cut, g.depth = depth, g.pull = pull;
    g.meshKind = meshKind, g.nx = nx, g.ny = ny;
    return g;
  };
  {  // a tear half-way up the middle column, then all the way: inherited frames, edited cells
    Spec s;
    s.meshKind = 0, s.nx = 5, s.ny = 4, s.noise = noise;
    s.frames = {frame(0, 0), frame(5, 1), frame(5, 1), frame(8, 0)};
    s.arrays = {array(0, 0, 0, 0, 0, 0, 0), array(4, 7, 0, 0, 0, 0, 2)};
    s.segments = {segment(0, 0, 0, 0, 0), segment(1, 0, 19, 63, 1), {}, segment(1, 1, 19, 127, 1)};
    seeds.push_back({"segments-tear", s});
  }
  {  // quads, max error: remeshed as a torus, then the same torus re-parametrized
    Spec s;
    s.meshKind = 2, s.nx = 3, s.ny = 2, s.rateMode = 3, s.target = 1, s.noise = noise;
    s.frames = {frame(0, 0), frame(5, 1), frame(2, 1), frame(4, 0)};
    s.arrays = {array(0, 0, 1, 0, 0, 0, 0), array(4, 0, 0, 1, 2, 0, 3)};
    s.segments = {{}, {}, segment(3, 0, 0, 0, 0, 5, 4, 3), segment(4, 1, 0, 0, 0)};
    seeds.push_back({"segments-remesh", s});
  }
  {  // the same mesh inherited (rest shape), a tear along y not inherited; refused calls on the way
    Spec s;
    s.meshKind = 3, s.nx = 5, s.ny = 4, s.rateMode = 1, s.keyframe = 3, s.noise = noise;
    s.frames = {frame(0, 0), frame(2, 1), frame(5, 1)};
    s.arrays = {array(0, 0, 0, 0, 0, 0, 7)};
    s.segments = {segment(0, 8, 0, 0, 0), segment(5, 1 | 8, 0, 0, 0), segment(6, 0, 128, 128 | 90, 2)};
    seeds.push_back({"segments-same-torn-y", s});
  }
  for (const auto& [name, spec] : seeds) {
    const std::vector<uint8_t> bytes = awc_fuzz::serialize(spec);
    FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
    if (!f) continue;
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
  }
}

} // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--encoder") {
    writeEncoderSeeds(argv[2]);
    return 0;
  }
  if (argc != 2) {
    std::fprintf(stderr, "usage: awc_fuzz_seeds [--encoder] DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  write(dir + "/quads-p.awc", 6, 5, true, awc::FrameMode::PFrames, 5);
  write(dir + "/tris-i.awc", 5, 5, false, awc::FrameMode::IOnly, 3);
  write(dir + "/one-frame.awc", 4, 4, true, awc::FrameMode::PFrames, 1);
  write(dir + "/segments.awc", 4, 4, true, awc::FrameMode::PFrames, 5, 2);
  write(dir + "/blocks.awc", 7, 6, false, awc::FrameMode::PFrames, 4, -1, 3);  // blocks
  return 0;
}
