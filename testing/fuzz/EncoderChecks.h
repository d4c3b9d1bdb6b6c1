// The encoder fuzzer's checks (EncoderFuzzer.cpp): failing with a message,
// the codec's frame errors measured independently, and one decoded array
// against what the encoder was given.
#pragma once

#include "ArrayFixtures.h"

#include "awc/Decoder.h"
#include "awc/FieldCoding.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace awc_fuzz {

[[noreturn]] inline void fail(const char* format, ...) {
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
inline Measured measure(const double* x, const double* y, int64_t V) {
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
inline double spreadOf(const double* X, int64_t V) {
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
inline bool within(double measured, double bound) { return measured <= bound * (1 + kRel) + kAbs; }

// The largest range of one component over its finite values, as a
// one-component series (frameRange(finiteOnly(v, k), 1) is then at most
// the largest per-component range of the finite values).
inline std::vector<double> finiteOnly(const std::vector<double>& v, int k) {
  std::vector<double> widest;
  double best = -1;
  for (int a = 0; a < k; ++a) {
    std::vector<double> c;
    for (size_t i = size_t(a); i < v.size(); i += size_t(k))
      if (std::isfinite(v[i])) c.push_back(v[i]);
    if (c.empty()) continue;
    const auto [lo, hi] = std::minmax_element(c.begin(), c.end());
    if (*hi - *lo > best) best = *hi - *lo, widest = c;
  }
  return widest;
}

inline double frameRange(const std::vector<double>& v, int k) {
  double r = 0;
  for (int a = 0; a < k; ++a) {
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = size_t(a); i < v.size(); i += size_t(k)) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    if (hi >= lo) r = std::max(r, hi - lo);
  }
  return r;
}

inline bool allFinite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// One decoded array of frame f against what the encoder was given.
// blocked: a file of spatial blocks, where each block codes its share of
// the array on its own: a block whose share is not all finite keeps it
// exactly while another's is lossy, so a lossy report may come with
// non-finite values, which must then come back bit for bit.
inline void checkArray(const awc::FieldInfo& info, const awc::DataArray& orig, const awc::DataArray& dec,
                const awc::FieldReport& rep, double range, size_t f, bool blocked = false) {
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
  if (!blocked)
    CHECK(allFinite(x), "frame %zu, array '%s': values not all finite but coded lossily ('%c')", f, name, rep.kind);
  CHECK(std::isfinite(rep.maxErrorBound) && rep.maxErrorBound >= 0,
        "frame %zu, array '%s': no finite error bound at the full budget (%g)", f, name, rep.maxErrorBound);
  double maxErr = 0, se = 0;
  const size_t valueBytes = size_t(awc::valueTypeSize(info.type));
  for (size_t i = 0; i < x.size(); ++i) {
    if (blocked && !std::isfinite(x[i])) {
      CHECK(std::memcmp(orig.bytes.data() + i * valueBytes, dec.bytes.data() + i * valueBytes, valueBytes) == 0,
            "frame %zu, array '%s': non-finite value %zu not kept exactly in a blocked file", f, name, i);
      continue;
    }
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

// A bounding-box diagonal, as the encoder computes a segment's from its
// first frame (1 where it is 0: the encoder refuses such a frame).
inline double diagonalOf(const std::vector<double>& X) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, d2 = 0;
  for (size_t i = 0; i + 2 < X.size(); i += 3)
    for (size_t k = 0; k < 3; ++k) lo[k] = std::min(lo[k], X[i + k]), hi[k] = std::max(hi[k], X[i + k]);
  for (int k = 0; k < 3; ++k) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return d2 > 0 ? std::sqrt(d2) : 1.0;
}

} // namespace awc_fuzz
