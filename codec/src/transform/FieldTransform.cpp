#include "transform/FieldTransform.h"

#include "awc/Error.h"

#include <algorithm>
#include <vector>

namespace awc {

FieldTransform::FieldTransform(const WaveletTransform* geometry, int components) : w_(geometry), k_(components) {
  if (k_ < 1) throw Error("field transform: an array needs at least one component");
  if (w_->numBase() + w_->numDetails() != w_->numVertices())
    throw Error("field transform: the hierarchy does not cover every vertex");
  for (double s : w_->baseScale()) invBaseScale_.push_back(1.0 / s);

  // The geometry's parent/sibling contexts; base values have no parent,
  // but a sibling as details do.
  const size_t k = size_t(k_), nb = size_t(w_->numBase());
  layout_.context.assign(numCoefficients(), 0);
  layout_.numContexts = 1;
  addParentContexts(*w_, nb * k, k, layout_);
  for (size_t i = 0; i < nb; ++i)
    for (size_t a = 1; a < k; ++a) layout_.sibling[k * i + a] = int32_t(k * i + a - 1);
}

void addParentContexts(const WaveletTransform& w, size_t first, size_t k, BitplaneLayout& l) {
  l.parent.assign(l.size(), -1);
  l.sibling.assign(l.size(), -1);
  const size_t nd = size_t(w.numDetails());
  std::vector<int32_t> detailOf(size_t(w.numVertices()), -1);
  for (size_t i = 0; i < nd; ++i) detailOf[size_t(w.detailVertex()[i])] = int32_t(i);
  for (size_t i = 0; i < nd; ++i) {
    const int32_t r0 = w.ringOffsets()[i];
    if (r0 == w.ringOffsets()[i + 1]) continue;
    const int32_t j = detailOf[size_t(w.ringVertices()[size_t(r0)])];
    if (j < 0 || size_t(j) >= i) continue;
    for (size_t a = 0; a < k; ++a) l.parent[first + k * i + a] = int32_t(first + k * size_t(j) + a);
  }
  for (size_t i = 0; i < nd; ++i)
    for (size_t a = 1; a < k; ++a) l.sibling[first + k * i + a] = int32_t(first + k * i + a - 1);
}

const FieldTransform* FieldTransformSet::forField(const WaveletTransform& geometry, const FieldInfo& f) {
  if (f.association != Association::Point || f.coding.mode == FieldMode::Lossless || !isFloatingPoint(f.type))
    return nullptr;
  auto& slot = byComponents_[f.components];
  if (!slot) slot.reset(new FieldTransform(&geometry, f.components));
  return slot.get();
}

double FieldTransform::temporalWeight(const double* x, const double* prev) const {
  const size_t k = size_t(k_);
  const auto& so = w_->stencilOffsets();
  const auto& sv = w_->stencilVertices();
  const auto& sw = w_->stencilWeights();
  const auto& dv = w_->detailVertex();
  // Sums per fixed run of details, added in order: the same bits on any
  // thread count (a serial pass was a tenth of a million-vertex array's
  // encode).  On the WorkPool, not OpenMP: the encoder codes a frame's
  // arrays side by side, and inside a pool worker this runs on that
  // thread instead of starting a second team on the same cores.
  constexpr int32_t kRun = 4096;
  const int32_t nd = w_->numDetails(), runs = (nd + kRun - 1) / kRun;
  std::vector<double> xys(size_t(runs), 0.0), yys(size_t(runs), 0.0);
  WorkPool::shared().parallelFor(runs, 1, [&](int64_t r0, int64_t r1) {
    for (int32_t r = int32_t(r0); r < int32_t(r1); ++r) {
      double xy = 0, yy = 0;
      for (int32_t i = r * kRun; i < std::min(nd, (r + 1) * kRun); ++i)
        for (size_t a = 0; a < k; ++a) {
          double dx = x[k * size_t(dv[size_t(i)]) + a], dy = prev[k * size_t(dv[size_t(i)]) + a];
          for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) {
            const size_t at = k * size_t(sv[size_t(s)]) + a;
            dx -= sw[size_t(s)] * x[at];
            dy -= sw[size_t(s)] * prev[at];
          }
          xy += dx * dy;
          yy += dy * dy;
        }
      xys[size_t(r)] = xy, yys[size_t(r)] = yy;
    }
  });
  double xy = 0, yy = 0;
  for (int32_t r = 0; r < runs; ++r) xy += xys[size_t(r)], yy += yys[size_t(r)];
  return yy > 0 ? std::min(1.0, std::max(0.0, xy / yy)) : 0.0;
}

void FieldTransform::analyze(const double* f, double* c) const {
  const size_t k = size_t(k_);
  const int32_t nb = w_->numBase(), nd = w_->numDetails();
  const auto& bv = w_->baseVertex();
  const auto& so = w_->stencilOffsets();
  const auto& sv = w_->stencilVertices();
  const auto& sw = w_->stencilWeights();
  const auto& dv = w_->detailVertex();
  const auto& scale = w_->detailScale();
  const auto& baseScale = w_->baseScale();
  for (int32_t i = 0; i < nb; ++i)
    for (size_t a = 0; a < k; ++a) c[k * size_t(i) + a] = baseScale[size_t(i)] * f[k * size_t(bv[size_t(i)]) + a];
  double* det = c + k * size_t(nb);
  // No update step: each detail depends on the original values only (on
  // the WorkPool, as temporalWeight).
  auto one = [&](int32_t i) {
    double p[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    double* out = det + k * size_t(i);
    const double* own = f + k * size_t(dv[size_t(i)]);
    if (k <= 9) {
      for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) {
        const double* x = f + k * size_t(sv[size_t(s)]);
        const double wt = sw[size_t(s)];
        for (size_t a = 0; a < k; ++a) p[a] += wt * x[a];
      }
      for (size_t a = 0; a < k; ++a) out[a] = scale[size_t(i)] * (own[a] - p[a]);
    } else {
      for (size_t a = 0; a < k; ++a) {
        double q = 0;
        for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) q += sw[size_t(s)] * f[k * size_t(sv[size_t(s)]) + a];
        out[a] = scale[size_t(i)] * (own[a] - q);
      }
    }
  };
  if (nd < WaveletTransform::kMinParallelLevel) {
    for (int32_t i = 0; i < nd; ++i) one(i);
    return;
  }
  WorkPool::shared().parallelFor(nd, WaveletTransform::kParallelGrain, [&](int64_t i0, int64_t i1) {
    for (int64_t i = i0; i < i1; ++i) one(int32_t(i));
  });
}

inline void FieldTransform::synthesizeOne(int32_t i, const double* det, double* f) const {
  const size_t k = size_t(k_);
  const auto& so = w_->stencilOffsets();
  const auto& sv = w_->stencilVertices();
  const auto& sw = w_->stencilWeights();
  double* own = f + k * size_t(w_->detailVertex()[size_t(i)]);
  const double* d = det + k * size_t(i);
  const double inv = w_->inverseDetailScale()[size_t(i)];
  if (k == 1) {
    double p = 0;
    for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) p += sw[size_t(s)] * f[sv[size_t(s)]];
    own[0] = p + inv * d[0];
    return;
  }
  if (k == 3) {
    double p0 = 0, p1 = 0, p2 = 0;
    for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) {
      const double* x = f + 3 * size_t(sv[size_t(s)]);
      const double wt = sw[size_t(s)];
      p0 += wt * x[0], p1 += wt * x[1], p2 += wt * x[2];
    }
    own[0] = p0 + inv * d[0], own[1] = p1 + inv * d[1], own[2] = p2 + inv * d[2];
    return;
  }
  for (size_t a = 0; a < k; ++a) {
    double p = 0;
    for (int32_t s = so[size_t(i)]; s < so[size_t(i) + 1]; ++s) p += sw[size_t(s)] * f[k * size_t(sv[size_t(s)]) + a];
    own[a] = p + inv * d[a];
  }
}

void FieldTransform::synthesize(const double* c, double* f) const {
  const size_t k = size_t(k_);
  const int32_t nb = w_->numBase(), L = w_->numLevels();
  const auto& bv = w_->baseVertex();
  const auto& lo = w_->levelOffsets();
  for (int32_t i = 0; i < nb; ++i)
    for (size_t a = 0; a < k; ++a) f[k * size_t(bv[size_t(i)]) + a] = invBaseScale_[size_t(i)] * c[k * size_t(i) + a];
  const double* det = c + k * size_t(nb);
  // As WaveletTransform::synthesize: one parallel loop per level, small
  // coarse levels on this thread.
  WorkPool& pool = WorkPool::shared();
  for (int32_t l = 0; l < L; ++l) {
    const int32_t b = lo[size_t(l)], e = lo[size_t(l) + 1];
    if (e - b < WaveletTransform::kMinParallelLevel) {
      for (int32_t i = b; i < e; ++i) synthesizeOne(i, det, f);
      continue;
    }
    pool.parallelFor(
        e - b, WaveletTransform::kParallelGrain,
        [&](int64_t s, int64_t t) {
          for (int64_t i = b + s; i < b + t; ++i) synthesizeOne(int32_t(i), det, f);
        },
        WorkPool::Split::ByThread);
  }
}

} // namespace awc
