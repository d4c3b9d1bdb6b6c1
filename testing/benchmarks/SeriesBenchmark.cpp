// Series benchmark: AWC in memory on one .pvd series, for the peers
// benchmark (peers_benchmark.py), which measures every method's error the
// same way from the decoded positions this program writes.
//
// For every configuration (I-only / P-frames x anisotropic / isotropic x
// each rate, and P-frames anisotropic at an RMSE target) it encodes the
// series to an .awc file through awc::Encoder, then times awc::Decoder:
//   decoder init   open() + cells(): header, index and the static part
//                  (connectivity, parametric frame, hierarchy, stencils)
//   decode         Decoder::frame at the full stored budget, sequential
//                  playback, mean over all frames of `repeat` passes, each
//                  on a decoder just opened (not the median: a call that
//                  finds its stream decoded ahead is quick, one that decodes
//                  a stream the worker has not reached slow, so only the
//                  mean is the rate of playback)
// and writes the decoded positions of every frame (float32, F x V x 3) to
// WORKDIR/<tag>.f32 and one JSON summary to WORKDIR/awc.json.
//
//   awc_series_benchmark IN.pvd WORKDIR [--rates 0.5,1,2,4,8] [--target E]
//                        [--repeat N] [--no-positions] [--contexts single|axis|parent]
#include "BenchmarkSupport.h"
#include "PvdSeries.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <omp.h>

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

struct Config {
  std::string tag;
  awc::EncoderOptions options;
  std::string mode, weights, setting;  // mode: "I" (I-frames only) or "P"
  double rate = 0;  // bits per vertex per frame; 0 for an error target
};

std::vector<Config> configs(const std::vector<double>& rates, double target) {
  std::vector<Config> out;
  for (auto mode : {awc::FrameMode::PFrames, awc::FrameMode::IOnly})
    for (auto weights : {awc::PredictorWeights::Anisotropic, awc::PredictorWeights::Isotropic})
      for (double rate : rates) {
        Config c;
        c.options.bitsPerVertex = rate;
        c.options.frameMode = mode;
        c.options.transform.weights = weights;
        c.mode = mode == awc::FrameMode::IOnly ? "I" : "P";
        c.weights = weights == awc::PredictorWeights::Anisotropic ? "aniso" : "iso";
        c.rate = rate;
        c.setting = "--bpv " + fmt("%g", rate);
        c.tag = c.mode + "_" + c.weights + "_bpv" + fmt("%g", rate);
        out.push_back(c);
      }
  if (target > 0) {
    Config c;
    c.options.rateMode = awc::RateMode::RelativeRmse;
    c.options.targetError = target;
    c.mode = "P";
    c.weights = "aniso";
    c.setting = "--rmse " + fmt("%g", target);
    c.tag = "P_aniso_rmse";
    out.push_back(c);
  }
  return out;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') o += '\\';
    o += ch;
  }
  return o + "\"";
}

int usage(int rc) {
  std::cerr << "usage: awc_series_benchmark IN.pvd WORKDIR [--rates 0.5,1,2,4,8] [--target E] "
               "[--repeat N] [--no-positions]\n";
  return rc;
}

} // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage(2);
  const std::string pvd = argv[1], work = argv[2];
  std::vector<double> rates = {0.5, 1, 2, 4, 8};
  double target = 1e-4;
  int repeat = 3;
  bool positions = true;
  awc::ContextModel contexts = awc::EncoderOptions{}.contexts;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rates" && i + 1 < argc) {
      rates.clear();
      std::stringstream ss(argv[++i]);
      for (std::string t; std::getline(ss, t, ',');) rates.push_back(std::stod(t));
    } else if (a == "--target" && i + 1 < argc) target = std::stod(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc) repeat = std::max(1, std::stoi(argv[++i]));
    else if (a == "--no-positions") positions = false;
    else if (a == "--contexts" && i + 1 < argc) {
      const std::string m = argv[++i];
      contexts = m == "parent" ? awc::ContextModel::Parent
                 : m == "axis" ? awc::ContextModel::AxisAndLevel
                               : awc::ContextModel::Single;
    }
    else return usage(a == "--help" ? 0 : 2);
  }
  try {
    const awc_testing::Series s = awc_testing::loadPvdSeries(pvd);
    const int64_t V = s.numPoints;
    const size_t F = s.frames.size();
    std::ostringstream js;
    js << "{\"dataset\": " << quoted(s.name) << ", \"vertices\": " << V << ", \"frames\": " << F
       << ", \"threads\": " << omp_get_max_threads() << ", \"runs\": [";
    bool first = true;
    for (Config c : configs(rates, target)) {
      c.options.contexts = contexts;
      const std::string path = work + "/" + c.tag + ".awc";
      auto t0 = Clock::now();
      awc::Encoder e;
      e.open(path, s.frames[0].data(), V, s.cells, c.options);
      for (size_t f = 0; f < F; ++f) e.addFrame(s.times[f], s.frames[f].data());
      const awc::EncoderStats stats = e.finish();
      const double encodeS = since(t0);

      t0 = Clock::now();
      awc::Decoder dec;
      dec.open(path);
      dec.cells();
      const double initMs = 1e3 * since(t0);
      awc::DecodedFrame fr;
      std::vector<double> times;
      std::vector<float> out(positions ? F * size_t(V) * 3 : 0);
      // Each pass on a decoder just opened: a second pass on the same one
      // would find every frame among its kept references (64 MB of them,
      // Decoder::setReferenceMemory) and time synthesis alone.
      for (int pass = 0; pass < repeat; ++pass) {
        if (pass > 0) {
          dec.open(path);
          dec.cells();
        }
        for (size_t f = 0; f < F; ++f) {
          const auto t = Clock::now();
          dec.frame(int64_t(f), {}, fr);
          times.push_back(since(t));
          if (pass == 0 && positions)
            for (size_t k = 0; k < 3 * size_t(V); ++k) out[f * 3 * size_t(V) + k] = float(fr.positions[k]);
        }
      }
      double total = 0;
      for (double t : times) total += t;
      const double decodeMs = 1e3 * total / double(times.size());
      if (positions) {
        std::ofstream pf(work + "/" + c.tag + ".f32", std::ios::binary);
        pf.write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size() * sizeof(float)));
        if (!pf) throw awc::Error("cannot write " + work + "/" + c.tag + ".f32");
      }
      const double bpvf = 8.0 * double(stats.fileBytes) / (double(V) * double(F));
      std::cerr << s.name << " " << c.tag << ": " << fmt("%.3f", bpvf) << " bpvf, encode "
                << fmt("%.1f", double(F) / encodeS) << " fps, init " << fmt("%.2f", initMs) << " ms, decode "
                << fmt("%.3f", decodeMs) << " ms/frame\n";
      js << (first ? "\n" : ",\n") << " {\"tag\": " << quoted(c.tag) << ", \"mode\": " << quoted(c.mode)
         << ", \"weights\": " << quoted(c.weights) << ", \"setting\": " << quoted(c.setting)
         << ", \"rate\": " << c.rate << ", \"bytes\": " << stats.fileBytes << ", \"static_bytes\": "
         << stats.staticBytes << ", \"bpvf\": " << bpvf << ", \"encode_fps\": " << double(F) / encodeS
         << ", \"decoder_init_ms\": " << initMs << ", \"decode_ms\": " << decodeMs
         << ", \"decode_mvs\": " << double(V) / (decodeMs * 1e3) << ", \"positions\": "
         << quoted(positions ? c.tag + ".f32" : "") << "}";
      first = false;
      std::remove(path.c_str());
    }
    js << "\n]}\n";
    std::ofstream jf(work + "/awc.json");
    jf << js.str();
    if (!jf) throw awc::Error("cannot write " + work + "/awc.json");
  } catch (const std::exception& e) {
    std::cerr << "awc_series_benchmark: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
