#include "transform/ParametricGeometry.h"
#include "container/FormatConstants.h"

#include "awc/Error.h"
#include "memory/HugePages.h"
#include "mesh/LevelRings.h"
#include "entropy/RangeCoder.h"

#include <algorithm>
#include <cmath>

namespace awc {
namespace {

// Coding order and, per vertex, the triples (a, b, f) of its parallelogram
// predictions a + b - f and its ring (for the fallback mean).
struct PredictionPlan {
  std::vector<int32_t> order;
  std::vector<int32_t> tripleOffsets{0}, triples;  // 3 per triple
  std::vector<int32_t> ringOffsets{0}, rings;
};

// Coarse to fine: the base vertices, then batch B-1 down to batch 0.
PredictionPlan plan(const ProgressiveHierarchy& h, const LevelRings& rings) {
  PredictionPlan p;
  const size_t V = size_t(h.numVertices());
  reserveLarge(p.order, V);
  reserveLarge(p.tripleOffsets, V + 1);
  reserveLarge(p.ringOffsets, V + 1);
  p.order = h.baseVertices();
  p.tripleOffsets.assign(p.order.size() + 1, 0);
  p.ringOffsets.assign(p.order.size() + 1, 0);
  reserveLarge(p.triples, 3 * rings.ring.size());
  reserveLarge(p.rings, rings.ring.size());
  for (int32_t b = h.numBatches() - 1; b >= 0; --b) {
    for (int32_t i = h.batchOffsets()[size_t(b)]; i < h.batchOffsets()[size_t(b) + 1]; ++i) {
      p.order.push_back(h.collapses()[size_t(i)].vertex);
      const int32_t r0 = rings.offsets[size_t(i)], n = rings.ringSize(size_t(i));
      const int32_t* r = rings.ring.data() + r0;
      for (int32_t k = 0; k < n; ++k)
        if (rings.across[size_t(r0 + k)] >= 0)
          p.triples.insert(p.triples.end(), {r[k], r[(k + 1) % n], rings.across[size_t(r0 + k)]});
      p.tripleOffsets.push_back(int32_t(p.triples.size()));
      p.rings.insert(p.rings.end(), r, r + n);
      p.ringOffsets.push_back(int32_t(p.rings.size()));
    }
  }
  return p;
}

// Prediction of coordinate k of order[i]; prevBase: previous base vertex or -1.
int64_t predict(const PredictionPlan& p, size_t i, int k, const std::vector<int64_t>& q, int32_t prevBase) {
  const int32_t t0 = p.tripleOffsets[i], t1 = p.tripleOffsets[i + 1];
  if (t1 > t0) {
    double s = 0;
    for (int32_t t = t0; t < t1; t += 3)
      s += double(q[3 * size_t(p.triples[size_t(t)]) + size_t(k)] + q[3 * size_t(p.triples[size_t(t) + 1]) + size_t(k)] -
                  q[3 * size_t(p.triples[size_t(t) + 2]) + size_t(k)]);
    return int64_t(std::llround(s / double((t1 - t0) / 3)));
  }
  const int32_t r0 = p.ringOffsets[i], r1 = p.ringOffsets[i + 1];
  if (r1 > r0) {
    double s = 0;
    for (int32_t r = r0; r < r1; ++r) s += double(q[3 * size_t(p.rings[size_t(r)]) + size_t(k)]);
    return int64_t(std::llround(s / double(r1 - r0)));
  }
  return prevBase >= 0 ? q[3 * size_t(prevBase) + size_t(k)] : 0;
}

int bitLength(uint64_t x) { return x ? 64 - __builtin_clzll(x) : 0; }

} // namespace

ParametricQuantizer ParametricQuantizer::fit(const double* pts, int64_t V, int32_t bits) {
  if (bits < 8 || bits > 30) throw Error("parametric frame: ParametricBits must be 8..30, got " + std::to_string(bits));
  ParametricQuantizer q;
  q.bits = bits;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], pts[3 * v + k]);
      hi[k] = std::max(hi[k], pts[3 * v + k]);
    }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  for (int k = 0; k < 3; ++k) q.origin[k] = lo[k];
  q.step = extent > 0 ? extent / double((int64_t(1) << bits) - 1) : 1.0;
  return q;
}

int32_t automaticParametricBits(const TriangleMesh& mesh, double largestStep) {
  const std::vector<double>& P = mesh.positions();
  const std::vector<int32_t>& T = mesh.triangles();
  std::vector<double> lengths;
  lengths.reserve(T.size());
  for (size_t t = 0; t + 2 < T.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = T[t + size_t(k)], b = T[t + size_t((k + 1) % 3)];
      if (a > b) continue;  // each interior edge once (its other side has a < b)
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += (P[3 * size_t(a) + c] - P[3 * size_t(b) + c]) * (P[3 * size_t(a) + c] - P[3 * size_t(b) + c]);
      if (d2 > 0) lengths.push_back(std::sqrt(d2));
    }
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < P.size() / 3; ++v)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], P[3 * v + k]), hi[k] = std::max(hi[k], P[3 * v + k]);
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (lengths.empty() || !(extent > 0)) return kMaxAutomaticParametricBits;
  auto quantile = [&](double f) {
    auto at = lengths.begin() + std::ptrdiff_t(f * double(lengths.size() - 1));
    std::nth_element(lengths.begin(), at, lengths.end());
    return *at;
  };
  const double median = quantile(0.5), p1 = quantile(0.01);
  double need = std::max(std::log2(extent / median) + 7, std::log2(extent / p1) + 2);
  if (largestStep > 0) need = std::max(need, std::log2(extent / largestStep + 1));
  return int32_t(std::clamp(std::ceil(need), double(kMinAutomaticParametricBits), double(kMaxAutomaticParametricBits)));
}

std::vector<int64_t> ParametricQuantizer::quantize(const double* pts, int64_t V) const {
  std::vector<int64_t> out(size_t(3 * V));
  const int64_t top = (int64_t(1) << bits) - 1;
  for (int64_t i = 0; i < 3 * V; ++i)
    out[size_t(i)] = std::clamp<int64_t>(std::llround((pts[i] - origin[i % 3]) / step), 0, top);
  return out;
}

std::vector<double> ParametricQuantizer::dequantize(const std::vector<int64_t>& q) const {
  std::vector<double> out(q.size());
  for (size_t i = 0; i < q.size(); ++i) out[i] = origin[i % 3] + double(q[i]) * step;
  return out;
}

std::vector<uint8_t> encodeParametricGeometry(const std::vector<int64_t>& q, const ProgressiveHierarchy& h,
                                              const LevelRings& rings, int32_t bits) {
  const PredictionPlan p = plan(h, rings);
  RangeEncoder enc;
  std::vector<AdaptiveModel> models(3, AdaptiveModel(bits + 2, format::kModelIncrement, format::kModelLimit));
  int32_t prevBase = -1;
  const size_t nb = h.baseVertices().size();
  for (size_t i = 0; i < p.order.size(); ++i) {
    const int32_t v = p.order[i];
    for (int k = 0; k < 3; ++k) {
      const int64_t r = q[3 * size_t(v) + size_t(k)] - predict(p, i, k, q, prevBase);
      const uint64_t a = uint64_t(r < 0 ? -r : r);
      const int len = bitLength(a);
      enc.encode(models[size_t(k)], len);
      for (int done = len - 1; done > 0;) {
        const int chunk = std::min(done, 24);
        enc.encodeBypass(uint32_t((a >> (done - chunk)) & ((1u << chunk) - 1)), chunk);
        done -= chunk;
      }
      if (a) enc.encodeBypass(r < 0, 1);
    }
    if (i < nb) prevBase = v;
  }
  enc.finish();
  return enc.bytes();
}

std::vector<int64_t> decodeParametricGeometry(const uint8_t* data, size_t size, const ProgressiveHierarchy& h,
                                              const LevelRings& rings, int32_t bits) {
  const PredictionPlan p = plan(h, rings);
  std::vector<int64_t> q;
  assignLarge(q, 3 * size_t(h.numVertices()), int64_t(0));
  RangeDecoder dec(data, size);
  std::vector<AdaptiveModel> models(3, AdaptiveModel(bits + 2, format::kModelIncrement, format::kModelLimit));
  const int64_t top = (int64_t(1) << bits) - 1;
  int32_t prevBase = -1;
  const size_t nb = h.baseVertices().size();
  for (size_t i = 0; i < p.order.size(); ++i) {
    const int32_t v = p.order[i];
    for (int k = 0; k < 3; ++k) {
      int len = 0;
      uint32_t sign = 0;
      if (!dec.decode(models[size_t(k)], len)) throw Error("parametric frame: truncated geometry");
      uint64_t a = len ? 1 : 0;
      for (int done = len - 1; done > 0;) {
        const int chunk = std::min(done, 24);
        uint32_t bitsRead = 0;
        if (!dec.decodeBypass(chunk, bitsRead)) throw Error("parametric frame: truncated geometry");
        a = (a << chunk) | bitsRead;
        done -= chunk;
      }
      if (a && !dec.decodeBypass(1, sign)) throw Error("parametric frame: truncated geometry");
      const int64_t value = predict(p, i, k, q, prevBase) + (sign ? -int64_t(a) : int64_t(a));
      if (value < 0 || value > top)
        throw Error("parametric frame: corrupted geometry (vertex " + std::to_string(v) + " off the grid)");
      q[3 * size_t(v) + size_t(k)] = value;
    }
    if (i < nb) prevBase = v;
  }
  return q;
}

} // namespace awc
