// libFuzzer target on the encoder's input: fuzz bytes -> a small mesh time
// series (EncoderInput.h: cells valid and invalid, coordinates huge, tiny,
// equal or not finite, times, options and arrays valid and invalid) ->
// awc::Encoder open / addFrame / finish.  The property:
//  - the encoder throws awc::Error with a message, and leaves no file; or
//  - the file decodes with awc::Decoder, and every frame keeps the
//    encoder's promises: positions finite, within the rate mode's target
//    (MaxError: max vertex error / diagonal <= target; RelativeRmse and
//    KGError: the RMSE or KG error; FixedBitsPerVertex: the byte budget),
//    within the decoder's reported bounds at error-target budgets, the same
//    in random access as in playback; lossless arrays bit-exact, lossy ones
//    within their coding's bound.
// Anything else -- another exception, a sanitizer report, a broken bound --
// aborts with a message that says what failed.
#include "ArrayFixtures.h"
#include "EncoderInput.h"

#include "awc/Decoder.h"
#include "awc/Encoder.h"
#include "awc/Error.h"

#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <typeinfo>
#include <vector>

namespace fs = std::filesystem;
using namespace awc_fuzz;

namespace {

std::string gDir;

[[noreturn]] void fail(const char* format, ...) {
  std::fprintf(stderr, "\n*** AWC encoder fuzzer: ");
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fprintf(stderr, "\n");
  std::fflush(stderr);
  std::abort();
}

#define CHECK(cond, ...)           \
  do {                             \
    if (!(cond)) fail(__VA_ARGS__); \
  } while (0)

// The codec's frame error (awc/Metrics.h), measured independently.
struct Measured {
  double rmse = 0, maxError = 0;
};
Measured measure(const double* x, const double* y, int64_t V) {
  Measured e;
  double se = 0, mx = 0;
  for (int64_t v = 0; v < V; ++v) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = x[3 * v + k] - y[3 * v + k];
      d2 += d * d;
    }
    se += d2;
    mx = std::max(mx, d2);
  }
  e.rmse = V > 0 ? std::sqrt(se / double(V)) : 0;
  e.maxError = std::sqrt(mx);
  return e;
}

// What the encoder's KG target is measured against (as it computes it).
double spreadOf(const double* X, int64_t V) {
  double c[3] = {0, 0, 0}, sp = 0;
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) c[k] += X[3 * v + k] / double(V);
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k) sp += (X[3 * v + k] - c[k]) * (X[3 * v + k] - c[k]);
  return double(float(std::sqrt(sp / double(V))));
}

// Truncation-table errors are stored as float32 (the stored frame's, rounded
// to nearest) or rounded up to bfloat16: a relative slack of float32's
// rounding and an absolute one below float32's smallest denormal.
constexpr double kRel = 1e-6, kAbs = 1e-44;
bool within(double measured, double bound) { return measured <= bound * (1 + kRel) + kAbs; }

double frameRange(const std::vector<double>& v, int k) {
  double r = 0;
  for (int a = 0; a < k; ++a) {
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = size_t(a); i < v.size(); i += size_t(k)) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    if (hi >= lo) r = std::max(r, hi - lo);
  }
  return r;
}

bool allFinite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// One decoded array of frame f against what the encoder was given.
void checkArray(const awc::FieldInfo& info, const awc::DataArray& orig, const awc::DataArray& dec,
                const awc::FieldReport& rep, double range, size_t f) {
  const char* name = info.name.c_str();
  CHECK(dec.name == orig.name && dec.association == orig.association && dec.type == orig.type &&
            dec.components == orig.components && dec.tuples == orig.tuples,
        "frame %zu, array '%s': decoded shape differs", f, name);
  CHECK(dec.bytes.size() == orig.bytes.size(), "frame %zu, array '%s': %zu bytes decoded, %zu given", f, name,
        dec.bytes.size(), orig.bytes.size());
  const bool lossless = !awc::isFloatingPoint(info.type) || info.coding.mode == awc::FieldMode::Lossless;
  if (lossless) CHECK(rep.kind == 'L', "frame %zu, lossless array '%s' reported kind '%c'", f, name, rep.kind);
  if (lossless || rep.kind == 'L') {
    CHECK(dec.bytes == orig.bytes, "frame %zu, array '%s' (kind 'L', type %d): not bit-exact", f, name, int(info.type));
    return;
  }
  const std::vector<double> x = awc_test::asDoubles(orig), y = awc_test::asDoubles(dec);
  CHECK(allFinite(x), "frame %zu, array '%s': values not all finite but coded lossily ('%c')", f, name, rep.kind);
  CHECK(std::isfinite(rep.maxErrorBound) && rep.maxErrorBound >= 0,
        "frame %zu, array '%s': no finite error bound at the full budget (%g)", f, name, rep.maxErrorBound);
  double maxErr = 0, se = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    CHECK(std::isfinite(y[i]), "frame %zu, array '%s': value %zu decoded as %g", f, name, i, y[i]);
    const double d = std::fabs(x[i] - y[i]);
    CHECK(d <= rep.maxErrorBound, "frame %zu, array '%s' ('%c', %s): value %zu off by %.17g > reported bound %.17g",
          f, name, rep.kind, awc::formatFieldCoding(info.coding).c_str(), i, d, rep.maxErrorBound);
    maxErr = std::max(maxErr, d);
    se += d * d;
  }
  const double rmse = x.empty() ? 0 : std::sqrt(se / double(x.size()));
  const double t = info.coding.target;
  const std::string coding = awc::formatFieldCoding(info.coding);
  switch (info.coding.mode) {
  case awc::FieldMode::AbsoluteMax:
    CHECK(maxErr <= t, "frame %zu, array '%s' (%s): max error %.17g > target", f, name, coding.c_str(), maxErr);
    break;
  case awc::FieldMode::RelativeMax:
    CHECK(maxErr <= t * range, "frame %zu, array '%s' (%s): max error %.17g > target x range %.17g", f, name,
          coding.c_str(), maxErr, range);
    break;
  case awc::FieldMode::RelativeRmse:
    CHECK(rmse <= t * range * (1 + 1e-9), "frame %zu, array '%s' (%s): RMSE %.17g > target x range %.17g", f, name,
          coding.c_str(), rmse, range);
    break;
  default: break;
  }
}

struct Series {
  awc::EncoderOptions options;
  Mesh mesh;
  std::vector<double> parametric;
  std::vector<awc::FieldInfo> fields;
  std::vector<double> times;
  std::vector<std::vector<double>> positions;
  std::vector<std::vector<awc::DataArray>> arrays;  // per frame, per field: the values in effect
  awc::EncoderStats stats;
};

std::string describe(const awc::EncoderOptions& o) {
  char b[256];
  std::snprintf(b, sizeof b, "rate mode %d, bpv %g, target %g, frame mode %d, keyframes %d, reference bpv %g",
                int(o.rateMode), o.bitsPerVertex, o.targetError, int(o.frameMode), o.keyframeInterval,
                o.referenceBitsPerVertex);
  return b;
}

void verify(const std::string& path, const Series& q) {
  const int64_t V = q.mesh.numPoints;
  const size_t F = q.times.size();
  const awc::EncoderOptions& o = q.options;
  const std::string opts = describe(o);
  awc::Decoder d;
  d.open(path);
  CHECK(d.numFrames() == int64_t(F), "%lld frames decoded, %zu encoded", (long long)d.numFrames(), F);
  CHECK(d.numPoints() == V && d.numCells() == q.mesh.cells.numCells(), "point or cell count differs");
  CHECK(d.times() == q.times, "time values differ");
  const awc::PolygonCells& cells = d.cells();
  CHECK(cells.offsets == q.mesh.cells.offsets && cells.connectivity == q.mesh.cells.connectivity,
        "decoded cells differ from the input cells");
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, d2 = 0;
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k)
      lo[k] = std::min(lo[k], q.parametric[size_t(3 * v + k)]), hi[k] = std::max(hi[k], q.parametric[size_t(3 * v + k)]);
  for (int k = 0; k < 3; ++k) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  const double diag = d2 > 0 ? std::sqrt(d2) : 1.0;
  CHECK(d.diagonal() == diag, "diagonal %.17g, expected %.17g", d.diagonal(), diag);
  CHECK(d.fields().size() == q.fields.size(), "field count differs");
  for (size_t k = 0; k < q.fields.size(); ++k) {
    const awc::FieldInfo& a = d.fields()[k];
    const awc::FieldInfo& b = q.fields[k];
    CHECK(a.name == b.name && a.association == b.association && a.type == b.type && a.components == b.components,
          "field %zu's declaration differs", k);
    CHECK(a.coding == awc::codingFor(o, b), "field '%s': coding %s, options say %s", b.name.c_str(),
          awc::formatFieldCoding(a.coding).c_str(), awc::formatFieldCoding(awc::codingFor(o, b)).c_str());
  }
  CHECK(q.stats.frames.size() == F, "encoder stats: %zu frames", q.stats.frames.size());

  // Playback at the full budget: the rate mode's promise, the reported
  // bound, the arrays.
  std::vector<awc::DecodedFrame> full(F);
  std::vector<double> range(q.fields.size(), 0.0);
  for (size_t f = 0; f < F; ++f) {
    awc::DecodedFrame& fr = full[f];
    d.frame(int64_t(f), awc::Budget{}, fr);
    const std::vector<double>& X = q.positions[f];
    CHECK(fr.positions.size() == X.size(), "frame %zu: %zu coordinates", f, fr.positions.size());
    for (double x : fr.positions) CHECK(std::isfinite(x), "frame %zu: a decoded coordinate is %g", f, x);
    CHECK(fr.time == q.times[f], "frame %zu: time differs", f);
    CHECK(!fr.drift, "frame %zu: drift at the full budget", f);
    const Measured e = measure(X.data(), fr.positions.data(), V);
    CHECK(within(e.maxError, fr.maxErrorBound * diag),
          "frame %zu (%c): max error %.17g / diagonal = %.17g above the reported bound %.17g (%s)", f,
          d.frameType(int64_t(f)), e.maxError, e.maxError / diag, fr.maxErrorBound, opts.c_str());
    CHECK(within(e.rmse, fr.rmseBound * diag), "frame %zu: RMSE %.17g / diagonal above the reported bound %.17g (%s)",
          f, e.rmse / diag, fr.rmseBound, opts.c_str());
    CHECK(within(e.maxError, q.stats.frames[f].maxError * diag),
          "frame %zu: max error %.17g / diagonal above the encoder's stats %.17g", f, e.maxError / diag,
          q.stats.frames[f].maxError);
    const double t = o.targetError;
    switch (o.rateMode) {
    case awc::RateMode::MaxError:
      CHECK(within(e.maxError, t * diag), "frame %zu (%c): max error / diagonal %.17g > target %.17g (%s)", f,
            d.frameType(int64_t(f)), e.maxError / diag, t, opts.c_str());
      break;
    case awc::RateMode::RelativeRmse:
      CHECK(within(e.rmse, t * diag), "frame %zu: RMSE / diagonal %.17g > target %.17g (%s)", f, e.rmse / diag, t,
            opts.c_str());
      break;
    case awc::RateMode::KGError: {
      const double spread = spreadOf(X.data(), V);
      if (spread > 0)
        CHECK(within(100.0 * e.rmse / spread, t), "frame %zu: KG error %.17g > target %.17g (%s)", f,
              100.0 * e.rmse / spread, t, opts.c_str());
      else
        CHECK(e.rmse == 0, "frame %zu: zero spread but RMSE %.17g (KG target %g)", f, e.rmse, t);
      break;
    }
    case awc::RateMode::FixedBitsPerVertex: {
      const double budget = std::max(1.0, std::floor(o.bitsPerVertex * double(V) / 8.0));
      CHECK(double(q.stats.frames[f].geometryBytes) <= budget, "frame %zu: %u geometry bytes, budget %g", f,
            q.stats.frames[f].geometryBytes, budget);
      break;
    }
    }
    // Arrays.
    CHECK(fr.arrays.size() == q.fields.size() && fr.fieldReports.size() == q.fields.size(),
          "frame %zu: %zu arrays decoded", f, fr.arrays.size());
    for (size_t k = 0; k < q.fields.size(); ++k) {
      const awc::DataArray& orig = q.arrays[f][k];
      if (awc::isFloatingPoint(orig.type)) {
        const std::vector<double> x = awc_test::asDoubles(orig);
        if (allFinite(x)) range[k] = std::max(range[k], frameRange(x, orig.components));
      }
      checkArray(d.fields()[k], orig, fr.arrays[k], fr.fieldReports[k], range[k], f);
    }
  }

  // Error-target budgets: the reported bounds hold (the chain is read at the
  // reference cut, so there is no drift).
  const double maxTarget = o.rateMode == awc::RateMode::MaxError ? o.targetError : 1e-3;
  for (const awc::Budget& b : {awc::Budget{awc::Budget::MaxError, maxTarget}, awc::Budget{awc::Budget::RelativeRmse, 1e-3}}) {
    for (size_t f = 0; f < F; ++f) {
      const awc::DecodedFrame fr = d.frame(int64_t(f), b);
      for (double x : fr.positions) CHECK(std::isfinite(x), "frame %zu at budget %d/%g: coordinate %g", f, int(b.kind), b.value, x);
      CHECK(!fr.drift, "frame %zu: drift at error budget %d/%g", f, int(b.kind), b.value);
      const Measured e = measure(q.positions[f].data(), fr.positions.data(), V);
      CHECK(within(e.maxError, fr.maxErrorBound * diag),
            "frame %zu (%c) at budget %d/%g: max error / diagonal %.17g above the reported bound %.17g (%u bytes; %s)",
            f, d.frameType(int64_t(f)), int(b.kind), b.value, e.maxError / diag, fr.maxErrorBound, fr.bytesUsed,
            opts.c_str());
      CHECK(within(e.rmse, fr.rmseBound * diag),
            "frame %zu at budget %d/%g: RMSE / diagonal %.17g above the reported bound %.17g (%s)", f, int(b.kind),
            b.value, e.rmse / diag, fr.rmseBound, opts.c_str());
    }
  }
  // A low bit budget: only that it decodes to finite positions.
  for (size_t f = 0; f < F; ++f) {
    const awc::DecodedFrame fr = d.frame(int64_t(f), awc::Budget{awc::Budget::BitsPerVertex, 1.0});
    for (double x : fr.positions) CHECK(std::isfinite(x), "frame %zu at 1 bpv: coordinate %g", f, x);
  }

  // Random access (a fresh decoder, frames backwards) gives playback's bytes.
  awc::Decoder r;
  r.open(path);
  for (size_t f = F; f-- > 0;) {
    const awc::DecodedFrame fr = r.frame(int64_t(f));
    CHECK(fr.positions == full[f].positions, "frame %zu: random access decodes other positions than playback", f);
    for (size_t k = 0; k < fr.arrays.size(); ++k)
      CHECK(fr.arrays[k] == full[f].arrays[k], "frame %zu: random access decodes array %zu differently", f, k);
  }
}

bool dirEmpty() { return fs::is_empty(gDir); }

void clearDir() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(gDir, ec)) fs::remove_all(e.path(), ec);
}

std::string listDir() {
  std::string s;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(gDir, ec)) s += " " + e.path().filename().string();
  return s;
}

void run(const Spec& s) {
  Series q;
  q.options = options(s);
  arrayCodings(s, q.options);
  q.mesh = mesh(s);
  q.parametric = q.mesh.points;
  applyCoords(s.coords, q.parametric);
  tame(q.parametric);
  for (size_t k = 0; k < s.arrays.size(); ++k) q.fields.push_back(arrayInfo(s, k));
  const std::vector<double> times = awc_fuzz::times(s);
  const std::string path = gDir + "/series.awc";
  bool done = false;
  {
    awc::Encoder e;
    try {
      e.open(path, q.parametric.data(), q.mesh.numPoints, q.mesh.cells, q.options, q.fields);
      std::vector<awc::DataArray> current(q.fields.size());
      for (size_t f = 0; f < s.frames.size(); ++f) {
        std::vector<double> pos = framePositions(s, q.mesh, f);
        const std::vector<awc::DataArray> arrays = frameArrays(s, f, q.mesh, pos);
        e.addFrame(times[f], pos.data(), arrays);
        // Accepted: every array is a declared one, given once.
        for (const awc::DataArray& a : arrays)
          for (size_t k = 0; k < q.fields.size(); ++k)
            if (q.fields[k].name == a.name && q.fields[k].association == a.association) current[k] = a;
        q.times.push_back(times[f]);
        q.positions.push_back(std::move(pos));
        q.arrays.push_back(current);
      }
      q.stats = e.finish();
      done = true;
      if (s.misuse % 8 == 7) {  // calls after finish() are refused
        bool refused = false;
        try {
          e.addFrame(times.back() + 1, q.positions.back().data());
        } catch (const awc::Error& x) {
          refused = x.what()[0] != 0;
        }
        CHECK(refused, "addFrame() after finish() was not refused with a message");
        refused = false;
        try {
          e.finish();
        } catch (const awc::Error& x) {
          refused = x.what()[0] != 0;
        }
        CHECK(refused, "a second finish() was not refused with a message");
      }
    } catch (const awc::Error& x) {
      CHECK(x.what()[0] != 0, "awc::Error with an empty message");
      CHECK(!done, "an awc::Error after finish(): %s", x.what());
      if (std::getenv("AWC_FUZZ_VERBOSE")) std::fprintf(stderr, "refused: %s\n", x.what());
    } catch (const std::exception& x) {
      fail("the encoder threw %s (not awc::Error): %s", typeid(x).name(), x.what());
    } catch (...) {
      fail("the encoder threw something that is not a std::exception");
    }
  }
  if (!done) {
    CHECK(dirEmpty(), "a refused series left files behind:%s", listDir().c_str());
    return;
  }
  CHECK(fs::exists(path), "finish() succeeded but left no file (directory:%s)", listDir().c_str());
  try {
    verify(path, q);
  } catch (const awc::Error& x) {
    fail("the decoder refuses the file the encoder wrote (%s, %lld points, %lld cells, %zu frames): %s",
         describe(q.options).c_str(), (long long)q.mesh.numPoints, (long long)q.mesh.cells.numCells(),
         q.times.size(), x.what());
  } catch (const std::exception& x) {
    fail("decoding threw %s (not awc::Error): %s", typeid(x).name(), x.what());
  }
  if (std::getenv("AWC_FUZZ_VERBOSE")) std::fprintf(stderr, "verified: %zu frames, %llu bytes\n", q.times.size(), (unsigned long long)q.stats.fileBytes);
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread, and idle OpenMP threads asleep: the decoder's
  // `num_threads(2) if (...)` leaves a 2-thread request behind in LLVM's
  // libomp even when the region runs serially, and a spinning second
  // thread halves the executions per second.
  setenv("OMP_WAIT_POLICY", "passive", 0);
  setenv("KMP_BLOCKTIME", "0", 0);
  omp_set_num_threads(1);
  char tmpl[] = "/tmp/awc-encoder-fuzz-XXXXXX";
  const char* dir = ::mkdtemp(tmpl);
  if (!dir) fail("cannot create a temporary directory");
  gDir = dir;
  // The directory goes when the process ends normally.
  std::atexit([] {
    std::error_code ec;
    fs::remove_all(gDir, ec);
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Spec s = parse(data, size);
  run(s);
  clearDir();
  return 0;
}
