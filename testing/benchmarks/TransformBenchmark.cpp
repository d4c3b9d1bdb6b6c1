// Transform benchmark: hierarchy and stencil build time, analysis / synthesis
// speed, and the zeroth-order entropy of quantized details (I- and P-frames,
// anisotropic and isotropic) next to raw and frame-differenced coordinates.
// Prints a Markdown table and writes it to the file given with --out.
//
//   awc_transform_benchmark [--data DIR] [--out FILE] [--repeat N]
#include "BenchmarkSupport.h"
#include "PvdSeries.h"

#include "awc/ProgressiveHierarchy.h"
#include "transform/WaveletTransform.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace {

using awc_bench::Clock;
using awc_bench::fmt;
using awc_bench::median;
using awc_bench::seconds;

// Zeroth-order entropy (bits per symbol) of integer symbols.
struct Histogram {
  std::unordered_map<int64_t, int64_t> counts;
  int64_t total = 0;
  void add(int64_t s) { ++counts[s], ++total; }
  double bitsTotal() const {
    double h = 0;
    for (const auto& [s, c] : counts) h -= double(c) * std::log2(double(c) / double(total));
    return h;
  }
};

int64_t quantize(double x, double step) { return int64_t(std::llround(x / step)); }

// Closed-loop coding of a sequence of vectors with a uniform quantizer: each
// frame's residual against the previous reconstruction (P) or against zero (I).
struct ClosedLoop {
  std::vector<double> reference;
  void code(const double* x, size_t n, double step, bool predictive, Histogram& h, double* reconstructed) {
    if (reference.size() != n) reference.assign(n, 0.0);
    for (size_t i = 0; i < n; ++i) {
      const double pred = predictive ? reference[i] : 0.0;
      const int64_t q = quantize(x[i] - pred, step);
      h.add(q);
      reconstructed[i] = pred + double(q) * step;
      reference[i] = reconstructed[i];
    }
  }
};

struct Dataset {
  std::string name;
  awc_testing::Series series;
};

// A generated 128 x 128 cloth grid (16,384 vertices) with a few bent frames,
// for the hierarchy-time target at 16k vertices.
Dataset generatedCloth() {
  Dataset d;
  d.name = "generated cloth 128x128";
  const int n = 128;
  auto& s = d.series;
  s.numPoints = n * n;
  std::vector<double> p;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = double(i) / (n - 1), y = double(j) / (n - 1);
      const double jx = (i % 7 - 3) * 0.04 / n, jy = (j % 5 - 2) * 0.04 / n;
      p.insert(p.end(), {x + jx, y + jy, 0.0});
    }
  s.cells = awc_bench::gridQuads(n);
  for (int f = 0; f < 24; ++f) {
    std::vector<double> q = p;
    const double t = 0.05 * f;
    for (size_t i = 0; i < q.size(); i += 3) {
      const double x = p[i], y = p[i + 1];
      q[i + 2] = 0.2 * t * std::sin(3 * x + t) * std::cos(2 * y) - 0.3 * t * x * x;
    }
    s.frames.push_back(std::move(q));
    s.times.push_back(t);
  }
  return d;
}

struct Row {
  std::string name;
  int64_t V = 0, T = 0, frames = 0, components = 0, levels = 0, base = 0, fallback = 0;
  double hierarchyS = 0, stencilS = 0, analysisMs = 0, synthesisMs = 0, synthesisSeqMs = 0;
  double hIAniso = 0, hIIso = 0, hPAniso = 0, hPIso = 0, hRaw = 0, hDiff = 0;
  double rmseIAniso = 0, rmsePAniso = 0, rmseRaw = 0;
  double hPMatched = 0, hIMatched = 0;  // at the step giving the coordinates' RMSE
};

// Entropy in bits per vertex of one sequence coded through the transform
// (details and base separately modelled) or directly on coordinates.
void entropies(const awc::WaveletTransform& w, const awc_testing::Series& s, double step, bool predictive,
               double& bitsPerVertex, double& rmse) {
  Histogram hd, hb;
  ClosedLoop ld, lb;
  const size_t nd = 3 * size_t(w.numDetails()), nb = 3 * size_t(w.numBase());
  std::vector<double> det(nd), base(nb), rd(nd), rb(nb), Y(3 * size_t(s.numPoints));
  double se = 0;
  for (const auto& X : s.frames) {
    w.analyze(X.data(), base.data(), det.data());
    ld.code(det.data(), nd, step, predictive, hd, rd.data());
    lb.code(base.data(), nb, step, predictive, hb, rb.data());
    w.synthesize(rb.data(), rd.data(), Y.data());
    for (size_t i = 0; i < Y.size(); ++i) se += (Y[i] - X[i]) * (Y[i] - X[i]);
  }
  bitsPerVertex = (hd.bitsTotal() + hb.bitsTotal()) / double(s.numPoints * int64_t(s.frames.size()));
  rmse = std::sqrt(se / double(s.numPoints * int64_t(s.frames.size())));
}

void coordinateEntropy(const awc_testing::Series& s, double step, bool predictive, double& bitsPerVertex,
                       double& rmse) {
  Histogram h;
  ClosedLoop l;
  std::vector<double> r(3 * size_t(s.numPoints));
  double se = 0;
  for (const auto& X : s.frames) {
    l.code(X.data(), X.size(), step, predictive, h, r.data());
    for (size_t i = 0; i < X.size(); ++i) se += (r[i] - X[i]) * (r[i] - X[i]);
  }
  bitsPerVertex = h.bitsTotal() / double(s.numPoints * int64_t(s.frames.size()));
  rmse = std::sqrt(se / double(s.numPoints * int64_t(s.frames.size())));
}

Row run(const Dataset& d, int repeat) {
  const auto& s = d.series;
  Row r;
  r.name = d.name;
  r.V = s.numPoints;
  r.frames = int64_t(s.frames.size());
  awc::TriangleMesh mesh = awc::TriangleMesh::fromPolygons(s.frames[0].data(), s.numPoints, s.cells);
  r.T = mesh.numTriangles();
  r.components = mesh.diagnostics().components;
  std::vector<double> th, ts;
  awc::ProgressiveHierarchy h;
  awc::WaveletTransform w;
  for (int k = 0; k < repeat; ++k) {
    auto t0 = Clock::now();
    h = awc::ProgressiveHierarchy::build(mesh);
    auto t1 = Clock::now();
    w = awc::WaveletTransform::build(mesh, h);
    auto t2 = Clock::now();
    th.push_back(seconds(t0, t1));
    ts.push_back(seconds(t1, t2));
  }
  r.hierarchyS = median(th);
  r.stencilS = median(ts);
  r.levels = w.numLevels();
  r.base = w.numBase();
  r.fallback = w.statistics().fallbackStencils;

  std::vector<double> base(3 * size_t(w.numBase())), det(3 * size_t(w.numDetails())), Y(3 * size_t(s.numPoints));
  std::vector<double> ta, tsyn, tseq;
  for (int k = 0; k < std::max(1, 200 / int(s.frames.size())); ++k)
    for (const auto& X : s.frames) {
      auto t0 = Clock::now();
      w.analyze(X.data(), base.data(), det.data());
      auto t1 = Clock::now();
      w.synthesize(base.data(), det.data(), Y.data());
      auto t2 = Clock::now();
      w.synthesizeSequential(base.data(), det.data(), Y.data());
      auto t3 = Clock::now();
      ta.push_back(seconds(t0, t1) * 1e3);
      tsyn.push_back(seconds(t1, t2) * 1e3);
      tseq.push_back(seconds(t2, t3) * 1e3);
    }
  r.analysisMs = median(ta);
  r.synthesisMs = median(tsyn);
  r.synthesisSeqMs = median(tseq);

  const double step = 1e-4 * mesh.boundingBoxDiagonal();
  const double unit = 1e-4 * mesh.boundingBoxDiagonal();
  double rm = 0;
  entropies(w, s, step, false, r.hIAniso, r.rmseIAniso);
  entropies(w, s, step, true, r.hPAniso, r.rmsePAniso);
  awc::TransformOptions iso;
  iso.weights = awc::PredictorWeights::Isotropic;
  awc::WaveletTransform wi = awc::WaveletTransform::build(mesh, h, iso);
  entropies(wi, s, step, false, r.hIIso, rm);
  entropies(wi, s, step, true, r.hPIso, rm);
  coordinateEntropy(s, step, false, r.hRaw, r.rmseRaw);
  coordinateEntropy(s, step, true, r.hDiff, rm);
  // The transform spreads quantization error through the prediction, so at
  // equal step its RMSE is larger: also find, by bisection on a log scale,
  // the detail step that gives the same RMSE as quantized coordinates.
  auto matched = [&](bool predictive) {
    double lo = std::log(step * 1e-3), hi = std::log(step), bits = 0;
    for (int it = 0; it < 14; ++it) {
      const double mid = 0.5 * (lo + hi);
      double b = 0, e = 0;
      entropies(w, s, std::exp(mid), predictive, b, e);
      if (e > r.rmseRaw) hi = mid;
      else lo = mid, bits = b;
    }
    return bits;
  };
  r.hPMatched = matched(true);
  r.hIMatched = matched(false);
  r.rmseIAniso /= unit, r.rmsePAniso /= unit, r.rmseRaw /= unit;
  return r;
}

std::string table(const std::vector<Row>& rows, int threads) {
  std::ostringstream o;
  o << "Threads: " << threads << ". Times are medians; Mv/s = million vertices per second.\n\n";
  o << "| dataset | V | T | frames | comp. | levels | base | hierarchy s | stencils s | analysis ms | "
       "synthesis ms | synthesis Mv/s | 1-thread synthesis Mv/s |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    o << "| " << r.name << " | " << r.V << " | " << r.T << " | " << r.frames << " | " << r.components << " | "
      << r.levels << " | " << r.base << " | " << fmt("%.3f", r.hierarchyS) << " | " << fmt("%.3f", r.stencilS)
      << " | " << fmt("%.3f", r.analysisMs) << " | " << fmt("%.3f", r.synthesisMs) << " | "
      << fmt("%.1f", double(r.V) / (r.synthesisMs * 1e3)) << " | "
      << fmt("%.1f", double(r.V) / (r.synthesisSeqMs * 1e3)) << " |\n";
  o << "\nZeroth-order entropy, bits per vertex per frame, uniform step 1e-4 x bbox diagonal (closed loop; "
       "RMSE of the reconstruction in units of 1e-4 x diagonal):\n\n";
  o << "| dataset | I aniso | I iso | P aniso | P iso | raw coords | coord. differences | P aniso / coord. diff. "
       "| RMSE I aniso | RMSE P aniso | RMSE coords |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    o << "| " << r.name << " | " << fmt("%.2f", r.hIAniso) << " | " << fmt("%.2f", r.hIIso) << " | "
      << fmt("%.2f", r.hPAniso) << " | " << fmt("%.2f", r.hPIso) << " | " << fmt("%.2f", r.hRaw) << " | "
      << fmt("%.2f", r.hDiff) << " | " << fmt("%.2f", r.hPAniso / r.hDiff) << " | " << fmt("%.3f", r.rmseIAniso)
      << " | " << fmt("%.3f", r.rmsePAniso) << " | " << fmt("%.3f", r.rmseRaw) << " |\n";
  o << "\nAt equal distortion: detail step chosen (bisection) so that the transform's RMSE equals that of the "
       "quantized coordinates (about 0.5 x 1e-4 x diagonal):\n\n";
  o << "| dataset | I aniso | raw coords | P aniso | coord. differences | P aniso / coord. diff. |\n";
  o << "|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    o << "| " << r.name << " | " << fmt("%.2f", r.hIMatched) << " | " << fmt("%.2f", r.hRaw) << " | "
      << fmt("%.2f", r.hPMatched) << " | " << fmt("%.2f", r.hDiff) << " | " << fmt("%.2f", r.hPMatched / r.hDiff)
      << " |\n";
  return o.str();
}

} // namespace

int main(int argc, char** argv) {
  std::string dataDir = awc_testing::sharedDataDir(), out;
  int repeat = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) dataDir = argv[++i];
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    else {
      std::cerr << "usage: awc_transform_benchmark [--data DIR] [--out FILE] [--repeat N]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  std::vector<Dataset> sets;
  if (dataDir.empty()) {
    std::cerr << "shared data not found (../shared/data or $AWC_SHARED_DATA): only the generated mesh is measured\n";
  } else {
    for (const char* rel : {"horse-gallop/horse-gallop.pvd", "chickenCrossing/chickenCrossing.pvd"}) {
      Dataset d;
      d.series = awc_testing::loadPvdSeries(dataDir + "/" + rel);
      d.name = d.series.name;
      sets.push_back(std::move(d));
    }
  }
  sets.push_back(generatedCloth());
  std::vector<Row> rows;
  for (const auto& d : sets) {
    std::cerr << "measuring " << d.name << " ...\n";
    rows.push_back(run(d, repeat));
  }
  const std::string t = table(rows, omp_get_max_threads());
  std::cout << t;
  if (!out.empty()) {
    std::ofstream f(out);
    f << t;
    if (!f) {
      std::cerr << "cannot write " << out << "\n";
      return 1;
    }
    std::cerr << "table written to " << out << "\n";
  }
  return 0;
}
