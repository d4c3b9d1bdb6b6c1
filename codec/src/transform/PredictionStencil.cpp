#include "transform/PredictionStencil.h"
#include "container/FormatConstants.h"

#include "transform/SecondDifference.h"

#include <algorithm>
#include <cmath>

namespace awc {
namespace {

// Boundary-curve differences are left out across corners of the boundary
// sharper than this: a corner is a feature, as a crease is for hinges.
constexpr double kMaxCurveTurn = format::kMaxCurveTurn;  // radians, 3 sigma_w

struct Accumulator {
  std::vector<std::pair<int32_t, double>>& terms;  // (vertex, a_vj)
  double Av = 0;
  int32_t v;
  // A term sum_i c_i g(i) with weight w that contains v with coefficient cv.
  void add(double w, double cv, const int32_t* ids, const double* cs, int n) {
    Av += w * cv * cv;
    for (int i = 0; i < n; ++i) {
      if (ids[i] == v) continue;
      const double a = -w * cv * cs[i];
      auto it = std::find_if(terms.begin(), terms.end(), [&](const auto& t) { return t.first == ids[i]; });
      if (it == terms.end()) terms.emplace_back(ids[i], a);
      else it->second += a;
    }
  }
};

const double* P(const double* positions, int32_t v) { return positions + 3 * size_t(v); }

} // namespace

void buildPredictionStencil(const RingView& r, const double* positions, const TransformOptions& options,
                            StencilResult& out) {
  out.weights.clear();
  out.fallback = false;
  const bool aniso = options.weights == PredictorWeights::Anisotropic;
  const int32_t v = r.v;
  const int32_t* ring = r.ring;
  const bool boundary = r.boundary;
  Accumulator acc{out.weights, 0.0, v};

  // A second difference across interior edge (a, b): l1 opposite in the
  // triangle that runs a -> b, l2 in the one that runs b -> a.
  auto addHinge = [&](int32_t a, int32_t b, int32_t l1, int32_t l2) {
    const HingeCoefficients c =
        hingeCoefficients(P(positions, a), P(positions, b), P(positions, l1), P(positions, l2), aniso);
    if (!c.valid) return;
    const double w = aniso ? anisotropicWeight(c.angle, options.epsilonW, options.sigmaW) : 1.0;
    const int32_t ids[4] = {a, b, l1, l2};
    const double cs[4] = {c.j, c.k, c.l1, c.l2};
    const double cv = a == v ? c.j : b == v ? c.k : l1 == v ? c.l1 : c.l2;
    acc.add(w, cv, ids, cs, 4);
  };
  // E2(v): the spokes and the edges opposite v in its triangles.  v's
  // triangles are (v, ring[k], ring[k+1]), so spoke k is a hinge between
  // ring[k+1] and ring[k-1] where both triangles exist; ring edge k is one
  // where the level had a second triangle across it, run the other way.
  const size_t n = size_t(r.n);
  for (size_t k = 0; k < n; ++k) {
    const bool after = !boundary || k + 1 < n, before = !boundary || k > 0;
    if (after && before) addHinge(v, ring[k], ring[(k + 1) % n], ring[(k + n - 1) % n]);
  }
  for (size_t k = 0; k + (boundary ? 1 : 0) < n; ++k)
    if (r.hinge[k]) addHinge(ring[k], ring[(k + 1) % n], v, r.across[k]);

  if (boundary && n >= 2) {
    // Second differences along the boundary curve that involve v: centred at
    // v and at its two boundary neighbours.
    auto addCurve = [&](int32_t a, int32_t c, int32_t b) {
      if (a < 0 || b < 0) return;
      const CurveCoefficients cc = curveCoefficients(P(positions, a), P(positions, c), P(positions, b));
      if (!cc.valid || cc.turnAngle > kMaxCurveTurn) return;
      const double w = aniso ? anisotropicWeight(cc.turnAngle, options.epsilonW, options.sigmaW) : 1.0;
      const int32_t ids[3] = {a, c, b};
      const double cs[3] = {cc.a, cc.c, cc.b};
      const double cv = a == v ? cc.a : c == v ? cc.c : cc.b;
      acc.add(w, cv, ids, cs, 3);
    };
    const int32_t b0 = ring[0], b1 = ring[n - 1];
    addCurve(b0, v, b1);
    addCurve(r.ends[0], b0, v);
    addCurve(v, b1, r.ends[1]);
  }

  bool ok = acc.Av > 0 && std::isfinite(acc.Av) && !out.weights.empty();
  double mass = 0;
  if (ok) {
    for (auto& t : out.weights) {
      t.second /= acc.Av;
      mass += std::fabs(t.second);
    }
    ok = std::isfinite(mass) && mass <= options.maxStencilMass;
  }
  if (!ok) {
    out.fallback = true;
    out.weights.clear();
    for (size_t k = 0; k < n; ++k) out.weights.emplace_back(ring[k], 1.0 / double(n));
  }
  std::sort(out.weights.begin(), out.weights.end());
}

} // namespace awc
