// Construction of the transform's flat tables from M_par and the hierarchy,
// and the per-frame analysis / synthesis over them.
#include "transform/WaveletTransform.h"

#include "parallel/WorkPool.h"

#include "awc/Error.h"
#include "memory/HugePages.h"
#include "mesh/LevelRings.h"
#include "transform/LocalFrame.h"
#include "transform/PredictionStencil.h"
#include "mesh/Vec3.h"

#include <algorithm>
#include <cmath>

namespace awc {

WaveletTransform WaveletTransform::build(const TriangleMesh& parametric, const ProgressiveHierarchy& hierarchy,
                                         const TransformOptions& options) {
  if (parametric.numVertices() != hierarchy.numVertices())
    throw Error("transform: hierarchy and parametric mesh differ in vertex count");
  return build(parametric, hierarchy, LevelRings::build(parametric, hierarchy), options);
}

WaveletTransform WaveletTransform::build(const TriangleMesh& parametric, const ProgressiveHierarchy& hierarchy,
                                         const LevelRings& rings, const TransformOptions& options) {
  if (parametric.numVertices() != hierarchy.numVertices())
    throw Error("transform: hierarchy and parametric mesh differ in vertex count");
  if (rings.numCollapses() != hierarchy.collapses().size())
    throw Error("transform: the level rings are not the hierarchy's");
  // The finest level's lowest vertex that is not one fan at its level,
  // before any work (the message names the same vertex on any thread count).
  for (size_t i = 0; i < rings.numCollapses(); ++i)
    if (!rings.manifold(i))
      throw Error("transform: vertex " + std::to_string(hierarchy.collapses()[i].vertex) +
                  " is not manifold at its level");
  WaveletTransform w;
  const int32_t V = parametric.numVertices();
  const double* pos = parametric.positions().data();
  w.numVertices_ = V;
  w.baseVertex_ = hierarchy.baseVertices();
  auto triArea = [&](const int32_t* tr) {
    return 0.5 * norm(cross(load3(pos, tr[1]) - load3(pos, tr[0]), load3(pos, tr[2]) - load3(pos, tr[0])));
  };

  // One-ring areas of the finest level, each summed over the vertex's
  // triangles in ascending order: the normalization's unit.
  std::vector<double> ringArea(static_cast<size_t>(V), 0.0);
  double finestMeanArea = 1.0;
  {
    const std::vector<int32_t>& T = parametric.triangles();
    std::vector<uint8_t> used(static_cast<size_t>(V), 0);
    for (size_t t = 0; t + 2 < T.size(); t += 3) {
      const double a = triArea(&T[t]);
      for (int k = 0; k < 3; ++k) ringArea[size_t(T[t + size_t(k)])] += a, used[size_t(T[t + size_t(k)])] = 1;
    }
    double sum = 0;
    int64_t count = 0;
    for (int32_t v = 0; v < V; ++v)
      if (used[size_t(v)]) sum += ringArea[size_t(v)], ++count;
    const double mean = count ? sum / double(count) : 1.0;
    if (mean > 0) finestMeanArea = mean;
  }
  // sqrt(area at the level / unit); never below 1 (a vertex moves at least itself).
  auto scaleOf = [&](int32_t v, double a) {
    using N = TransformOptions::Normalization;
    if (options.normalization == N::None || !(a > 0)) return 1.0;
    const double unit = options.normalization == N::GlobalArea ? finestMeanArea : ringArea[size_t(v)];
    // The square root as such for 0.5 (files before format 13): pow is not
    // guaranteed to round it the same way.
    const double s = !(unit > 0) ? 1.0 : options.scaleExponent == 0.5 ? std::sqrt(a / unit)
                                                                      : std::pow(a / unit, options.scaleExponent);
    return options.normalization == N::GlobalArea ? s : std::max(1.0, s);
  };
  w.baseScale_.assign(w.baseVertex_.size(), 1.0);
  for (size_t k = 0; k < w.baseVertex_.size(); ++k) {
    double a = 0;
    for (int32_t t = rings.baseTriangleOffsets[k]; t < rings.baseTriangleOffsets[k + 1]; ++t)
      a += triArea(rings.baseTriangles[size_t(t)].data());
    w.baseScale_[k] = scaleOf(w.baseVertex_[k], a);
  }

  // Coefficients coarse to fine: batch B-1 first.  source[d]: coefficient
  // d's collapse.  The rings go to their places directly (their sizes are
  // known); stencils, of unknown size, per chunk, then joined in order.
  const int32_t B = hierarchy.numBatches();
  const int32_t D = int32_t(hierarchy.collapses().size());
  std::vector<int32_t> source;
  source.reserve(size_t(D));
  w.levelOffsets_.assign(1, 0);
  w.ringOffsets_.assign(1, 0);
  for (int32_t b = B - 1; b >= 0; --b) {
    for (int32_t i = hierarchy.batchOffsets()[size_t(b)]; i < hierarchy.batchOffsets()[size_t(b) + 1]; ++i) {
      source.push_back(i);
      w.ringOffsets_.push_back(w.ringOffsets_.back() + rings.ringSize(size_t(i)));
    }
    w.levelOffsets_.push_back(int32_t(source.size()));
  }
  const size_t R = size_t(w.ringOffsets_.back());
  resizeLarge(w.detailVertex_, size_t(D));
  resizeLarge(w.scale_, size_t(D));
  resizeLarge(w.invScale_, size_t(D));
  resizeLarge(w.ringVertex_, R);
  // One mask pair per distinct (ring size, open) pair, in order of first use.
  resizeLarge(w.maskStart_, size_t(D));
  {
    std::vector<int32_t> startOf;  // index 2 * size + open, -1: not stored yet
    std::vector<double> alpha, beta;
    for (int32_t d = 0; d < D; ++d) {
      const size_t i = size_t(source[size_t(d)]);
      const size_t key = 2 * size_t(rings.ringSize(i)) + (rings.boundary(i) ? 1 : 0);
      if (key >= startOf.size()) startOf.resize(key + 1, -1);
      if (startOf[key] < 0) {
        startOf[key] = int32_t(w.maskAlpha_.size());
        ringMasks(size_t(rings.ringSize(i)), rings.boundary(i), alpha, beta);
        w.maskAlpha_.insert(w.maskAlpha_.end(), alpha.begin(), alpha.end());
        w.maskBeta_.insert(w.maskBeta_.end(), beta.begin(), beta.end());
      }
      w.maskStart_[size_t(d)] = startOf[key];
    }
  }
  constexpr int64_t kGrain = 2048;
  struct Chunk {
    std::vector<int32_t> counts, vertex;
    std::vector<double> weight;
    int64_t fallback = 0, boundary = 0, fallbackFrames = 0;
  };
  std::vector<Chunk> chunks(size_t((D + kGrain - 1) / kGrain));
  resizeLarge(w.frameTiny_, size_t(D));
  WorkPool::shared().parallelFor(D, kGrain, [&](int64_t d0, int64_t d1) {
    Chunk& out = chunks[size_t(d0 / kGrain)];
    std::vector<int32_t> ring, across;
    std::vector<uint8_t> hinge;
    StencilResult s;
    for (int64_t d = d0; d < d1; ++d) {
      const size_t i = size_t(source[size_t(d)]);
      const Collapse c = hierarchy.collapses()[i];
      const int32_t r0 = rings.offsets[i], n = rings.ringSize(i);
      const bool boundary = rings.boundary(i);
      ring.assign(rings.ring.begin() + r0, rings.ring.begin() + r0 + n);
      across.assign(rings.across.begin() + r0, rings.across.begin() + r0 + n);
      hinge.assign(rings.hinge.begin() + r0, rings.hinge.begin() + r0 + n);
      if (!boundary) {
        // A closed ring starts at the vertex v collapsed onto.
        const auto at = std::find(ring.begin(), ring.end(), c.target) - ring.begin();
        std::rotate(ring.begin(), ring.begin() + at, ring.end());
        std::rotate(across.begin(), across.begin() + at, across.end());
        std::rotate(hinge.begin(), hinge.begin() + at, hinge.end());
      }
      RingView view;
      view.v = c.vertex;
      view.ring = ring.data();
      view.across = across.data();
      view.hinge = hinge.data();
      view.n = n;
      view.boundary = boundary;
      view.ends = rings.boundaryEnds[i];
      buildPredictionStencil(view, pos, options, s);
      out.counts.push_back(int32_t(s.weights.size()));
      for (const auto& [x, wt] : s.weights) out.vertex.push_back(x), out.weight.push_back(wt);
      out.fallback += s.fallback;
      out.boundary += boundary;
      double a = 0;
      for (int32_t t = r0; t < r0 + n && rings.triangleCode[size_t(t)] >= 0; ++t)
        a += triArea(rings.triangle(i, c.vertex, rings.triangleCode[size_t(t)]).data());
      w.detailVertex_[size_t(d)] = c.vertex;
      w.scale_[size_t(d)] = scaleOf(c.vertex, a);
      w.invScale_[size_t(d)] = 1.0 / w.scale_[size_t(d)];
      const size_t at = size_t(w.ringOffsets_[size_t(d)]);
      std::copy(ring.begin(), ring.end(), w.ringVertex_.begin() + std::ptrdiff_t(at));
      // Its degeneracy threshold, and whether its frame already degenerates
      // on M_par (reported, not an error).
      double e[3][3];
      w.frameTiny_[size_t(d)] = frameThreshold(ring.data(), n, pos);
      const size_t m0 = size_t(w.maskStart_[size_t(d)]);
      out.fallbackFrames += !localFrame(ring.data(), w.maskAlpha_.data() + m0, w.maskBeta_.data() + m0, n, pos,
                                        w.frameTiny_[size_t(d)], e);
    }
  });
  size_t total = 0;
  for (const Chunk& c : chunks) total += c.vertex.size();
  reserveLarge(w.stencilVertex_, total);
  reserveLarge(w.stencilWeight_, total);
  reserveLarge(w.stencilOffsets_, size_t(D) + 1);
  for (const Chunk& c : chunks) {
    for (int32_t k : c.counts) w.stencilOffsets_.push_back(w.stencilOffsets_.back() + k);
    w.stencilVertex_.insert(w.stencilVertex_.end(), c.vertex.begin(), c.vertex.end());
    w.stencilWeight_.insert(w.stencilWeight_.end(), c.weight.begin(), c.weight.end());
    w.stats_.fallbackStencils += c.fallback;
    w.stats_.fallbackFrames += c.fallbackFrames;
    w.stats_.boundaryDetails += c.boundary;
  }
  return w;
}

double WaveletTransform::predictScalar(int32_t i, const double* g) const {
  double s = 0;
  for (int32_t k = stencilOffsets_[size_t(i)]; k < stencilOffsets_[size_t(i) + 1]; ++k)
    s += stencilWeight_[size_t(k)] * g[stencilVertex_[size_t(k)]];
  return s;
}

void WaveletTransform::analyze(const double* X, double* base, double* details) const {
  const int32_t nb = numBase();
  for (int32_t i = 0; i < nb; ++i)
    for (int d = 0; d < 3; ++d) base[3 * i + d] = X[3 * size_t(baseVertex_[size_t(i)]) + d];
  // No update step: every detail depends on original positions only, so all
  // levels are analysed at once, on the WorkPool (the encoder codes a
  // frame's geometry beside its arrays, on the pool's threads).
  analyzeDetailsOnPool(X, details);
}

void WaveletTransform::analyzeDetailsOnPool(const double* X, double* details) const {
  WorkPool::shared().parallelFor(numDetails(), kParallelGrain, [&](int64_t i0, int64_t i1) {
    for (int64_t i = i0; i < i1; ++i) analyzeOne(int32_t(i), X, details);
  });
}

// Coefficient i's prediction p from its stencil and its local frame e, both
// from the coarser vertices of X: what analysis and synthesis share.
inline void WaveletTransform::predictionAndFrame(int32_t i, const double* X, double p[3], double e[3][3]) const {
  p[0] = p[1] = p[2] = 0;
  for (int32_t k = stencilOffsets_[size_t(i)]; k < stencilOffsets_[size_t(i) + 1]; ++k) {
    const double* x = X + 3 * size_t(stencilVertex_[size_t(k)]);
    const double wk = stencilWeight_[size_t(k)];
    p[0] += wk * x[0], p[1] += wk * x[1], p[2] += wk * x[2];
  }
  const int32_t r0 = ringOffsets_[size_t(i)];
  const size_t m0 = size_t(maskStart_[size_t(i)]);
  localFrame(&ringVertex_[size_t(r0)], maskAlpha_.data() + m0, maskBeta_.data() + m0,
             ringOffsets_[size_t(i) + 1] - r0, X, frameTiny_[size_t(i)], e);
}

inline void WaveletTransform::analyzeOne(int32_t i, const double* X, double* details) const {
  double p[3], e[3][3];
  predictionAndFrame(i, X, p, e);
  const double* xv = X + 3 * size_t(detailVertex_[size_t(i)]);
  const double r[3] = {xv[0] - p[0], xv[1] - p[1], xv[2] - p[2]};
  const double s = scale_[size_t(i)];
  for (int a = 0; a < 3; ++a) details[3 * size_t(i) + a] = s * (e[a][0] * r[0] + e[a][1] * r[1] + e[a][2] * r[2]);
}

inline void WaveletTransform::synthesizeOne(int32_t i, const double* details, double* X) const {
  double p[3], e[3][3];
  predictionAndFrame(i, X, p, e);
  const double inv = invScale_[size_t(i)];
  const double* d = details + 3 * size_t(i);
  double* xv = X + 3 * size_t(detailVertex_[size_t(i)]);
  for (int c = 0; c < 3; ++c) xv[c] = p[c] + inv * (e[0][c] * d[0] + e[1][c] * d[1] + e[2][c] * d[2]);
}

void WaveletTransform::synthesize(const double* base, const double* details, double* X) const {
  const int32_t nb = numBase(), L = numLevels();
  for (int32_t i = 0; i < nb; ++i)
    for (int d = 0; d < 3; ++d) X[3 * size_t(baseVertex_[size_t(i)]) + d] = base[3 * i + d];
  // Levels grow from coarse to fine, and a level reads the coarser ones:
  // one parallel loop per level, each thread on about the same region at
  // every level (Split::ByThread).  The small coarse levels run on this
  // thread (handing them out costs more than they do); WorkPool.h says
  // why this is not an OpenMP region.
  WorkPool& pool = WorkPool::shared();
  for (int32_t l = 0; l < L; ++l) {
    const int32_t b = levelOffsets_[size_t(l)], e = levelOffsets_[size_t(l) + 1];
    if (e - b < kMinParallelLevel) {
      for (int32_t i = b; i < e; ++i) synthesizeOne(i, details, X);
      continue;
    }
    pool.parallelFor(
        e - b, kParallelGrain,
        [&](int64_t s, int64_t t) {
          for (int64_t i = b + s; i < b + t; ++i) synthesizeOne(int32_t(i), details, X);
        },
        WorkPool::Split::ByThread);
  }
}

void WaveletTransform::synthesizeSequential(const double* base, const double* details, double* X) const {
  for (int32_t i = 0; i < numBase(); ++i)
    for (int d = 0; d < 3; ++d) X[3 * size_t(baseVertex_[size_t(i)]) + d] = base[3 * i + d];
  for (int32_t i = 0; i < numDetails(); ++i) synthesizeOne(i, details, X);
}

} // namespace awc
