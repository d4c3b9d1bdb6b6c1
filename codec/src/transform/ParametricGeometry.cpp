#include "transform/ParametricGeometry.h"
#include "container/FormatConstants.h"

#include "awc/Error.h"
#include "mesh/LevelMesh.h"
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

PredictionPlan plan(const TriangleMesh& mesh, const ProgressiveHierarchy& h) {
  PredictionPlan p;
  const int32_t B = h.numBatches();
  const size_t nb = static_cast<size_t>(B);
  std::vector<std::vector<int32_t>> tri(nb), ring(nb), triOff(nb), ringOff(nb);
  std::vector<int32_t> r;
  h.replay(mesh, [&](int32_t b, const LevelMesh& level) {
    if (b == B) return;
    for (int32_t i = h.batchOffsets()[size_t(b)]; i < h.batchOffsets()[size_t(b) + 1]; ++i) {
      const int32_t v = h.collapses()[size_t(i)].vertex;
      bool boundary = false;
      level.orderedRing(v, r, boundary);
      triOff[size_t(b)].push_back(int32_t(tri[size_t(b)].size()));
      ringOff[size_t(b)].push_back(int32_t(ring[size_t(b)].size()));
      ring[size_t(b)].insert(ring[size_t(b)].end(), r.begin(), r.end());
      for (size_t k = 0; k + (boundary ? 1 : 0) < r.size(); ++k) {
        const int32_t a = r[k], c = r[(k + 1) % r.size()];
        int32_t o[2];
        if (level.opposite(a, c, o) != 2) continue;
        const int32_t f = o[0] == v ? o[1] : o[0];
        tri[size_t(b)].insert(tri[size_t(b)].end(), {a, c, f});
      }
    }
  });
  p.order = h.baseVertices();
  for (size_t k = 0; k < p.order.size(); ++k) {
    p.tripleOffsets.push_back(0);
    p.ringOffsets.push_back(0);
  }
  for (int32_t b = B - 1; b >= 0; --b) {
    const int32_t begin = h.batchOffsets()[size_t(b)];
    const int32_t count = h.batchOffsets()[size_t(b) + 1] - begin;
    for (int32_t k = 0; k < count; ++k) {
      p.order.push_back(h.collapses()[size_t(begin + k)].vertex);
      const int32_t t0 = triOff[size_t(b)][size_t(k)];
      const int32_t t1 = k + 1 < count ? triOff[size_t(b)][size_t(k) + 1] : int32_t(tri[size_t(b)].size());
      p.triples.insert(p.triples.end(), tri[size_t(b)].begin() + t0, tri[size_t(b)].begin() + t1);
      p.tripleOffsets.push_back(int32_t(p.triples.size()));
      const int32_t r0 = ringOff[size_t(b)][size_t(k)];
      const int32_t r1 = k + 1 < count ? ringOff[size_t(b)][size_t(k) + 1] : int32_t(ring[size_t(b)].size());
      p.rings.insert(p.rings.end(), ring[size_t(b)].begin() + r0, ring[size_t(b)].begin() + r1);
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

int32_t automaticParametricBits(const TriangleMesh& mesh) {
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
  const double need = std::max(std::log2(extent / median) + 7, std::log2(extent / p1) + 2);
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

std::vector<uint8_t> encodeParametricGeometry(const std::vector<int64_t>& q, const TriangleMesh& mesh,
                                              const ProgressiveHierarchy& h, int32_t bits) {
  const PredictionPlan p = plan(mesh, h);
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

std::vector<int64_t> decodeParametricGeometry(const uint8_t* data, size_t size, const TriangleMesh& mesh,
                                              const ProgressiveHierarchy& h, int32_t bits) {
  const PredictionPlan p = plan(mesh, h);
  std::vector<int64_t> q(3 * size_t(mesh.numVertices()), 0);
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
