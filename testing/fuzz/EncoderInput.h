// The encoder fuzzer's input: a compact "spec" of choices (bytes) that
// deterministically expands into a small mesh time series, encoder options
// and point/cell arrays -- valid and invalid ones.  The fuzzer parses fuzz
// bytes into a Spec (missing bytes read as 0, and choice 0 is always the
// ordinary one: an empty input is a valid 2x2 grid with default options);
// awc_fuzz_seeds --encoder writes a few Specs of valid series as seeds.
//
// Sizes are bounded: at most 300 points (348 after tears), about 600
// cells, 4 frames, 3 arrays (and arrays of at most 16 components once the
// encoder accepted their declaration).  A frame may start a new segment
// (EncoderSegments.h): a torn, a remeshed or the same mesh.
#pragma once

#include "EncoderSpec.h"

#include "awc/DataArray.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace awc_fuzz {

// ------------------------------------------------------------------ expansion

// Known codec bugs can be kept out of a long campaign so that it looks for
// others: AWC_ENCODER_FUZZ_SKIP=contexts,framemode,... makes those inputs
// valid (tags: ratemode, framemode, contexts, weights, normalization,
// transform, hierarchy, group, type, assoc, coding, offsets, huge, unused,
// bigvalues).
inline bool skip(const char* tag) {
  static const std::string list = [] {
    const char* e = std::getenv("AWC_ENCODER_FUZZ_SKIP");
    return "," + std::string(e ? e : "") + ",";
  }();
  return list.find("," + std::string(tag) + ",") != std::string::npos;
}

// Grid sizes: mostly small (fast: up to 7), sometimes up to 17.
inline int dim(uint8_t b) { return b < 192 ? 2 + b % 6 : 2 + b % 16; }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <size_t N>
double pick(const double (&table)[N], uint8_t b) {
  return table[b % N];
}

// Choice 0 of every table is the default or an ordinary value.
const double kBitsPerVertex[] = {4, 8, 1, 2, 16, 0.5, 64, 0.01, 1024, 1025, 0, -1, kNaN, kInf, 1e-300, 3.3};
const double kTargetError[] = {1e-4, 1e-3, 1e-2, 0.1, 1e-6, 1e-8, 1e-12, 1e-15,
                               0.5, 2, 100, 0, -1e-4, kNaN, kInf, 1e-300};
const double kReferenceBpv[] = {0, 0, 0, 1, 2, 4, 0.1, 1e6, -1, kNaN, kInf};
const int32_t kKeyframe[] = {32, 1, 2, 3, 4, 0, -1, INT32_MAX};
const int32_t kTruncation[] = {12, 1, 2, 5, 64, 65, 0, -1};
const int32_t kParametricBits[] = {20, 8, 12, 16, 24, 30, 7, 31, 0};
const double kFieldTarget[] = {1e-3, 1e-2, 0.1, 1e-5, 1e-7, 0.5, 1, 1e-12, 0, -1, kNaN, kInf, 1e300, 1e-300};
const double kFieldBits[] = {4, 1, 2, 8, 16, 0.5, 32, 64, 65, 0, -1, kNaN, 0.01};
const double kScale[] = {1, 1e-3, 1e3, 1e-10, 1e10, 1e-150, 1e150, 1e-300, 1e300, 1e-320, 1.7e308, 0};
const double kOffset[] = {0, 0, 1, -1e8, 1e8, 1e15, 1e300, -1e300};
const double kStartTime[] = {0, 5, -1, 1e300, -1e300, kNaN, kInf};
const double kTimeStep[] = {0.5, 1, 1e-9, 1e-300, 0, -1, kNaN, kInf, 1e300};
const double kAmplitude[] = {0.01, 0.1, 1, 1e-6, 10, 1e3, 1e-12, 0};
const double kMagnitude[] = {1, 1e-30, 1e30, 1e6, 1e-300, 1e38, 3e38, 100};

inline awc::FieldCoding fieldCoding(uint8_t mode, uint8_t target) {
  awc::FieldCoding c;
  switch (mode % 7) {
  case 0: c.mode = awc::FieldMode::RelativeMax; break;
  case 1: c.mode = awc::FieldMode::AbsoluteMax; break;
  case 2: c.mode = awc::FieldMode::RelativeRmse; break;
  case 3: c.mode = awc::FieldMode::BitsPerValue; break;
  case 4: c.mode = awc::FieldMode::Lossless; break;
  case 5: c.mode = awc::FieldMode::RelativeMax; break;
  default: c.mode = skip("coding") ? awc::FieldMode::AbsoluteMax : awc::FieldMode(5 + mode % 3); break;  // not a mode
  }
  c.target = c.mode == awc::FieldMode::BitsPerValue ? pick(kFieldBits, target) : pick(kFieldTarget, target);
  if (c.mode == awc::FieldMode::Lossless && target % 4 == 0) c.target = 0;
  if (skip("coding") && c.target > 1e30 && std::isfinite(c.target)) c.target = 1e3;
  if (skip("coding") && c.mode == awc::FieldMode::Lossless) c.target = 0;
  return c;
}

inline awc::EncoderOptions options(const Spec& s) {
  awc::EncoderOptions o;
  const uint8_t rm = s.rateMode % 6;
  o.rateMode = rm < 4 ? awc::RateMode(rm) : rm == 4 || skip("ratemode") ? awc::RateMode::FixedBitsPerVertex : awc::RateMode(4 + s.rateMode % 7);
  o.bitsPerVertex = pick(kBitsPerVertex, s.bpv);
  o.targetError = pick(kTargetError, s.target);
  if (o.rateMode == awc::RateMode::KGError) o.targetError *= 100;  // percent
  if (skip("unused")) {  // the option the rate mode does not use: finite
    if (o.rateMode == awc::RateMode::FixedBitsPerVertex && !std::isfinite(o.targetError)) o.targetError = 1e-4;
    if (o.rateMode != awc::RateMode::FixedBitsPerVertex && !std::isfinite(o.bitsPerVertex)) o.bitsPerVertex = 4;
  }
  const uint8_t fm = s.frameMode % 5;
  o.frameMode = fm < 2 || (fm == 4 && skip("framemode")) ? awc::FrameMode::PFrames : fm < 4 ? awc::FrameMode::IOnly : awc::FrameMode(2 + s.frameMode % 5);
  o.keyframeInterval = kKeyframe[s.keyframe % 8];
  // The keyframe byte's upper bits: the group size (0: the default, so
  // inputs written before groups keep their meaning), an I/P chain, odd and
  // even groups, and an invalid one.
  static constexpr int32_t kGroup[6] = {8, 0, 2, 3, 5, 300};
  const uint8_t gk = uint8_t(s.keyframe / 8 % 6);
  o.groupSize = gk == 5 && skip("group") ? 8 : kGroup[gk];
  o.referenceBitsPerVertex = pick(kReferenceBpv, s.refBpv);
  const uint8_t cm = s.contexts % 4;
  o.contexts = cm < 3 || skip("contexts") ? awc::ContextModel((cm + 2) % 3) : awc::ContextModel(3 + s.contexts % 5);
  o.truncationPoints = kTruncation[s.truncation % 8];
  o.parametricBits = kParametricBits[s.paramBits % 9];
  // Spatial blocks (format 8): one, a few, automatic (one for these sizes),
  // and a count the encoder refuses.
  static constexpr int32_t kBlocks[6] = {1, 2, 3, 7, 0, 300};
  o.blocks = s.blocks % 6 == 5 && skip("blocks") ? 1 : kBlocks[s.blocks % 6];
  // Transform and hierarchy options: mostly the defaults.
  switch (skip("transform") && s.transform % 16 >= 7 ? 0 : s.transform % 16) {
  case 1: o.transform.weights = awc::PredictorWeights::Isotropic; break;
  case 2: o.transform.normalization = awc::TransformOptions::Normalization::GlobalArea; break;
  case 3: o.transform.normalization = awc::TransformOptions::Normalization::None; break;
  case 4: o.transform.maxStencilMass = 1.0; break;
  case 5: o.transform.maxStencilMass = 1e9; break;
  case 6: o.transform.epsilonW = 1e-9, o.transform.sigmaW = 10; break;
  case 7: o.transform.epsilonW = 0; break;          // invalid
  case 8: o.transform.sigmaW = kNaN; break;         // invalid
  case 9: o.transform.maxStencilMass = 0.5; break;  // invalid
  case 10: if (!skip("weights")) o.transform.weights = awc::PredictorWeights(2 + s.transform / 16); break;  // invalid
  case 11:  // invalid
    if (!skip("normalization")) o.transform.normalization = awc::TransformOptions::Normalization(3 + s.transform / 16);
    break;
  case 12: o.transform.scaleExponent = 0.5; break;  // format 12's square root
  case 13: o.transform.scaleExponent = 1.0; break;
  case 14: o.transform.scaleExponent = 0.0; break;  // invalid
  default: break;
  }
  switch (skip("hierarchy") && s.hierarchy % 12 >= 6 ? 0 : s.hierarchy % 12) {
  case 1: o.hierarchy.baseVerticesPerComponent = 3; break;
  case 2: o.hierarchy.baseVerticesPerComponent = 1; break;
  case 3: o.hierarchy.baseVerticesPerComponent = 1000; break;
  case 4: o.hierarchy.edgeLengthCapFactor = 1e9, o.hierarchy.maxNormalTurn = 3.2; break;
  case 5: o.hierarchy.minTriangleQuality = 0, o.hierarchy.boundaryCornerAngle = 0; break;
  case 6: o.hierarchy.baseVerticesPerComponent = 0; break;   // invalid
  case 7: o.hierarchy.baseVerticesPerComponent = -5; break;  // invalid
  case 8: o.hierarchy.edgeLengthCapFactor = kNaN; break;     // invalid
  case 9: o.hierarchy.maxNormalTurn = -1; break;             // invalid
  default: break;
  }
  o.arrays = fieldCoding(s.arraysMode, s.arraysTarget);
  return o;
}

// The parametric frame and the cells.
struct Mesh {
  int64_t numPoints = 0;
  awc::PolygonCells cells;
  std::vector<double> points;  // 3 * numPoints
  double scale = 1;
  // A torn mesh (EncoderSegments.h): how far each vertex has moved apart
  // from the cut, added to every frame (3 * numPoints; empty: none).
  std::vector<double> opening;
};

inline double noiseAt(const Spec& s, size_t i) {
  if (s.noise.empty()) return 0.0;
  return (double(s.noise[i % s.noise.size()]) - 127.5) / 128.0 * (1.0 + double(i / s.noise.size()) * 0.01);
}

inline void addCell(awc::PolygonCells& c, std::initializer_list<int64_t> ids) {
  c.connectivity.insert(c.connectivity.end(), ids.begin(), ids.end());
  c.offsets.push_back(int64_t(c.connectivity.size()));
}

inline Mesh mesh(const Spec& s) {
  Mesh m;
  const uint8_t kind = s.meshKind % 8;  // 0,1: triangles, 2: quads, 3: mixed, 4: cylinder, 5: torus, 6: raw, 7: sphere
  const int nx = dim(s.nx), ny = dim(s.ny);
  const bool wrapX = kind == 4 || kind == 5 || kind == 7, wrapY = kind == 5;
  const int64_t gridPoints = int64_t(nx) * ny;
  const int64_t extra = s.extraPoints % 16 < 12 ? 0 : s.extraPoints % 13;
  m.numPoints = std::min<int64_t>(300, gridPoints + extra);
  if (kind == 6) m.numPoints = 3 + (int64_t(s.nx) | int64_t(s.ny) << 8) % 298;
  m.points.assign(3 * size_t(m.numPoints), 0.0);
  const double pi = 3.14159265358979323846;
  for (int64_t v = 0; v < m.numPoints; ++v) {
    double* p = &m.points[3 * size_t(v)];
    const int i = int(v % nx), j = int(v / nx);
    const double u = double(i) / (wrapX ? nx : nx - 1), w = double(j) / (wrapY ? ny : ny - 1);
    if (kind == 6 || v >= gridPoints) {  // raw layout, or a point in no cell
      p[0] = double(v % 17), p[1] = double(v / 17), p[2] = noiseAt(s, size_t(v));
      continue;
    }
    switch (kind) {
    case 4: p[0] = std::cos(2 * pi * u), p[1] = std::sin(2 * pi * u), p[2] = 2 * w; break;
    case 5: {
      const double r = 1 + 0.3 * std::cos(2 * pi * w);
      p[0] = r * std::cos(2 * pi * u), p[1] = r * std::sin(2 * pi * u), p[2] = 0.3 * std::sin(2 * pi * w);
      break;
    }
    case 7:  // lat-long sphere: every pole vertex at the same coordinates
      p[0] = std::sin(pi * w) * std::cos(2 * pi * u), p[1] = std::sin(pi * w) * std::sin(2 * pi * u),
      p[2] = std::cos(pi * w);
      break;
    default:
      p[0] = u, p[1] = w;
      switch (s.shape % 4) {
      case 0: p[2] = 0.1 * std::sin(3 * u + 5 * w); break;
      case 1: p[2] = 0; break;
      case 2: p[2] = 0.2 * noiseAt(s, size_t(v)); break;
      default: p[2] = 0.5 * u * w; break;
      }
    }
    p[0] += 0.05 * noiseAt(s, size_t(3 * v + 1)) * (s.shape / 4 % 2), p[1] += 0.05 * noiseAt(s, size_t(3 * v + 2)) * (s.shape / 4 % 2);
  }

  // Cells.
  awc::PolygonCells& c = m.cells;
  if (kind == 6) {
    const int64_t V = m.numPoints;
    size_t at = 0;
    auto next = [&] { return at < s.rawCells.size() ? s.rawCells[at++] : uint8_t(0); };
    while (at < s.rawCells.size() && c.numCells() < 100) {
      const int n = next() % 8;
      for (int k = 0; k < n; ++k) {
        const int64_t hi = next(), lo = next();
        c.connectivity.push_back((hi << 8 | lo) % (V + 2));  // V and V + 1: out of range
      }
      c.offsets.push_back(int64_t(c.connectivity.size()));
    }
  } else {
    auto id = [&](int i, int j) { return int64_t((j % ny) * nx + (i % nx)); };
    for (int j = 0; j + (wrapY ? 0 : 1) < ny; ++j)
      for (int i = 0; i + (wrapX ? 0 : 1) < nx; ++i) {
        const int64_t a = id(i, j), b = id(i + 1, j), cc = id(i + 1, j + 1), d = id(i, j + 1);
        const bool quad = kind == 2 || (kind == 3 && (i + 2 * j) % 3 == 0);
        if (quad) {
          addCell(c, {a, b, cc, d});
        } else if ((i + j) % 2 == 0 || kind == 1) {
          addCell(c, {a, b, cc}), addCell(c, {a, cc, d});
        } else {
          addCell(c, {a, b, d}), addCell(c, {b, cc, d});
        }
      }
  }

  // Cell mutations: invalid and imperfect cells (after offsets that do not
  // match the connectivity, no more: the cells cannot be read).
  bool readable = true;
  for (const CellMut& mu : s.cellMuts) {
    const int64_t C = c.numCells();
    if (C == 0 || !readable) break;
    const int64_t cell = mu.cell % C, b = c.offsets[size_t(cell)], n = c.offsets[size_t(cell) + 1] - b;
    const int64_t V = m.numPoints;
    std::vector<int64_t> ids(c.connectivity.begin() + b, c.connectivity.begin() + b + n);
    auto replace = [&](const std::vector<int64_t>& with) {  // cell's vertices := with
      c.connectivity.erase(c.connectivity.begin() + b, c.connectivity.begin() + b + n);
      c.connectivity.insert(c.connectivity.begin() + b, with.begin(), with.end());
      const int64_t delta = int64_t(with.size()) - n;
      for (size_t k = size_t(cell) + 1; k < c.offsets.size(); ++k) c.offsets[k] += delta;
    };
    auto append = [&](const std::vector<int64_t>& with) {
      c.connectivity.insert(c.connectivity.end(), with.begin(), with.end());
      c.offsets.push_back(int64_t(c.connectivity.size()));
    };
    switch (mu.kind % 13) {
    case 0:  // an index out of range
      if (n > 0) ids[mu.value % size_t(n)] = mu.value & 0x100 ? -1 - (mu.value >> 9) % 3 : V + (mu.value >> 9) % 3;
      replace(ids);
      break;
    case 1:  // a repeated vertex
      if (n > 1) ids[size_t(1 + mu.value % (n - 1))] = ids[0];
      replace(ids);
      break;
    case 2:  // one vertex fewer (a triangle becomes a 2-vertex cell)
      if (n > 0) ids.erase(ids.begin() + mu.value % n);
      replace(ids);
      break;
    case 3:  // a long polygon: its own vertices again and neighbours' ids
      for (int k = 0; k < 1 + mu.value % 12; ++k) ids.push_back((ids.empty() ? 0 : ids[size_t(k) % ids.size()] + k + 1) % V);
      replace(ids);
      break;
    case 4:  // a repeated cell
      append(ids);
      break;
    case 5:  // a flap on one of its edges: an edge in three triangles
      if (n >= 2) append({ids[0], ids[1], int64_t(mu.value % V)});
      break;
    case 6:  // reversed orientation
      std::reverse(ids.begin(), ids.end());
      replace(ids);
      break;
    case 7:  // a bow-tie: a triangle touching the mesh at one vertex only
      if (n >= 1) append({ids[0], int64_t(mu.value % V), int64_t((mu.value / 7 + 1) % V)});
      break;
    case 8:  // removed (holes, isolated vertices, more components)
      replace({});
      c.offsets.erase(c.offsets.begin() + cell + 1);
      break;
    case 9:  // an empty or a one-vertex cell
      replace(mu.value % 2 || n == 0 ? std::vector<int64_t>{} : std::vector<int64_t>{ids[0]});
      break;
    case 10:  // a triangle glued to a far vertex (a second fan at that vertex)
      if (n >= 3) append({ids[2], ids[1], int64_t(mu.value % V)});
      break;
    case 11:  // offsets that do not match the connectivity at the ends
      if (skip("offsets")) break;
      readable = false;
      if (mu.value % 4 == 0) c.offsets.back() += 1 + mu.value / 4 % 3;
      else if (mu.value % 4 == 1) c.offsets.front() = 1;
      else if (mu.value % 4 == 2 && !c.connectivity.empty()) c.connectivity.pop_back();
      else c.connectivity.push_back(0);
      break;
    default: break;  // no change
    }
  }

  // Scale and offset, then single coordinates.
  m.scale = pick(kScale, s.scale);
  double off = pick(kOffset, s.offset);

  for (double& x : m.points) x = off + m.scale * x;
  return m;
}

inline double coordValue(uint8_t sel, const double* points, int64_t V, int64_t i) {
  switch (sel % 12) {
  case 0: return points[i] * (1 + 1e-12);
  case 1: return kNaN;
  case 2: return kInf;
  case 3: return -kInf;
  case 4: return 1e308;
  case 5: return -1e308;
  case 6: return 1e-308;
  case 7: return 0.0;
  case 8: return 5e-324;
  case 9: return points[(i + 3) % (3 * V)];  // equal to the next vertex
  case 10: return points[i] * 2;
  default: return -points[i];
  }
}

// With AWC_ENCODER_FUZZ_SKIP=huge: finite coordinates kept within 1e30 (an
// extent beyond float32's range is a known bug; see corpus/encoder/README.md).
inline void tame(std::vector<double>& points) {
  if (!skip("huge")) return;
  for (double& x : points)
    if (std::isfinite(x)) x = std::max(-1e30, std::min(x, 1e30));
}

inline void applyCoords(const std::vector<CoordMut>& muts, std::vector<double>& points) {
  const int64_t V = int64_t(points.size() / 3);
  if (V == 0) return;
  for (const CoordMut& mu : muts) {
    const int64_t i = mu.vertex % (3 * V);
    if (mu.value % 12 == 9) {  // the whole vertex equal to its neighbour
      const int64_t v = i / 3, w = (v + 1) % V;
      for (int k = 0; k < 3; ++k) points[size_t(3 * v + k)] = points[size_t(3 * w + k)];
    } else {
      points[size_t(i)] = coordValue(mu.value, points.data(), V, i);
    }
  }
}

// Frame f's positions from the parametric frame.
inline std::vector<double> framePositions(const Spec& s, const Mesh& m, size_t f) {
  std::vector<double> p = m.points;
  const FrameSpec& fs = s.frames[f];
  const double a = pick(kAmplitude, fs.amp) * (m.scale == 0 ? 1 : m.scale) * double(f + 1);
  const int64_t V = m.numPoints;
  switch (fs.motion % 9) {
  case 0: break;  // the parametric frame itself
  case 1:
    for (int64_t v = 0; v < V; ++v) p[size_t(3 * v)] += a, p[size_t(3 * v + 2)] -= 0.5 * a;
    break;
  case 2: {
    const double c = std::cos(a), sn = std::sin(a);
    for (int64_t v = 0; v < V; ++v) {
      const double x = p[size_t(3 * v)], y = p[size_t(3 * v + 1)];
      p[size_t(3 * v)] = c * x - sn * y, p[size_t(3 * v + 1)] = sn * x + c * y;
    }
    break;
  }
  case 3:
    for (double& x : p) x *= 1 + a;
    break;
  case 4:
    for (size_t i = 0; i < p.size(); ++i) p[i] += a * noiseAt(s, i + 7 * f);
    break;
  case 5:
    for (int64_t v = 0; v < V; ++v) p[size_t(3 * v + 2)] += a * std::sin(p[size_t(3 * v)] / (m.scale == 0 ? 1 : m.scale) * 4 + double(f));
    break;
  case 6:
    for (double& x : p) x += a * 1e6;
    break;
  case 7:  // every vertex at one point
    for (int64_t v = 0; v < V; ++v)
      for (int k = 0; k < 3; ++k) p[size_t(3 * v + k)] = p[size_t(k)];
    break;
  default:  // different frames: a wave with the frame index
    for (int64_t v = 0; v < V; ++v) p[size_t(3 * v + 1)] += a * std::cos(double(v) * 0.3 + double(f));
    break;
  }
  for (size_t i = 0; i < m.opening.size() && i < p.size(); ++i) p[i] += m.opening[i];
  applyCoords(s.coords, p);
  applyCoords(fs.coords, p);
  tame(p);
  return p;
}

inline std::vector<double> times(const Spec& s) {
  std::vector<double> t;
  for (size_t f = 0; f < s.frames.size(); ++f)
    t.push_back(f == 0 ? pick(kStartTime, s.frames[0].time) : t.back() + pick(kTimeStep, s.frames[f].time));
  return t;
}

} // namespace awc_fuzz

#include "EncoderArrays.h"
#include "EncoderSegments.h"
