// Codec benchmark: rate-distortion and speed of the whole .awc pipeline.
// Per dataset and rate: file size and bits per vertex per frame (static part
// included), RMSE and max error in units of 1e-4 x bbox diagonal, KG error,
// encode frames/s, decode ms/frame; I-only vs P-frames, anisotropic vs
// isotropic; what the context models buy; the bits an RMSE target of 1e-4
// needs; the static part in bits per vertex.
//
//   awc_codec_benchmark [--data DIR] [--out FILE] [--quick]
#include "BenchmarkSupport.h"
#include "PvdSeries.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Metrics.h"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using awc_bench::Clock;
using awc_bench::fmt;
using awc_bench::since;

struct Dataset {
  std::string name;
  awc_testing::Series s;
};

// A generated cloth-like sequence for machines without the shared data.
Dataset generated() {
  Dataset d;
  d.name = "generated cloth 96x96";
  const int n = 96;
  auto& s = d.s;
  s.numPoints = n * n;
  s.cells = awc_bench::gridQuads(n);
  for (int f = 0; f < 40; ++f) {
    std::vector<double> p;
    const double t = 0.05 * f;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = double(i) / (n - 1), y = double(j) / (n - 1);
        p.insert(p.end(), {x, y, 0.2 * std::sin(3 * x + 4 * t) * std::cos(2 * y - t) - 0.4 * t * x * x});
      }
    s.frames.push_back(std::move(p));
    s.times.push_back(t);
  }
  return d;
}

struct Run {
  double bpvf = 0, rmse = 0, maxErr = 0, kg = 0, encodeFps = 0, decodeMs = 0, decodeMvs = 0;
  uint64_t fileBytes = 0;
  awc::EncoderStats stats;
};

Run run(const Dataset& d, const awc::EncoderOptions& o, const std::string& path) {
  const auto& s = d.s;
  Run r;
  auto t0 = Clock::now();
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.numPoints, s.cells, o);
  for (size_t f = 0; f < s.frames.size(); ++f) e.addFrame(s.times[f], s.frames[f].data());
  r.stats = e.finish();
  r.encodeFps = double(s.frames.size()) / since(t0);
  r.fileBytes = r.stats.fileBytes;
  const double F = double(s.frames.size()), V = double(s.numPoints);
  r.bpvf = 8.0 * double(r.fileBytes) / (V * F);

  awc::Decoder dec;
  dec.open(path);
  awc::DecodedFrame fr;
  dec.frame(0, {}, fr);  // static part and first frame outside the timing
  std::vector<double> times;
  double se = 0, sk = 0, spread = 0;
  for (int64_t i = 0; i < dec.numFrames(); ++i) {
    auto t = Clock::now();
    dec.frame(i, {}, fr);
    times.push_back(since(t));
    const auto err = awc::frameError(s.frames[size_t(i)].data(), fr.positions.data(), s.numPoints);
    se += err.rmse * err.rmse;
    r.maxErr = std::max(r.maxErr, err.maxError);
    // KG over the whole sequence: 100 ||A - A~||_F / ||A - E(A)||_F, E(A)
    // each frame's centroid.
    sk += err.rmse * err.rmse * V;
    const auto& X = s.frames[size_t(i)];
    double c[3] = {0, 0, 0};
    for (size_t k = 0; k < X.size(); ++k) c[k % 3] += X[k] / V;
    for (size_t k = 0; k < X.size(); ++k) spread += (X[k] - c[k % 3]) * (X[k] - c[k % 3]);
  }
  std::sort(times.begin(), times.end());
  r.decodeMs = times[times.size() / 2] * 1e3;
  r.decodeMvs = V / (r.decodeMs * 1e3);
  const double diag = r.stats.diagonal;
  r.rmse = std::sqrt(se / F) / diag * 1e4;
  r.maxErr = r.maxErr / diag * 1e4;
  r.kg = spread > 0 ? 100.0 * std::sqrt(sk / spread) : 0;
  return r;
}

} // namespace

int main(int argc, char** argv) {
  std::string dataDir = awc_testing::sharedDataDir(), out;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--data" && i + 1 < argc) dataDir = argv[++i];
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--quick") quick = true;
    else {
      std::cerr << "usage: awc_codec_benchmark [--data DIR] [--out FILE] [--quick]\n";
      return a == "--help" ? 0 : 2;
    }
  }
  std::vector<Dataset> sets;
  if (!dataDir.empty()) {
    for (const char* rel : {"horse-gallop/horse-gallop.pvd", "chickenCrossing/chickenCrossing.pvd"}) {
      Dataset d;
      d.s = awc_testing::loadPvdSeries(dataDir + "/" + rel);
      d.name = d.s.name;
      sets.push_back(std::move(d));
    }
  } else {
    std::cerr << "shared data not found: measuring a generated sequence only\n";
    sets.push_back(generated());
  }
  const std::string path = "/tmp/awc-codec-benchmark-" + std::to_string(::getpid()) + ".awc";
  std::ostringstream o;
  o << "Threads: " << omp_get_max_threads() << ". bpvf = file bits / (vertices x frames), static part "
       "included. RMSE and max in units of 1e-4 x bbox diagonal of frame 0; KG in percent; decode = median "
       "ms per frame (full stored budget), Mv/s = million vertices per second.\n\n";
  std::vector<double> rates = quick ? std::vector<double>{1, 4} : std::vector<double>{0.5, 1, 2, 4, 8};

  o << "### Fixed rate\n\n| dataset | frames | weights | rate | file KB | bpvf | RMSE | max | KG % | encode fps | "
       "decode ms | decode Mv/s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& d : sets)
    for (auto mode : {awc::FrameMode::IOnly, awc::FrameMode::PFrames})
      for (auto weights : {awc::PredictorWeights::Anisotropic, awc::PredictorWeights::Isotropic})
        for (double rate : rates) {
          std::cerr << d.name << " " << rate << "\n";
          awc::EncoderOptions eo;
          eo.bitsPerVertex = rate;
          eo.frameMode = mode;
          eo.transform.weights = weights;
          const Run r = run(d, eo, path);
          o << "| " << d.name << " | " << (mode == awc::FrameMode::IOnly ? "I only" : "I+P") << " | "
            << (weights == awc::PredictorWeights::Anisotropic ? "aniso" : "iso") << " | " << rate << " | "
            << fmt("%.1f", double(r.fileBytes) / 1024) << " | " << fmt("%.2f", r.bpvf) << " | "
            << fmt("%.2f", r.rmse) << " | " << fmt("%.1f", r.maxErr) << " | " << fmt("%.3f", r.kg) << " | "
            << fmt("%.0f", r.encodeFps) << " | " << fmt("%.3f", r.decodeMs) << " | " << fmt("%.1f", r.decodeMvs)
            << " |\n";
        }

  o << "\n### Context models (I+P, anisotropic): RMSE at equal rate\n\n| dataset | rate | single model | "
       "per axis x level | parent + sibling (default) |\n|---|---|---|---|---|\n";
  for (const auto& d : sets)
    for (double rate : {1.0, 4.0}) {
      awc::EncoderOptions eo;
      eo.bitsPerVertex = rate;
      o << "| " << d.name << " | " << rate;
      for (auto model : {awc::ContextModel::Single, awc::ContextModel::AxisAndLevel, awc::ContextModel::Parent}) {
        eo.contexts = model;
        o << " | " << fmt("%.2f", run(d, eo, path).rmse);
      }
      o << " |\n";
    }

  o << "\n### Error target: every frame at RMSE <= 1e-4 x diagonal (I+P, anisotropic)\n\n| dataset | "
       "bpvf | RMSE | max | KG % | encode fps |\n|---|---|---|---|---|---|\n";
  std::vector<Run> targetRuns;
  for (const auto& d : sets) {
    awc::EncoderOptions eo;
    eo.rateMode = awc::RateMode::RelativeRmse;
    eo.targetError = 1e-4;
    const Run r = run(d, eo, path);
    targetRuns.push_back(r);
    o << "| " << d.name << " | " << fmt("%.2f", r.bpvf) << " | " << fmt("%.2f", r.rmse) << " | "
      << fmt("%.1f", r.maxErr) << " | " << fmt("%.3f", r.kg) << " | " << fmt("%.0f", r.encodeFps) << " |\n";
  }

  o << "\n### Static part (parametric frame at 20 bits per coordinate), bits per vertex\n\n| dataset | "
       "connectivity | geometry | hierarchy | static total | spread over the frames (bpvf) |\n"
       "|---|---|---|---|---|---|\n";
  for (size_t k = 0; k < sets.size(); ++k) {
    const auto& st = targetRuns[k].stats;
    const double V = double(st.numPoints);
    o << "| " << sets[k].name << " | " << fmt("%.1f", 8.0 * st.connectivityBytes / V) << " | "
      << fmt("%.1f", 8.0 * st.parametricGeometryBytes / V) << " | " << fmt("%.1f", 8.0 * st.hierarchyBytes / V)
      << " | " << fmt("%.1f", 8.0 * st.staticBytes / V) << " | "
      << fmt("%.2f", 8.0 * st.staticBytes / (V * double(sets[k].s.frames.size()))) << " |\n";
  }
  std::remove(path.c_str());
  const std::string t = o.str();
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
