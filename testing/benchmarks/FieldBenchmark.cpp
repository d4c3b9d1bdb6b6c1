// Field benchmark: AWC's point and cell array coding on one .pvd series, for
// fields_benchmark.py, which puts it beside SZ3, ZFP, fpzip and zstd
// (fields_peers.py) at the same guaranteed max error.
//
// For every floating-point array of the series (and, with
// --velocity-from-positions, a velocity by central differences of the
// positions) and every relative bound r, the absolute bound is
// eps = r x (max - min over all values of the array in the whole series), as
// the peers get it (all components together).  One .awc file per bound holds every array at
// abs-max:eps (geometry at 4 bits per vertex, not counted); per array:
//   bits_per_value  its stored bytes plus its index entries, per value
//   max_error, rmse measured here on every value of every frame, after
//                   decoding (Decoder::arrays: the array alone)
//   encode_mvals    values per second of the encode, the geometry-only
//                   encode of the same series subtracted, shared among the
//                   arrays by their value counts
//   decode_mvals    values per second of Decoder::arrays with only this
//                   array selected, sequential playback, median of passes
// Prints one JSON object {"rows": [...]} with the rows of fields_peers.py's
// schema (method "AWC" with P-frames, "AWC I-only" with I-frames).
//
//   awc_field_benchmark IN.pvd --dataset NAME [--rel 1e-3,1e-4]
//                       [--velocity-from-positions] [--repeat N] [--frames F]
#include "ArrayFixtures.h"
#include "BenchmarkSupport.h"
#include "PvdSeries.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace {

using awc_bench::Clock;
using awc_bench::since;

using awc_test::asDoubles;

// Central differences of the positions (one-sided at the ends), float32.
std::vector<awc::DataArray> velocityFromPositions(const awc_testing::Series& s) {
  std::vector<awc::DataArray> out;
  const size_t F = s.frames.size(), n = 3 * size_t(s.numPoints);
  for (size_t f = 0; f < F; ++f) {
    const size_t a = f == 0 ? 0 : f - 1, b = f + 1 == F ? f : f + 1;
    const double dt = s.times[b] - s.times[a];
    std::vector<float> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = float(dt > 0 ? (s.frames[b][i] - s.frames[a][i]) / dt : 0.0);
    awc::DataArray d{"VelocityFromPositions", awc::Association::Point, awc::ValueType::Float32, 3, s.numPoints, {}};
    d.bytes.assign(reinterpret_cast<uint8_t*>(v.data()), reinterpret_cast<uint8_t*>(v.data() + n));
    out.push_back(std::move(d));
  }
  return out;
}

std::string jsonNumber(double x) {
  if (!std::isfinite(x)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

double encodeSeconds(const awc_testing::Series& s, const std::string& path, const awc::EncoderOptions& o,
                     const std::vector<awc::FieldInfo>& fields, bool withArrays, awc::EncoderStats* stats) {
  const auto t0 = Clock::now();
  awc::Encoder e;
  e.open(path, s.frames[0].data(), s.numPoints, s.cells, o, withArrays ? fields : std::vector<awc::FieldInfo>{});
  for (size_t f = 0; f < s.frames.size(); ++f)
    e.addFrame(s.times[f], s.frames[f].data(), withArrays ? s.arrays[f] : std::vector<awc::DataArray>{});
  const awc::EncoderStats st = e.finish();
  if (stats) *stats = st;
  return since(t0);
}

} // namespace

int main(int argc, char** argv) {
  std::string in, dataset;
  std::vector<double> rels = {1e-3, 1e-4};
  bool velocity = false;
  int repeat = 3, frames = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw awc::Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--dataset") dataset = next();
    else if (a == "--rel") {
      rels.clear();
      std::stringstream ss(next());
      for (std::string x; std::getline(ss, x, ',');) rels.push_back(std::stod(x));
    } else if (a == "--velocity-from-positions") velocity = true;
    else if (a == "--repeat") repeat = std::max(1, std::stoi(next()));
    else if (a == "--frames") frames = std::stoi(next());
    else if (in.empty()) in = a;
    else {
      std::fprintf(stderr, "usage: awc_field_benchmark IN.pvd --dataset NAME [--rel 1e-3,1e-4] "
                           "[--velocity-from-positions] [--repeat N] [--frames F]\n");
      return 2;
    }
  }
  try {
    awc_testing::Series s = awc_testing::loadPvdSeries(in, frames, true);
    if (dataset.empty()) dataset = s.name;
    // Only floating-point arrays are compared (integer ones stay exact).
    for (auto& frameArrays : s.arrays)
      frameArrays.erase(std::remove_if(frameArrays.begin(), frameArrays.end(),
                                       [](const awc::DataArray& a) { return !awc::isFloatingPoint(a.type); }),
                        frameArrays.end());
    if (velocity) {
      const auto v = velocityFromPositions(s);
      for (size_t f = 0; f < s.frames.size(); ++f) s.arrays[f].push_back(v[f]);
    }
    std::vector<awc::FieldInfo> fields;
    for (const awc::DataArray& a : s.arrays[0]) fields.push_back(awc::fieldInfoOf(a));
    if (fields.empty()) throw awc::Error(in + ": no floating-point arrays");
    const size_t F = s.frames.size();

    // Whole-series range of each array, over all its values (components
    // together), for the bound: the peers' convention (fields_peers.py).
    std::vector<double> range(fields.size(), 0);
    for (size_t k = 0; k < fields.size(); ++k) {
      double lo = INFINITY, hi = -INFINITY;
      for (size_t f = 0; f < F; ++f)
        for (double v : asDoubles(s.arrays[f][k])) lo = std::min(lo, v), hi = std::max(hi, v);
      range[k] = hi > lo ? hi - lo : 0.0;
    }

    const std::string path = "/tmp/awc-field-benchmark-" + std::to_string(::getpid()) + ".awc";
    std::vector<std::string> rows;
    for (const bool iOnly : {false, true})
      for (double rel : rels) {
        awc::EncoderOptions o;
        o.frameMode = iOnly ? awc::FrameMode::IOnly : awc::FrameMode::PFrames;
        std::vector<double> eps(fields.size());
        for (size_t k = 0; k < fields.size(); ++k) {
          eps[k] = rel * range[k];
          o.arrayCodings.push_back({fields[k].name, fields[k].association, false,
                                    eps[k] > 0 ? awc::FieldCoding{awc::FieldMode::AbsoluteMax, eps[k]}
                                               : awc::FieldCoding{awc::FieldMode::Lossless, 0}});
        }
        // The faster of two runs each: the arrays' share is a difference.
        const double geometryOnly = std::min(encodeSeconds(s, path, o, fields, false, nullptr),
                                             encodeSeconds(s, path, o, fields, false, nullptr));
        awc::EncoderStats stats;
        const double withArrays = std::min(encodeSeconds(s, path, o, fields, true, &stats),
                                           encodeSeconds(s, path, o, fields, true, &stats));
        double totalValues = 0;
        std::vector<double> values(fields.size());
        for (size_t k = 0; k < fields.size(); ++k) {
          values[k] = double(s.arrays[0][k].tuples) * fields[k].components * double(F);
          totalValues += values[k];
        }
        const double arraySeconds = withArrays - geometryOnly;  // <= 0: not measurable here (null)

        awc::Decoder d;
        d.open(path);
        for (size_t k = 0; k < fields.size(); ++k) {
          std::vector<bool> sel(fields.size(), false);
          sel[k] = true;
          d.setFieldSelection(sel);
          // Errors on every value of every frame.
          double maxErr = 0, se = 0;
          awc::DecodedFrame out;
          for (size_t f = 0; f < F; ++f) {
            d.arrays(int64_t(f), out);
            const std::vector<double> x = asDoubles(s.arrays[f][k]), y = asDoubles(out.arrays[0]);
            for (size_t i = 0; i < x.size(); ++i) {
              const double e = std::fabs(x[i] - y[i]);
              maxErr = std::max(maxErr, e);
              se += e * e;
            }
          }
          std::vector<double> passes;
          for (int r = 0; r < repeat; ++r) {
            awc::Decoder fresh;
            fresh.open(path);
            fresh.setFieldSelection(sel);
            fresh.arrays(0, out);  // static part and first frame outside the timing
            const auto t0 = Clock::now();
            for (size_t f = 1; f < F; ++f) fresh.arrays(int64_t(f), out);
            passes.push_back(since(t0));
          }
          std::sort(passes.begin(), passes.end());
          const double decodeSeconds = std::max(1e-9, passes[passes.size() / 2]);
          // Index bytes of this array: kind, size, CRC and (lossy) scale and bounds.
          uint64_t indexBytes = 0;
          for (size_t f = 0; f < F; ++f) {
            const awc::FieldReport r = d.storedField(int64_t(f), k);
            uint64_t v = r.bytesStored, varint = 1;
            while (v >= 0x80) v >>= 7, ++varint;
            indexBytes += r.kind == 'U' ? 1 : r.kind == 'L' ? 5 + varint : 25 + varint;
          }
          const awc::EncodedFieldStats& fs = stats.fields[k];
          std::ostringstream row;
          row << "{\"dataset\": \"" << dataset << "\", \"array\": \"" << fields[k].name << "\", \"association\": \""
              << (fields[k].association == awc::Association::Point ? "point" : "cell")
              << "\", \"components\": " << fields[k].components << ", \"rel\": " << jsonNumber(rel)
              << ", \"eps\": " << jsonNumber(eps[k]) << ", \"method\": \"" << (iOnly ? "AWC I-only" : "AWC")
              << "\", \"scope\": \"series\", \"bits_per_value\": "
              << jsonNumber(8.0 * double(fs.bytes + indexBytes) / values[k]) << ", \"max_error\": " << jsonNumber(maxErr)
              << ", \"rmse\": " << jsonNumber(std::sqrt(se / values[k])) << ", \"meets_bound\": "
              << (maxErr <= eps[k] ? "true" : "false") << ", \"encode_mvals\": "
              << jsonNumber(arraySeconds > 0 ? totalValues / arraySeconds / 1e6 : NAN) << ", \"decode_mvals\": "
              << jsonNumber(values[k] * double(F - 1) / double(F) / decodeSeconds / 1e6) << ", \"note\": \""
              << fs.lossyFrames << " lossy, " << fs.losslessFrames << " lossless, " << fs.unchangedFrames
              << " unchanged frames; index " << indexBytes << " B included; encode time shared by all arrays\"}";
          rows.push_back(row.str());
        }
      }
    std::remove(path.c_str());
    std::printf("{\"rows\": [\n");
    for (size_t i = 0; i < rows.size(); ++i) std::printf("  %s%s\n", rows[i].c_str(), i + 1 < rows.size() ? "," : "");
    std::printf("]}\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "awc_field_benchmark: %s\n", e.what());
    return 1;
  }
  return 0;
}
