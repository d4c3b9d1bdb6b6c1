#include "transform/ParametricGeometry.h"
#include "container/FormatConstants.h"

#include "awc/Error.h"
#include "memory/HugePages.h"
#include "mesh/LevelRings.h"
#include "entropy/LengthCodedValue.h"
#include "entropy/RangeCoder.h"
#include "parallel/WorkPool.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace awc {
namespace {

// Coding order, and per position in it the collapse whose ring predicts
// it (LevelRings' arrays are read in place: the parallelogram across ring
// entry e is ring[e], the next ring vertex and across[e], where across[e]
// >= 0).
struct PredictionPlan {
  const LevelRings* rings = nullptr;
  std::vector<int32_t> order;
  std::vector<int32_t> collapse;  // per position: the collapse index, -1 for a base vertex
  std::vector<int32_t> targets;   // per collapse in coding order: the vertex it collapsed onto
  std::vector<size_t> batchStarts;  // where each batch starts in `order`, then order.size()
  int32_t ringBegin(size_t i) const { return collapse[i] < 0 ? 0 : rings->offsets[size_t(collapse[i])]; }
  int32_t ringEnd(size_t i) const { return collapse[i] < 0 ? 0 : rings->offsets[size_t(collapse[i]) + 1]; }
  int32_t ringVertex(int32_t e) const { return rings->ring[size_t(e)]; }
  int32_t across(int32_t e) const { return rings->across[size_t(e)]; }
};

// Coarse to fine: the base vertices, then batch B-1 down to batch 0.
PredictionPlan plan(const ProgressiveHierarchy& h, const LevelRings& rings) {
  PredictionPlan p;
  p.rings = &rings;
  const size_t V = size_t(h.numVertices());
  reserveLarge(p.order, V);
  reserveLarge(p.collapse, V);
  reserveLarge(p.targets, V);
  p.order = h.baseVertices();
  p.collapse.assign(p.order.size(), -1);
  for (int32_t b = h.numBatches() - 1; b >= 0; --b) {
    p.batchStarts.push_back(p.order.size());
    for (int32_t i = h.batchOffsets()[size_t(b)]; i < h.batchOffsets()[size_t(b) + 1]; ++i) {
      p.order.push_back(h.collapses()[size_t(i)].vertex);
      p.collapse.push_back(i);
      p.targets.push_back(h.collapses()[size_t(i)].target);
    }
  }
  p.batchStarts.push_back(p.order.size());
  return p;
}

// The mean over coordinate k of the parallelograms across the ring of
// order[i]; false where it has none.
bool parallelogramMean(const PredictionPlan& p, size_t i, int k, const std::vector<int64_t>& q, double& mean) {
  const int32_t r0 = p.ringBegin(i), r1 = p.ringEnd(i);
  double s = 0;
  int32_t count = 0;
  for (int32_t e = r0; e < r1; ++e) {
    const int32_t f = p.across(e);
    if (f < 0) continue;
    const int32_t a = p.ringVertex(e), b = p.ringVertex(e + 1 < r1 ? e + 1 : r0);
    s += double(q[3 * size_t(a) + size_t(k)] + q[3 * size_t(b) + size_t(k)] - q[3 * size_t(f) + size_t(k)]);
    ++count;
  }
  if (count == 0) return false;
  mean = s / double(count);
  return true;
}

// Prediction of coordinate k of order[i]; prevBase: previous base vertex or -1.
int64_t predict(const PredictionPlan& p, size_t i, int k, const std::vector<int64_t>& q, int32_t prevBase) {
  double para = 0;
  if (parallelogramMean(p, i, k, q, para)) return int64_t(std::llround(para));
  const int32_t r0 = p.ringBegin(i), r1 = p.ringEnd(i);
  if (r1 > r0) {
    double s = 0;
    for (int32_t e = r0; e < r1; ++e) s += double(q[3 * size_t(p.ringVertex(e)) + size_t(k)]);
    return int64_t(std::llround(s / double(r1 - r0)));
  }
  return prevBase >= 0 ? q[3 * size_t(prevBase) + size_t(k)] : 0;
}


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

namespace {

// A residual: its magnitude as a length-coded value, then its sign (a
// bypass bit, 1 = negative) where it is not 0.
void putResidual(RangeEncoder& enc, AdaptiveModel& model, int64_t r) {
  const uint64_t a = uint64_t(r < 0 ? -r : r);
  putValue(enc, model, a);
  if (a) enc.encodeBypass(r < 0, 1);
}

int64_t getResidual(RangeDecoder& dec, AdaptiveModel& model) {
  uint64_t a = 0;
  uint32_t sign = 0;
  if (!getValue(dec, model, a) || (a && !dec.decodeBypass(1, sign))) throw Error("parametric frame: truncated geometry");
  return sign ? -int64_t(a) : int64_t(a);
}

// Before format 14 (the only coder then): every coordinate against
// predict(), one bit-length model per axis.
std::vector<int64_t> decodeXyz(const uint8_t* data, size_t size, const ProgressiveHierarchy& h, const PredictionPlan& p,
                               int32_t bits) {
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
      const int64_t value = predict(p, i, k, q, prevBase) + getResidual(dec, models[size_t(k)]);
      if (value < 0 || value > top)
        throw Error("parametric frame: corrupted geometry (vertex " + std::to_string(v) + " off the grid)");
      q[3 * size_t(v) + size_t(k)] = value;
    }
    if (i < nb) prevBase = v;
  }
  return q;
}


// Format 14 (DESIGN.md, "Static part").  A vertex with a ring of three or
// more is predicted at P = m + alpha (s - m) + beta (u - m): m the ring's
// mean, s the mean of its parallelograms (m where it has none), u the
// vertex it collapsed onto, alpha and beta in sixteenths, fitted by the
// encoder and stored.  Its residual is coded in the ring's tangent plane:
// the two axes across the dominant axis d of the ring's normal first, then
// d against the plane through P, which a smooth surface's vertex is close
// to; the bit lengths' models take the ring's extent as context (a
// residual scales with the edges around it).  Base vertices and rings of
// two keep predict() with per-axis models.
struct Weights {
  int32_t alpha16 = 0, beta16 = 0;  // 0, 0: the ring's mean alone
};
constexpr int32_t kContexts = 32;

struct Local {
  double P[3], n[3];
  int d = -1;    // -1: no normal (the axes in order, against P)
  int ctx = 0;
};

// false: no ring of three (the vertex goes through predict()).
bool localPrediction(const PredictionPlan& p, size_t i, size_t nb, const std::vector<int64_t>& q, Weights w, Local& L) {
  const int32_t r0 = p.ringBegin(i), r1 = p.ringEnd(i), m = r1 - r0;
  if (i < nb || m < 3) return false;
  double mean[3] = {0, 0, 0}, para[3] = {0, 0, 0};
  int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
  for (int32_t e = r0; e < r1; ++e)
    for (int k = 0; k < 3; ++k) {
      const int64_t x = q[3 * size_t(p.ringVertex(e)) + size_t(k)];
      mean[k] += double(x), lo[k] = std::min(lo[k], x), hi[k] = std::max(hi[k], x);
    }
  for (double& x : mean) x /= double(m);
  // The parallelograms' mean, the three axes in one pass (each axis's sum
  // in parallelogramMean's order).
  int32_t count = 0;
  for (int32_t e = r0; e < r1; ++e) {
    const int32_t f = p.across(e);
    if (f < 0) continue;
    const int64_t* A = &q[3 * size_t(p.ringVertex(e))];
    const int64_t* B = &q[3 * size_t(p.ringVertex(e + 1 < r1 ? e + 1 : r0))];
    const int64_t* F = &q[3 * size_t(f)];
    for (int k = 0; k < 3; ++k) para[k] += double(A[k] + B[k] - F[k]);
    ++count;
  }
  for (int k = 0; k < 3; ++k) para[k] = count ? para[k] / double(count) : mean[k];
  const int64_t* u = &q[3 * size_t(p.targets[i - nb])];
  for (int k = 0; k < 3; ++k)
    L.P[k] = mean[k] + (double(w.alpha16) * (para[k] - mean[k]) + double(w.beta16) * (double(u[k]) - mean[k])) / 16.0;
  // Newell's normal of the ring about its mean.
  L.n[0] = L.n[1] = L.n[2] = 0;
  for (int32_t a = 0; a < m; ++a) {
    const int64_t* A = &q[3 * size_t(p.ringVertex(r0 + a))];
    const int64_t* B = &q[3 * size_t(p.ringVertex(r0 + (a + 1) % m))];
    const double ax = double(A[0]) - mean[0], ay = double(A[1]) - mean[1], az = double(A[2]) - mean[2];
    const double bx = double(B[0]) - mean[0], by = double(B[1]) - mean[1], bz = double(B[2]) - mean[2];
    L.n[0] += ay * bz - az * by, L.n[1] += az * bx - ax * bz, L.n[2] += ax * by - ay * bx;
  }
  L.d = 0;
  for (int k = 1; k < 3; ++k)
    if (std::fabs(L.n[k]) > std::fabs(L.n[L.d])) L.d = k;
  if (!(std::fabs(L.n[L.d]) > 0)) L.d = -1;
  const int64_t extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  L.ctx = std::min(bitLength(uint64_t(extent)), kContexts - 1);
  return true;
}

int64_t onGrid(double x, int64_t top) { return std::clamp<int64_t>(int64_t(std::llround(std::clamp(x, -1.0, double(top) + 1))), 0, top); }

// The axis order of a vertex and the prediction of axis j of it given the
// values `x` of the axes before it in that order.
int axisAt(const Local& L, int j) { return L.d < 0 ? j : (L.d + 1 + j) % 3; }
int64_t predictAxis(const Local& L, int j, const int64_t* x, int64_t top) {
  if (L.d < 0 || j < 2) return onGrid(L.P[axisAt(L, j)], top);
  const int a1 = (L.d + 1) % 3, a2 = (L.d + 2) % 3;
  return onGrid(L.P[L.d] - (L.n[a1] * (double(x[a1]) - L.P[a1]) + L.n[a2] * (double(x[a2]) - L.P[a2])) / L.n[L.d], top);
}

// Least squares over every ring-predicted coordinate, then sixteenths.
Weights fitWeights(const PredictionPlan& p, size_t nb, const std::vector<int64_t>& q) {
  const Weights zero{0, 0}, para{16, 0}, target{0, 16};
  double aa = 0, ab = 0, bb = 0, ay = 0, by = 0;
  Local L0, La, Lb;
  for (size_t i = nb; i < p.order.size(); ++i) {
    if (!localPrediction(p, i, nb, q, zero, L0)) continue;
    localPrediction(p, i, nb, q, para, La);
    localPrediction(p, i, nb, q, target, Lb);
    for (int k = 0; k < 3; ++k) {
      const double A = La.P[k] - L0.P[k], B = Lb.P[k] - L0.P[k], y = double(q[3 * size_t(p.order[i]) + size_t(k)]) - L0.P[k];
      aa += A * A, ab += A * B, bb += B * B, ay += A * y, by += B * y;
    }
  }
  const double det = aa * bb - ab * ab;
  // In sixteenths within the stored range (clamped before rounding: a
  // near-singular fit can ask for any value).
  auto sixteenths = [](double x, double lo, double hi) {
    return std::isfinite(x) ? int32_t(std::lround(std::clamp(16 * x, lo, hi))) : 0;
  };
  Weights w{0, 0};
  if (det > 1e-9 * std::max(1.0, aa * bb)) {
    w.alpha16 = sixteenths((ay * bb - by * ab) / det, -16, 32);
    w.beta16 = sixteenths((aa * by - ab * ay) / det, -16, 16);
  } else if (aa > 0) {
    w.alpha16 = sixteenths(ay / aa, -16, 32);
  }
  return w;
}

struct Models {
  std::vector<AdaptiveModel> axis, tangent, normal;
  explicit Models(int32_t bits)
      : axis(3, AdaptiveModel(bits + 2, format::kModelIncrement, format::kModelLimit)),
        tangent(kContexts, AdaptiveModel(bits + 1, format::kModelIncrement, format::kModelLimit)),
        normal(kContexts, AdaptiveModel(bits + 1, format::kModelIncrement, format::kModelLimit)) {}
  AdaptiveModel& forAxis(const Local& L, int j) { return L.d >= 0 && j == 2 ? normal[size_t(L.ctx)] : tangent[size_t(L.ctx)]; }
};


} // namespace

namespace {
std::vector<uint8_t> encodeWith(const PredictionPlan& p, size_t nb, const std::vector<int64_t>& q, Weights w, int32_t bits) {
  RangeEncoder enc;
  Models models(bits);
  const int64_t top = (int64_t(1) << bits) - 1;
  int32_t prevBase = -1;
  Local L;
  for (size_t i = 0; i < p.order.size(); ++i) {
    const int64_t* x = &q[3 * size_t(p.order[i])];
    if (!localPrediction(p, i, nb, q, w, L)) {
      for (int k = 0; k < 3; ++k)
        putResidual(enc, models.axis[size_t(k)], x[k] - std::clamp<int64_t>(predict(p, i, k, q, prevBase), 0, top));
      if (i < nb) prevBase = p.order[i];
      continue;
    }
    for (int j = 0; j < 3; ++j) putResidual(enc, models.forAxis(L, j), x[axisAt(L, j)] - predictAxis(L, j, x, top));
  }
  enc.finish();
  const std::vector<uint8_t>& coded = enc.bytes();
  std::vector<uint8_t> out(coded.size() + 2);
  out[0] = uint8_t(int8_t(w.alpha16)), out[1] = uint8_t(int8_t(w.beta16));
  std::copy(coded.begin(), coded.end(), out.begin() + 2);
  return out;
}
} // namespace

// The least-squares weights, or the ring's mean alone where that codes
// smaller: least squares weighs the large residuals, the bits their
// logarithm, and on meshes made from regular grids the mean alone codes
// much smaller (the Bullet cloth at 14 bits: 11.2 bits per vertex with the
// mean, 14.0 with its fit of 2/16 and 4/16).
std::vector<uint8_t> encodeParametricGeometry(const std::vector<int64_t>& q, const ProgressiveHierarchy& h,
                                              const LevelRings& rings, int32_t bits) {
  const PredictionPlan p = plan(h, rings);
  const size_t nb = h.baseVertices().size();
  const Weights fit = fitWeights(p, nb, q);
  std::vector<uint8_t> best = encodeWith(p, nb, q, fit, bits);
  if (fit.alpha16 != 0 || fit.beta16 != 0) {
    std::vector<uint8_t> mean = encodeWith(p, nb, q, Weights{0, 0}, bits);
    if (mean.size() < best.size()) best.swap(mean);
  }
  return best;
}

// A batch's vertices only read coarser levels (their rings do not hold
// each other), so each batch is decoded in three passes: the predictions'
// geometry (normal, context) on all threads, the residuals in order (the
// range decoder's part, which the models' choice needs and nothing else),
// then the values on all threads.  At a million vertices 0.27-0.31 s in
// one pass, now (DESIGN.md, "Static part").
std::vector<int64_t> decodeParametricGeometry(const uint8_t* data, size_t size, const ProgressiveHierarchy& h,
                                              const LevelRings& rings, int32_t bits, uint16_t major) {
  const PredictionPlan p = plan(h, rings);
  if (major < 14) return decodeXyz(data, size, h, p, bits);
  if (size < 2) throw Error("parametric frame: truncated geometry (no prediction weights)");
  const Weights w{int32_t(int8_t(data[0])), int32_t(int8_t(data[1]))};
  if (w.alpha16 < -16 || w.alpha16 > 32 || w.beta16 < -16 || w.beta16 > 16)
    throw Error("parametric frame: corrupted geometry (prediction weights " + std::to_string(w.alpha16) + "/16, " +
                std::to_string(w.beta16) + "/16 out of range)");
  std::vector<int64_t> q;
  assignLarge(q, 3 * size_t(h.numVertices()), int64_t(0));
  RangeDecoder dec(data + 2, size - 2);
  Models models(bits);
  const int64_t top = (int64_t(1) << bits) - 1;
  const size_t nb = h.baseVertices().size();
  auto offGrid = [](int32_t v) { return Error("parametric frame: corrupted geometry (vertex " + std::to_string(v) + " off the grid)"); };
  int32_t prevBase = -1;
  for (size_t i = 0; i < nb; ++i) {
    const int32_t v = p.order[i];
    for (int k = 0; k < 3; ++k) {
      const int64_t value = std::clamp<int64_t>(predict(p, i, k, q, prevBase), 0, top) + getResidual(dec, models.axis[size_t(k)]);
      if (value < 0 || value > top) throw offGrid(v);
      q[3 * size_t(v) + size_t(k)] = value;
    }
    prevBase = v;
  }
  size_t largest = 0;
  for (size_t b = 0; b + 1 < p.batchStarts.size(); ++b) largest = std::max(largest, p.batchStarts[b + 1] - p.batchStarts[b]);
  std::vector<Local> locals(largest);
  std::vector<uint8_t> isLocal(largest);
  std::vector<int64_t> residuals(3 * largest);
  for (size_t b = 0; b + 1 < p.batchStarts.size(); ++b) {
    const size_t i0 = p.batchStarts[b], n = p.batchStarts[b + 1] - i0;
    WorkPool::shared().parallelFor(int64_t(n), 1024, [&](int64_t first, int64_t last) {
      for (int64_t j = first; j < last; ++j) isLocal[size_t(j)] = localPrediction(p, i0 + size_t(j), nb, q, w, locals[size_t(j)]);
    });
    for (size_t j = 0; j < n; ++j)
      for (int a = 0; a < 3; ++a)
        residuals[3 * j + size_t(a)] = getResidual(dec, isLocal[j] ? models.forAxis(locals[j], a) : models.axis[size_t(a)]);
    // Axis a of the batch's vertex j (the a-th in its coding order): which
    // coordinate it is, and its value given those decoded before it in x.
    auto axisOf = [&](size_t j, int a) { return isLocal[j] ? axisAt(locals[j], a) : a; };
    auto valueOf = [&](size_t j, int a, const int64_t* x) {
      const int64_t predicted = isLocal[j] ? predictAxis(locals[j], a, x, top)
                                           : std::clamp<int64_t>(predict(p, i0 + j, axisOf(j, a), q, prevBase), 0, top);
      return predicted + residuals[3 * j + size_t(a)];
    };
    std::atomic<bool> failed{false};
    WorkPool::shared().parallelFor(int64_t(n), 1024, [&](int64_t first, int64_t last) {
      for (size_t j = size_t(first); j < size_t(last); ++j) {
        int64_t* x = &q[3 * size_t(p.order[i0 + j])];
        for (int a = 0; a < 3; ++a) {
          const int64_t value = valueOf(j, a, x);
          if (value < 0 || value > top) failed.store(true, std::memory_order_relaxed);
          x[axisOf(j, a)] = std::clamp<int64_t>(value, 0, top);
        }
      }
    });
    if (failed.load()) {
      // The first vertex off the grid, in coding order (what one pass named).
      for (size_t j = 0; j < n; ++j)
        for (int a = 0; a < 3; ++a) {
          const int64_t value = valueOf(j, a, &q[3 * size_t(p.order[i0 + j])]);
          if (value < 0 || value > top) throw offGrid(p.order[i0 + j]);
        }
    }
  }
  return q;
}

} // namespace awc
