// Construction of the transform's flat tables from M_par and the hierarchy,
// and the per-frame analysis / synthesis over them.
#include "transform/WaveletTransform.h"

#include "parallel/WorkPool.h"

#include "awc/Error.h"
#include "mesh/LevelMesh.h"
#include "transform/LocalFrame.h"
#include "transform/PredictionStencil.h"
#include "mesh/Vec3.h"

#include <algorithm>
#include <mutex>
#include <cmath>

namespace awc {

WaveletTransform WaveletTransform::build(const TriangleMesh& parametric, const ProgressiveHierarchy& hierarchy,
                                         const TransformOptions& options) {
  if (parametric.numVertices() != hierarchy.numVertices())
    throw Error("transform: hierarchy and parametric mesh differ in vertex count");
  WaveletTransform w;
  const int32_t V = parametric.numVertices();
  const double* pos = parametric.positions().data();
  w.numVertices_ = V;
  w.baseVertex_ = hierarchy.baseVertices();

  // Per batch, in removal order; reversed to coarse-to-fine at the end.
  struct Entry {
    int32_t vertex;
    double scale;
    std::vector<std::pair<int32_t, double>> stencil;
    std::vector<int32_t> ring;
    bool boundary;
    bool fallback;
  };
  const int32_t B = hierarchy.numBatches();
  std::vector<std::vector<Entry>> batches(static_cast<size_t>(B));
  std::vector<double> ringArea(static_cast<size_t>(V), 0.0);
  double finestMeanArea = 0;

  hierarchy.replay(parametric, [&](int32_t b, const LevelMesh& level) {
    auto triArea = [&](int32_t t) {
      const auto& tr = level.triangle(t);
      return 0.5 * norm(cross(load3(pos, tr[1]) - load3(pos, tr[0]), load3(pos, tr[2]) - load3(pos, tr[0])));
    };
    if (b == 0) {
      // One-ring areas of the finest level: the normalization's unit.
      double sum = 0;
      int64_t count = 0;
      for (int32_t v = 0; v < V; ++v) {
        if (level.trianglesOf(v).empty()) continue;
        double a = 0;
        for (int32_t t : level.trianglesOf(v)) a += triArea(t);
        ringArea[size_t(v)] = a;
        sum += a;
        ++count;
      }
      finestMeanArea = count ? sum / double(count) : 1.0;
      if (!(finestMeanArea > 0)) finestMeanArea = 1.0;
    }
    // sqrt(area at the level / unit); never below 1 (a vertex moves at least itself).
    auto scaleOf = [&](int32_t v, double a) {
      using N = TransformOptions::Normalization;
      if (options.normalization == N::None || !(a > 0)) return 1.0;
      const double unit = options.normalization == N::GlobalArea ? finestMeanArea : ringArea[size_t(v)];
      const double s = unit > 0 ? std::sqrt(a / unit) : 1.0;
      return options.normalization == N::GlobalArea ? s : std::max(1.0, s);
    };
    if (b == hierarchy.numBatches()) {
      w.baseScale_.assign(w.baseVertex_.size(), 1.0);
      for (size_t k = 0; k < w.baseVertex_.size(); ++k) {
        double a = 0;
        for (int32_t t : level.trianglesOf(w.baseVertex_[k])) a += triArea(t);
        w.baseScale_[k] = scaleOf(w.baseVertex_[k], a);
      }
      return;
    }
    const int32_t begin = hierarchy.batchOffsets()[size_t(b)], end = hierarchy.batchOffsets()[size_t(b) + 1];
    auto& out = batches[size_t(b)];
    out.resize(size_t(end - begin));
    // The lowest such vertex, so that the message is the same on any thread count.
    int32_t notManifold = -1;
    std::mutex notManifoldMu;
    WorkPool::shared().parallelFor(end - begin, 64, [&](int64_t s0, int64_t s1) {
      for (int32_t i = begin + int32_t(s0); i < begin + int32_t(s1); ++i) {
        const Collapse c = hierarchy.collapses()[size_t(i)];
        Entry& e = out[size_t(i - begin)];
        e.vertex = c.vertex;
        if (!level.orderedRing(c.vertex, e.ring, e.boundary)) {
          std::lock_guard<std::mutex> g(notManifoldMu);
          if (notManifold < 0 || c.vertex < notManifold) notManifold = c.vertex;
          continue;
        }
        if (!e.boundary)
          std::rotate(e.ring.begin(), std::find(e.ring.begin(), e.ring.end(), c.target), e.ring.end());
        StencilResult s;
        buildPredictionStencil(level, pos, c.vertex, e.ring, e.boundary, options, s);
        e.stencil = std::move(s.weights);
        e.fallback = s.fallback;
        double a = 0;
        for (int32_t t : level.trianglesOf(c.vertex)) a += triArea(t);
        e.scale = scaleOf(c.vertex, a);
      }
    });
    if (notManifold >= 0)
      throw Error("transform: vertex " + std::to_string(notManifold) + " is not manifold at its level");
  });

  w.levelOffsets_.assign(1, 0);
  std::vector<double> alpha, beta;
  for (int32_t b = B - 1; b >= 0; --b) {
    for (const Entry& e : batches[size_t(b)]) {
      w.detailVertex_.push_back(e.vertex);
      w.stats_.fallbackStencils += e.fallback;
      w.scale_.push_back(e.scale);
      w.invScale_.push_back(1.0 / e.scale);
      for (const auto& [x, wt] : e.stencil) {
        w.stencilVertex_.push_back(x);
        w.stencilWeight_.push_back(wt);
      }
      w.stencilOffsets_.push_back(int32_t(w.stencilVertex_.size()));
      ringMasks(e.ring.size(), e.boundary, alpha, beta);
      w.ringVertex_.insert(w.ringVertex_.end(), e.ring.begin(), e.ring.end());
      w.ringAlpha_.insert(w.ringAlpha_.end(), alpha.begin(), alpha.end());
      w.ringBeta_.insert(w.ringBeta_.end(), beta.begin(), beta.end());
      w.ringOffsets_.push_back(int32_t(w.ringVertex_.size()));
      w.stats_.boundaryDetails += e.boundary;
    }
    w.levelOffsets_.push_back(int32_t(w.detailVertex_.size()));
  }
  // Degeneracy thresholds, and frames that already degenerate on M_par
  // (reported, not an error).
  w.frameTiny_.resize(size_t(w.numDetails()));
  for (int32_t i = 0; i < w.numDetails(); ++i) {
    double e[3][3];
    const int32_t r0 = w.ringOffsets_[size_t(i)], rn = w.ringOffsets_[size_t(i) + 1] - r0;
    w.frameTiny_[size_t(i)] = frameThreshold(&w.ringVertex_[size_t(r0)], rn, pos);
    if (!localFrame(&w.ringVertex_[size_t(r0)], &w.ringAlpha_[size_t(r0)], &w.ringBeta_[size_t(r0)], rn, pos,
                    w.frameTiny_[size_t(i)], e))
      ++w.stats_.fallbackFrames;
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
  const int32_t nb = numBase(), nd = numDetails();
  for (int32_t i = 0; i < nb; ++i)
    for (int d = 0; d < 3; ++d) base[3 * i + d] = X[3 * size_t(baseVertex_[size_t(i)]) + d];
  // No update step: every detail depends on original positions only, so all
  // levels are analysed at once.
#pragma omp parallel for schedule(static)
  for (int32_t i = 0; i < nd; ++i) {
    double p[3] = {0, 0, 0};
    for (int32_t k = stencilOffsets_[size_t(i)]; k < stencilOffsets_[size_t(i) + 1]; ++k) {
      const double* x = X + 3 * size_t(stencilVertex_[size_t(k)]);
      const double wk = stencilWeight_[size_t(k)];
      p[0] += wk * x[0], p[1] += wk * x[1], p[2] += wk * x[2];
    }
    const double* xv = X + 3 * size_t(detailVertex_[size_t(i)]);
    const double r[3] = {xv[0] - p[0], xv[1] - p[1], xv[2] - p[2]};
    double e[3][3];
    const int32_t r0 = ringOffsets_[size_t(i)];
    localFrame(&ringVertex_[size_t(r0)], &ringAlpha_[size_t(r0)], &ringBeta_[size_t(r0)],
               ringOffsets_[size_t(i) + 1] - r0, X, frameTiny_[size_t(i)], e);
    const double s = scale_[size_t(i)];
    for (int a = 0; a < 3; ++a) details[3 * size_t(i) + a] = s * (e[a][0] * r[0] + e[a][1] * r[1] + e[a][2] * r[2]);
  }
}

inline void WaveletTransform::synthesizeOne(int32_t i, const double* details, double* X) const {
  double p[3] = {0, 0, 0};
  for (int32_t k = stencilOffsets_[size_t(i)]; k < stencilOffsets_[size_t(i) + 1]; ++k) {
    const double* x = X + 3 * size_t(stencilVertex_[size_t(k)]);
    const double wk = stencilWeight_[size_t(k)];
    p[0] += wk * x[0], p[1] += wk * x[1], p[2] += wk * x[2];
  }
  double e[3][3];
  const int32_t r0 = ringOffsets_[size_t(i)];
  localFrame(&ringVertex_[size_t(r0)], &ringAlpha_[size_t(r0)], &ringBeta_[size_t(r0)],
             ringOffsets_[size_t(i) + 1] - r0, X, frameTiny_[size_t(i)], e);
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
  // one parallel loop per level.  The small coarse levels run on this
  // thread (handing them out costs more than they do); WorkPool.h says
  // why this is not an OpenMP region.
  WorkPool& pool = WorkPool::shared();
  for (int32_t l = 0; l < L; ++l) {
    const int32_t b = levelOffsets_[size_t(l)], e = levelOffsets_[size_t(l) + 1];
    if (e - b < kMinParallelLevel) {
      for (int32_t i = b; i < e; ++i) synthesizeOne(i, details, X);
      continue;
    }
    pool.parallelFor(e - b, kParallelGrain, [&](int64_t s, int64_t t) {
      for (int64_t i = b + s; i < b + t; ++i) synthesizeOne(int32_t(i), details, X);
    });
  }
}

void WaveletTransform::synthesizeSequential(const double* base, const double* details, double* X) const {
  for (int32_t i = 0; i < numBase(); ++i)
    for (int d = 0; d < 3; ++d) X[3 * size_t(baseVertex_[size_t(i)]) + d] = base[3 * i + d];
  for (int32_t i = 0; i < numDetails(); ++i) synthesizeOne(i, details, X);
}

} // namespace awc
