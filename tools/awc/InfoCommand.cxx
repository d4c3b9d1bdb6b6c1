// awc info: what an .awc file holds, from its header and frame index.
//
// Unlike encode and decode this reads the file through awc::Decoder
// directly: the per-frame table (types, stored and reference rates) is
// codec metadata that vtkAWCReader has no reason to expose per frame.
#include "Cli.h"

#include "awc/Decoder.h"
#include "awc/Error.h"

#include <cstdio>
#include <string>
#include <vector>

namespace awc_cli {

const char* const kInfoHelp =
  "usage: awc info IN.awc [options]\n"
  "\n"
  "Prints the point, cell and frame counts, the time values, the encoder\n"
  "options, the static arrays, the overall rate and compression ratio (against\n"
  "float32 xyz per vertex per frame), and a table with one row per frame: time,\n"
  "type (I/P), stored and reference geometry bits per vertex.  Reads only the\n"
  "header and index (and the static part for the array list).\n"
  "\n"
  "  --bounds      also decode every frame at full budget and list the error\n"
  "                bounds the encoder recorded (relative RMSE and max error,\n"
  "                fractions of the diagonal; KG error, percent)\n"
  "  --no-frames   leave out the per-frame table\n"
  "  -h, --help    this text\n";

namespace {

const char* rateText(const awc::EncoderOptions& o, char* buffer, size_t size) {
  switch (o.rateMode) {
  case awc::RateMode::FixedBitsPerVertex: std::snprintf(buffer, size, "%g bits per vertex", o.bitsPerVertex); break;
  case awc::RateMode::RelativeRmse: std::snprintf(buffer, size, "relative RMSE <= %g", o.targetError); break;
  case awc::RateMode::KGError: std::snprintf(buffer, size, "KG error <= %g %%", o.targetError); break;
  case awc::RateMode::MaxError: std::snprintf(buffer, size, "relative max error <= %g", o.targetError); break;
  }
  return buffer;
}

const char* typeName(awc::ValueType t) {
  static const char* const names[] = {"Int8",   "UInt8",  "Int16",  "UInt16",  "Int32",
                                      "UInt32", "Int64",  "UInt64", "Float32", "Float64"};
  return unsigned(t) < 10 ? names[unsigned(t)] : "?";
}

} // namespace

int infoCommand(const std::vector<std::string>& args) {
  std::vector<std::string> positional;
  bool bounds = false, frames = true;
  for (const std::string& a : args) {
    if (a == "-h" || a == "--help") {
      std::fputs(kInfoHelp, stdout);
      return kOk;
    } else if (a == "--bounds") {
      bounds = true;
    } else if (a == "--no-frames") {
      frames = false;
    } else if (!a.empty() && a[0] == '-') {
      return usageError("info", "unknown option " + a);
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 1) {
    return usageError("info", "needs IN.awc");
  }

  try {
    awc::Decoder d;
    d.open(positional[0]);
    const int64_t n = d.numFrames(), V = d.numPoints();
    const std::vector<double>& t = d.times();
    int64_t iFrames = 0;
    for (int64_t i = 0; i < n; ++i) {
      iFrames += d.frameType(i) == 'I';
    }
    const awc::EncoderOptions& o = d.options();
    char rate[128];
    std::printf("file           %s (%llu bytes)\n", positional[0].c_str(), (unsigned long long)d.fileBytes());
    std::printf("frames         %lld (t = %g .. %g), %lld I + %lld P\n", (long long)n, t.front(), t.back(),
                (long long)iFrames, (long long)(n - iFrames));
    std::printf("points         %lld\ncells          %lld\n", (long long)V, (long long)d.numCells());
    std::printf("diagonal       %g (of the first frame's bounding box)\n", d.diagonal());
    std::printf("rate           %s\n", rateText(o, rate, sizeof rate));
    if (o.frameMode == awc::FrameMode::IOnly) {
      std::printf("frames mode    I-frames only\n");
    } else {
      std::printf("frames mode    P-frames, keyframe interval %d, reference %s\n", o.keyframeInterval,
                  o.referenceBitsPerVertex > 0 ? (std::to_string(o.referenceBitsPerVertex) + " bits per vertex").c_str()
                                               : "full stored frame");
    }
    std::printf("predictor      %s, parametric bits %d\n",
                o.weights == awc::PredictorWeights::Anisotropic ? "anisotropic" : "isotropic", o.parametricBits);
    const auto& arrays = d.staticArrays();
    std::printf("static arrays  %zu\n", arrays.size());
    for (const awc::DataArray& a : arrays) {
      std::printf("  %-24s %s %s x %d\n", a.name.c_str(), a.association == awc::Association::Point ? "point" : "cell",
                  typeName(a.type), a.components);
    }
    const double raw = 12.0 * double(V) * double(n);
    std::printf("overall        %.3f bits per vertex per frame (whole file); float32 xyz: %.0f bytes, ratio %.1f:1\n",
                8.0 * double(d.fileBytes()) / (double(V) * double(n)), raw, raw / double(d.fileBytes()));
    if (!frames) {
      return kOk;
    }
    std::printf("\n%6s %14s %4s %11s %14s", "frame", "time", "type", "stored bpv", "reference bpv");
    if (bounds) {
      std::printf(" %12s %12s %10s %7s", "rmse bound", "max bound", "KG %", "arrays");
    }
    std::printf("\n");
    awc::DecodedFrame f;
    for (int64_t i = 0; i < n; ++i) {
      std::printf("%6lld %14.6g %4c %11.3f %14.3f", (long long)i, t[size_t(i)], d.frameType(i),
                  d.storedBitsPerVertex(i), d.referenceBitsPerVertex(i));
      if (bounds) {
        d.frame(i, awc::Budget{}, f);
        std::printf(" %12.4e %12.4e %10.4f %7zu", f.rmseBound, f.maxErrorBound, f.kgBound, f.arrays.size());
      }
      std::printf("\n");
    }
  } catch (const awc::Error& e) {
    std::fprintf(stderr, "awc: error: %s\n", e.what());
    return kFailed;
  }
  return kOk;
}

} // namespace awc_cli
