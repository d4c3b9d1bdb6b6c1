#include "MeshFixtures.h"

#include "awc/ProgressiveHierarchy.h"
#include "transform/WaveletTransform.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

using awc::PredictorWeights;
using awc::ProgressiveHierarchy;
using awc::TransformOptions;
using awc::TriangleMesh;
using awc::WaveletTransform;

namespace {

struct Built {
  TriangleMesh mesh;
  ProgressiveHierarchy hierarchy;
  WaveletTransform transform;
};

Built buildAll(const awc_test::PolyMesh& pm, PredictorWeights weights = PredictorWeights::Anisotropic) {
  Built b;
  b.mesh = pm.triangulate();
  b.hierarchy = ProgressiveHierarchy::build(b.mesh);
  TransformOptions o;
  o.weights = weights;
  b.transform = WaveletTransform::build(b.mesh, b.hierarchy, o);
  return b;
}

// A non-rigid deformation of a frame: bend and twist, as a simulation would.
std::vector<double> deform(const std::vector<double>& p, double amount) {
  std::vector<double> q = p;
  for (size_t i = 0; i < q.size(); i += 3) {
    const double x = p[i], y = p[i + 1], z = p[i + 2];
    const double a = amount * y;
    q[i] = std::cos(a) * x - std::sin(a) * z + 0.05 * amount * std::sin(4 * y);
    q[i + 2] = std::sin(a) * x + std::cos(a) * z + amount * 0.2 * x * x;
  }
  return q;
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

std::vector<awc_test::PolyMesh> meshes() {
  return {awc_test::clothGrid(48, 40, true, 0.3), awc_test::icosphere(4), awc_test::multiComponentMesh()};
}

} // namespace

TEST(WaveletTransform, SynthesisInvertsAnalysis) {
  for (auto weights : {PredictorWeights::Anisotropic, PredictorWeights::Isotropic})
    for (const auto& pm : meshes()) {
      Built b = buildAll(pm, weights);
      const WaveletTransform& w = b.transform;
      ASSERT_EQ(w.numBase() + w.numDetails(), b.mesh.numVertices());
      const double diag = b.mesh.boundingBoxDiagonal();
      for (double amount : {0.0, 0.4, 1.5}) {
        const std::vector<double> X = deform(b.mesh.positions(), amount);
        std::vector<double> base(3 * size_t(w.numBase())), det(3 * size_t(w.numDetails())), Y(X.size(), NAN);
        w.analyze(X.data(), base.data(), det.data());
        w.synthesize(base.data(), det.data(), Y.data());
        EXPECT_LT(maxAbsDiff(X, Y), 1e-9 * diag) << "deformation " << amount;
      }
    }
}

TEST(WaveletTransform, RigidMotionChangesOnlyTheBaseCoordinates) {
  for (const auto& pm : meshes()) {
    Built b = buildAll(pm);
    const WaveletTransform& w = b.transform;
    const std::vector<double> X = deform(b.mesh.positions(), 0.7);
    std::vector<double> Y = X;
    const double axis[3] = {0.48, -0.6, 0.64}, t[3] = {3.0, -1.5, 0.25};
    awc_test::rigidMotion(Y, axis, 1.1, t);
    std::vector<double> bx(3 * size_t(w.numBase())), dx(3 * size_t(w.numDetails()));
    std::vector<double> by = bx, dy = dx;
    w.analyze(X.data(), bx.data(), dx.data());
    w.analyze(Y.data(), by.data(), dy.data());
    double dmax = 0;
    for (double d : dx) dmax = std::max(dmax, std::fabs(d));
    ASSERT_GT(dmax, 1e-4);  // the frame is not trivially predicted
    EXPECT_LT(maxAbsDiff(dx, dy), 1e-9 * dmax * 100);
    EXPECT_GT(maxAbsDiff(bx, by), 0.1);
  }
}

TEST(WaveletTransform, BatchParallelSynthesisEqualsOneVertexAtATime) {
  Built b = buildAll(awc_test::clothGrid(200, 160, true, 0.3));
  const WaveletTransform& w = b.transform;
  int32_t largest = 0;
  for (int32_t l = 0; l < w.numLevels(); ++l)
    largest = std::max(largest, w.levelOffsets()[size_t(l) + 1] - w.levelOffsets()[size_t(l)]);
  ASSERT_GE(largest, WaveletTransform::kMinParallelLevel) << "the parallel path is not exercised";
  std::vector<double> base(3 * size_t(w.numBase())), det(3 * size_t(w.numDetails()));
  w.analyze(deform(b.mesh.positions(), 0.9).data(), base.data(), det.data());
  // Perturb the details as a quantizer would.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (double& d : det) d += u(rng);
  std::vector<double> seq(3 * size_t(b.mesh.numVertices())), par(seq.size());
  w.synthesizeSequential(base.data(), det.data(), seq.data());
  const int threads = omp_get_max_threads();
  for (int n : {1, 2, 4}) {
    omp_set_num_threads(n);
    std::fill(par.begin(), par.end(), NAN);
    w.synthesize(base.data(), det.data(), par.data());
    EXPECT_EQ(par, seq) << n << " threads";  // bitwise: same arithmetic per vertex
  }
  omp_set_num_threads(threads);
}

TEST(WaveletTransform, DetailsOnThePoolEqualTheAnalysis) {
  // The decoder analyses M_par on its pool (format 11's I-frames); the
  // encoder's frames go through OpenMP: the same details, bit for bit.
  Built b = buildAll(awc_test::clothGrid(120, 100, true, 0.3));
  const WaveletTransform& w = b.transform;
  const std::vector<double> X = deform(b.mesh.positions(), 0.7);
  std::vector<double> base(3 * size_t(w.numBase())), det(3 * size_t(w.numDetails()));
  w.analyze(X.data(), base.data(), det.data());
  std::vector<double> pooled(det.size(), NAN);
  w.analyzeDetailsOnPool(X.data(), pooled.data());
  EXPECT_EQ(pooled, det);
}

TEST(WaveletTransform, StencilsReadOnlyCoarserVerticesAndAreAffine) {
  for (const auto& pm : meshes()) {
    Built b = buildAll(pm);
    const WaveletTransform& w = b.transform;
    // levelOfVertex: the coefficient level, -1 for base.
    std::vector<int32_t> level(size_t(b.mesh.numVertices()), -1);
    for (int32_t l = 0; l < w.numLevels(); ++l)
      for (int32_t i = w.levelOffsets()[size_t(l)]; i < w.levelOffsets()[size_t(l) + 1]; ++i)
        level[size_t(w.detailVertex()[size_t(i)])] = l;
    for (int32_t l = 0; l < w.numLevels(); ++l)
      for (int32_t i = w.levelOffsets()[size_t(l)]; i < w.levelOffsets()[size_t(l) + 1]; ++i) {
        double sum = 0;
        for (int32_t k = w.stencilOffsets()[size_t(i)]; k < w.stencilOffsets()[size_t(i) + 1]; ++k) {
          EXPECT_LT(level[size_t(w.stencilVertices()[size_t(k)])], l);
          ASSERT_TRUE(std::isfinite(w.stencilWeights()[size_t(k)]));
          sum += w.stencilWeights()[size_t(k)];
        }
        EXPECT_NEAR(sum, 1.0, 1e-12);
      }
  }
}

TEST(WaveletTransform, PredictionReproducesLinearFunctionsOnAFlatPatchWithBoundary) {
  for (auto weights : {PredictorWeights::Anisotropic, PredictorWeights::Isotropic}) {
    // Jitter 0.2 keeps every triangle of the grid positively oriented.
    Built b = buildAll(awc_test::clothGrid(30, 25, false, 0.2, 0.0), weights);
    const WaveletTransform& w = b.transform;
    EXPECT_EQ(w.statistics().fallbackStencils, 0);
    EXPECT_GT(w.statistics().boundaryDetails, 20);
    const auto& p = b.mesh.positions();
    const std::array<double, 4> coefs[2] = {{1.5, -0.7, 0.0, 0.3}, {-0.2, 2.0, 0.0, -1.0}};
    for (const auto& coef : coefs) {
      std::vector<double> g(size_t(b.mesh.numVertices()));
      for (size_t v = 0; v < g.size(); ++v) g[v] = coef[0] * p[3 * v] + coef[1] * p[3 * v + 1] + coef[3];
      for (int32_t i = 0; i < w.numDetails(); ++i)
        ASSERT_NEAR(w.predictScalar(i, g.data()), g[size_t(w.detailVertex()[size_t(i)])], 1e-11)
            << "coefficient " << i << " vertex " << w.detailVertex()[size_t(i)];
    }
    // And so the details of the flat patch itself vanish.
    std::vector<double> base(3 * size_t(w.numBase())), det(3 * size_t(w.numDetails()));
    w.analyze(p.data(), base.data(), det.data());
    double dmax = 0;
    for (double d : det) dmax = std::max(dmax, std::fabs(d));
    EXPECT_LT(dmax, 1e-12);
  }
}

TEST(WaveletTransform, SmoothSurfacesGiveSmallFineDetails) {
  // Detail magnitude falls from coarse to fine levels on a smooth surface:
  // the predictor predicts.
  Built b = buildAll(awc_test::icosphere(5));
  const WaveletTransform& w = b.transform;
  std::vector<double> base(3 * size_t(w.numBase())), det(3 * size_t(w.numDetails()));
  w.analyze(b.mesh.positions().data(), base.data(), det.data());
  auto rms = [&](int32_t l) {
    double s = 0;
    const int32_t i0 = w.levelOffsets()[size_t(l)], i1 = w.levelOffsets()[size_t(l) + 1];
    for (int32_t i = i0; i < i1; ++i) {
      const double* d = &det[3 * size_t(i)];
      s += (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / (w.detailScale()[size_t(i)] * w.detailScale()[size_t(i)]);
    }
    return std::sqrt(s / std::max(1, i1 - i0));
  };
  const int32_t L = w.numLevels();
  EXPECT_LT(rms(L - 1), 0.2 * rms(L / 4));
}
