// The field encoder: per frame and array, the entry kind and cut that meet
// the array's bound, checked through the decoder's own reconstruction.
#include "sequence/FieldCoder.h"
#include "sequence/FieldValues.h"
#include "sequence/RateControl.h"
#include "container/FormatConstants.h"

#include "container/Crc32.h"
#include "entropy/IntegerCoder.h"
#include "entropy/StaticCodec.h"
#include "entropy/BitplaneCoder.h"
#include "awc/Error.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace awc {
namespace {

using fieldvalues::allFinite;
using fieldvalues::castTo;
using fieldvalues::fromDoubles;
using fieldvalues::toDoubles;

// Stored bounds are promises: round up, never down.
float up(double x) {
  if (!(x > 0)) return 0.0f;
  float f = float(x);
  if (double(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// The quantizer step that keeps every value within `bound` after the
// reconstruction p + q step is rounded to the array's type: half a step
// plus float32's rounding of values up to max|x| + bound (2^-24 relative),
// with 2^-12 of the bound to spare for double arithmetic.  0 where float32
// cannot resolve the bound (the caller stores the frame exactly).
double quantizerStep(double bound, const double* x, size_t n, ValueType t) {
  double largest = 0;
  for (size_t i = 0; i < n; ++i) largest = std::max(largest, std::fabs(x[i]));
  const double rounding = t == ValueType::Float32 ? std::ldexp(largest + bound, -24) : 0.0;
  return std::max(0.0, 2.0 * (bound * (1.0 - 1.0 / 4096.0) - rounding));
}

// A lossy entry's bytes and measured errors into the entry and the payload.
FieldEntry stored(FieldEntry e, const std::vector<uint8_t>& bytes, double maxErr, double rmse,
                  std::vector<uint8_t>& out) {
  e.size = uint32_t(bytes.size());
  e.maxError = up(maxErr);
  e.rmse = up(rmse);
  out.insert(out.end(), bytes.begin(), bytes.end());
  return e;
}

} // namespace

// ------------------------------------------------------------------ encoder

FieldEncoder::FieldEncoder(const FieldInfo& info, const FieldTransform* transform, int64_t tuples, Shelf* shelf,
                           FieldDecoder::Shelf* modelShelf)
    : info_(info), transform_(transform), tuples_(tuples), count_(size_t(tuples) * size_t(info.components)),
      model_(info, transform, tuples, modelShelf), shelf_(shelf) {}

bool FieldEncoder::meets(const double* x, const double* y, double bound, double& maxErr, double& rmse) const {
  double m = 0, s = 0;
  for (size_t i = 0; i < count_; ++i) {
    const double d = std::fabs(x[i] - y[i]);
    m = std::max(m, d);
    s += d * d;
  }
  maxErr = m;
  rmse = count_ ? std::sqrt(s / double(count_)) : 0.0;
  const bool rmseMode = info_.coding.mode == FieldMode::RelativeRmse;
  return info_.coding.mode == FieldMode::BitsPerValue || (rmseMode ? rmse <= bound : m <= bound);
}

FieldEntry FieldEncoder::encodeLossless(const DataArray& a, std::vector<uint8_t>& out) {
  FieldEntry e;
  e.kind = FieldEntry::Lossless;
  return stored(e, shuffleZstd(a.bytes, size_t(valueTypeSize(a.type))), 0, 0, out);
}

FieldEntry FieldEncoder::encodeWavelet(const double* x, double bound, bool predict, std::vector<uint8_t>& out) {
  const size_t n = transform_->numCoefficients();
  w_->c.resize(n);
  transform_->analyze(x, w_->c.data());
  const std::vector<double>* ref = predict ? &model_.referenceCoefficients() : nullptr;
  if (ref)
    for (size_t i = 0; i < n; ++i) w_->c[i] -= (*ref)[i];
  const bool fixed = info_.coding.mode == FieldMode::BitsPerValue;
  const size_t budget = fixed ? std::max<size_t>(1, budgetBytes(info_.coding.target, uint64_t(count_))) : SIZE_MAX;
  FieldEntry e;
  e.kind = predict ? FieldEntry::WaveletPredicted : FieldEntry::WaveletIntra;
  // Sizes change slowly from frame to frame: encode only up to twice the
  // last stored size (the whole stream, 31 planes, costs far more), and
  // bracket the search around it.  Only speed depends on this guess; every
  // cut is verified.
  const size_t cap = fixed || lastCut_ == 0 ? budget : 2 * lastCut_ + 64;
  std::vector<uint8_t> stream = BitplaneEncoder::encode(w_->c.data(), transform_->layout(), e.scale, cap);

  // The values a reader gets from the first `cut` bytes.
  w_->values.resize(count_);
  double maxErr = 0, rmse = 0;
  size_t probed = SIZE_MAX;  // the cut w_->trial and w_->values hold
  auto probe = [&](size_t cut) {
    probed = cut;
    if (ref) w_->trial = *ref;
    model_.reconstructWavelet(stream.data(), cut, e.scale, ref != nullptr, w_->trial, w_->values.data());
    return meets(x, w_->values.data(), bound, maxErr, rmse);
  };
  size_t hi = stream.size();
  bool ok = probe(hi);
  if (!ok && cap != budget && stream.size() >= cap) {
    stream = BitplaneEncoder::encode(w_->c.data(), transform_->layout(), e.scale, budget);
    hi = stream.size();
    ok = probe(hi);
  }
  if (!ok) {
    e.kind = FieldEntry::Lossless;  // the caller stores it losslessly
    return e;
  }
  if (!fixed) {
    // Bisection keeps `hi` a verified cut, so the stored cut meets the bound.
    size_t lo = 0;
    for (size_t guess : {lastCut_, lastCut_ - lastCut_ / 4})
      if (guess > lo && guess < hi) (probe(guess) ? hi : lo) = guess;
    if (lo == 0 && hi > 0 && probe(0)) hi = 0;
    // To within 1/256 of the cut: the last few halvings would cost a third
    // of the probes for at most 0.4 % of the array's bytes.
    while (hi - lo > std::max<size_t>(1, hi / 256)) {
      const size_t mid = lo + (hi - lo) / 2;
      (probe(mid) ? hi : lo) = mid;
    }
    // The stored cut's values and errors (the last probe's when it was hi).
    if (probed != hi) probe(hi);
  }
  lastCut_ = hi;
  stream.resize(hi);
  return stored(e, stream, maxErr, rmse, out);
}

FieldEntry FieldEncoder::encodeQuantized(const double* x, double bound, bool predict, std::vector<uint8_t>& out) {
  const FieldMode mode = info_.coding.mode;
  const bool maxMode = mode == FieldMode::AbsoluteMax || mode == FieldMode::RelativeMax;
  const size_t k = size_t(info_.components);
  const std::vector<double>& previous = w_->reference;
  w_->q.resize(count_);
  w_->values.resize(count_);
  double maxErr = 0, rmse = 0;
  // Closed loop: each value is predicted from values as the reader has them.
  auto quantize = [&](double step) {
    for (size_t i = 0; i < count_; ++i) {
      const double p = predict ? previous[i] : (i >= k ? w_->values[i - k] : 0.0);
      const double r = (x[i] - p) / step;
      if (!(std::fabs(r) < 4e15)) return false;
      int64_t q = std::llround(r);
      double y = castTo(info_.type, p + double(q) * step);
      if (maxMode && std::fabs(y - x[i]) > bound) {  // the cast pushed it out: try the neighbours
        for (int64_t alt : {q - 1, q + 1}) {
          const double ya = castTo(info_.type, p + double(alt) * step);
          if (std::fabs(ya - x[i]) <= bound) {
            q = alt, y = ya;
            break;
          }
        }
        if (std::fabs(y - x[i]) > bound) return false;
      }
      w_->q[i] = q;
      w_->values[i] = y;
    }
    return meets(x, w_->values.data(), bound, maxErr, rmse);
  };
  FieldEntry e;
  e.kind = predict ? FieldEntry::QuantizedPredicted : FieldEntry::QuantizedIntra;
  std::vector<uint8_t> bytes;
  bool ok = false;
  if (mode == FieldMode::BitsPerValue) {
    // The finest step range x 2^p (p in -40..4) whose stream fits the
    // budget; 2^4 x the range, where every value quantizes to the
    // prediction, is taken whatever its size.  The size shrinks as the step
    // grows, so the step is bisected, starting next to the last frame's
    // (a scan from the finest coded each array up to 45 times a frame).
    const double budget = info_.coding.target * double(count_) / 8.0;
    const double range = std::max(fieldRange(x, tuples_, info_.components), 1e-300);
    constexpr int kFinest = -40, kCoarsest = 4;
    // The finest step that fitted so far keeps its bytes and errors, so
    // the one taken is not coded twice.
    std::vector<uint8_t> trial;
    int kept = kFinest - 1;
    double keptMax = 0, keptRmse = 0;
    auto fits = [&](int p) {
      if (!quantize(range * std::ldexp(1.0, p))) return false;
      trial = encodeIntegers(w_->q.data(), count_);
      if (double(trial.size()) > budget && p != kCoarsest) return false;
      kept = p, keptMax = maxErr, keptRmse = rmse;
      bytes.swap(trial);
      return true;
    };
    int lo = kFinest - 1, hi = kCoarsest;  // lo does not fit; hi fits, or is the coarsest
    int& last = lastStepExponent_[predict ? 1 : 0];
    if (last >= kFinest && last < kCoarsest) {
      if (fits(last)) {
        hi = last;
        if (last > kFinest) (fits(last - 1) ? hi : lo) = last - 1;
      } else {
        lo = last;
        (fits(last + 1) ? hi : lo) = last + 1;
      }
    }
    while (hi - lo > 1) {
      const int mid = lo + (hi - lo) / 2;
      (fits(mid) ? hi : lo) = mid;
    }
    if (kept != hi) fits(hi);  // the coarsest, never probed
    ok = kept == hi;           // false: even the coarsest step does not quantize
    if (ok) {
      e.scale = range * std::ldexp(1.0, hi);
      maxErr = keptMax, rmse = keptRmse;
      last = hi;
    }
  } else {
    // Max modes: half-width just under the bound; RMSE: a uniform
    // quantizer's RMSE is step / sqrt(12).  Halve the step until verified.
    double step = maxMode ? quantizerStep(bound, x, count_, info_.type) : std::sqrt(12.0) * bound;
    for (int attempt = 0; attempt < 8 && !ok && step > 0; ++attempt, step *= 0.5) {
      if (!quantize(step)) continue;
      e.scale = step;
      bytes = encodeIntegers(w_->q.data(), count_);
      ok = true;
    }
  }
  if (!ok) {
    e.kind = FieldEntry::Lossless;
    return e;
  }
  return stored(e, bytes, maxErr, rmse, out);
}

FieldEntry FieldEncoder::encodeHierarchical(const double* x, double bound, bool predict, std::vector<uint8_t>& out) {
  FieldEntry e;
  e.kind = predict ? FieldEntry::HierarchicalPredicted : FieldEntry::HierarchicalIntra;
  // How much of the previous frame's details to trust, in sixteenths.
  e.weight = predict ? uint8_t(std::lround(double(format::kTemporalWeightOne) * transform_->temporalWeight(x, w_->reference.data())))
                     : uint8_t(format::kTemporalWeightOne);
  const double weight = e.weight / double(format::kTemporalWeightOne);
  // Half a step under the bound: every value within it by construction.
  const double step = quantizerStep(bound, x, count_, info_.type);
  if (!(step > 0)) {
    e.kind = FieldEntry::Lossless;
    return e;
  }
  const size_t n = transform_->numCoefficients();
  const ValueType type = info_.type;
  w_->q.assign(n, 0);
  w_->values.resize(count_);
  std::vector<uint8_t> failed(n, 0);  // per coefficient: no step fits (parallel levels write their own)
  int64_t* q = w_->q.data();
  uint8_t* bad = failed.data();
  transform_->predictClosedLoop(predict ? w_->reference.data() : nullptr, w_->values.data(),
                                [=](size_t c, size_t v, double p) {
                                  const double r = (x[v] - p) / step;
                                  if (!(std::fabs(r) < 4e15)) {
                                    bad[c] = 1;
                                    return p;
                                  }
                                  int64_t k = std::llround(r);
                                  double y = castTo(type, p + double(k) * step);
                                  for (int64_t alt : {k - 1, k + 1}) {  // the cast pushed it out
                                    if (std::fabs(y - x[v]) <= bound) break;
                                    const double ya = castTo(type, p + double(alt) * step);
                                    if (std::fabs(ya - x[v]) <= bound) k = alt, y = ya;
                                  }
                                  bad[c] = std::fabs(y - x[v]) > bound;
                                  q[c] = k;
                                  return y;
                                },
                                weight);
  uint64_t maxQ = 0;
  for (size_t c = 0; c < n; ++c) {
    if (failed[c]) {
      e.kind = FieldEntry::Lossless;
      return e;
    }
    maxQ = std::max<uint64_t>(maxQ, uint64_t(w_->q[c] < 0 ? -w_->q[c] : w_->q[c]));
  }
  if (maxQ > (uint64_t(1) << 52)) {
    e.kind = FieldEntry::Lossless;
    return e;
  }
  // Planes down to where a midpoint rounds to the integer: 2^lo max|q| / 2^31 <= 1/2.
  w_->c.resize(n);
  for (size_t c = 0; c < n; ++c) w_->c[c] = double(w_->q[c]);
  const int lowest = maxQ == 0 ? 30 : std::max(0, std::min(30, int(std::floor(30.0 - std::log2(double(maxQ))))));
  double scale = 0;
  out = BitplaneEncoder::encode(w_->c.data(), transform_->layout(), scale, SIZE_MAX, lowest);
  e.scale = step;
  e.maxQ = maxQ;
  e.size = uint32_t(out.size());
  return e;
}

// What a reader reconstructs from a hierarchical entry's bytes, into
// w_->values, against the bound.  The state does not change: the
// caller checks the candidate it keeps only.
bool FieldEncoder::verifyHierarchical(FieldEntry& e, const std::vector<uint8_t>& stream, const double* x,
                                      double bound) {
  w_->values.resize(count_);
  model_.reconstructHierarchical(e, stream.data(), stream.size(), e.predicted() ? model_.bytes_.data() : nullptr,
                                 w_->trial, w_->values.data());
  double maxErr = 0, rmse = 0;
  if (!meets(x, w_->values.data(), bound, maxErr, rmse)) return false;
  e.maxError = up(maxErr);
  e.rmse = up(rmse);
  return true;
}

FieldEntry FieldEncoder::encode(const DataArray* a, bool intra, std::vector<uint8_t>& out, const std::string& where) {
  Shelf::Loan loan(shelf_);
  w_ = &*loan;
  FieldEntry e;
  const size_t start = out.size();
  const FieldMode mode = info_.coding.mode;
  const bool lossy = mode != FieldMode::Lossless && isFloatingPoint(info_.type);
  if (!a) {
    if (!model_.ready()) throw Error(where + ": missing from the first frame");
    e.kind = FieldEntry::Unchanged;
  } else if (model_.ready() && (!lossy || !intra) && a->bytes == previous_) {
    e.kind = FieldEntry::Unchanged;  // the same values as the previous frame
  } else if (!lossy) {
    e = encodeLossless(*a, out);
  } else {
    w_->x.resize(count_);
    toDoubles(a->bytes.data(), info_.type, count_, w_->x.data());
    const bool finite = allFinite(w_->x.data(), count_);
    if (finite) runningRange_ = std::max(runningRange_, fieldRange(w_->x.data(), tuples_, info_.components));
    // NaN / Inf are kept exactly; so is an array whose range the index
    // cannot store (float32: beyond 3.4e38).
    if (!finite || !(runningRange_ <= double(std::numeric_limits<float>::max()))) {
      e = encodeLossless(*a, out);
    } else {
      // Relative to the largest range of the run so far: a quiet frame at
      // the end of a run keeps the same absolute bound as the busy ones.
      const double range = runningRange_;
      double bound = info_.coding.target;
      if (mode == FieldMode::RelativeMax || mode == FieldMode::RelativeRmse) bound *= range;
      if (mode == FieldMode::RelativeRmse) bound *= rmseFactor_;
      if (mode == FieldMode::BitsPerValue) bound = INFINITY;
      // Predict from the previous frame where its reconstruction is usable
      // (its values as doubles only then: an intra entry reads none).
      const bool previousFrame = !intra && model_.ready();
      if (previousFrame)
        model_.valuesInto(w_->reference);
      else
        w_->reference.clear();
      const bool predict = previousFrame && allFinite(w_->reference.data(), w_->reference.size());
      const bool maxMode = mode == FieldMode::AbsoluteMax || mode == FieldMode::RelativeMax;
      const bool cell = info_.association == Association::Cell;
      // (a bound of 0 -- an array that has not varied yet -- is met only by
      // an exact reconstruction: an all-zero wavelet stream or a lossless
      // copy)
      if (cell) {
        // Temporal prediction adds the previous frame's noise to a noisy
        // field's residuals: code the frame both ways, keep the smaller.
        std::vector<uint8_t> intraBytes;
        e = encodeQuantized(w_->x.data(), bound, false, intraBytes);
        if (predict) {
          std::vector<uint8_t> predictedBytes;
          const FieldEntry p = encodeQuantized(w_->x.data(), bound, true, predictedBytes);
          if (p.kind != FieldEntry::Lossless && (e.kind == FieldEntry::Lossless || p.size <= e.size)) {
            e = p;
            intraBytes.swap(predictedBytes);
          }
        }
        if (e.kind != FieldEntry::Lossless) out.insert(out.end(), intraBytes.begin(), intraBytes.end());
      } else if (maxMode && bound > 0) {
        // Both ways as for cells; only the one kept is decoded to check it
        // (the other, if the smaller one failed).  The check's values are
        // what a reader decodes from the entry: they become the state.
        std::vector<uint8_t> bytes[2];
        FieldEntry c[2] = {encodeHierarchical(w_->x.data(), bound, false, bytes[0]), FieldEntry{}};
        c[1].kind = FieldEntry::Lossless;
        if (predict) c[1] = encodeHierarchical(w_->x.data(), bound, true, bytes[1]);
        const int first =
          c[1].kind != FieldEntry::Lossless && (c[0].kind == FieldEntry::Lossless || c[1].size <= c[0].size);
        e.kind = FieldEntry::Lossless;
        for (int k : {first, 1 - first})
          if (c[k].kind != FieldEntry::Lossless && verifyHierarchical(c[k], bytes[k], w_->x.data(), bound)) {
            e = c[k];
            out.insert(out.end(), bytes[k].begin(), bytes[k].end());
            break;
          }
      } else {
        e = encodeWavelet(w_->x.data(), bound, predict, out);
      }
      if (e.kind != FieldEntry::Lossless) {
        e.range = float(range);
        // The promise: the target for max modes, else the measured max error.
        e.bound = mode == FieldMode::AbsoluteMax || mode == FieldMode::RelativeMax
                    ? std::max(up(bound), e.maxError)
                    : e.maxError;
        // Errors the index cannot hold (a few bits per value of an array
        // near float32's limit: its coefficients' scale beyond it) make
        // the entry exact instead: the reader would refuse the file.
        if (!(e.maxError <= format::kLargestIndexError) || !(e.rmse <= format::kLargestIndexError) ||
            !(e.bound <= format::kLargestIndexError))
          e.kind = FieldEntry::Lossless;
      }
      if (e.kind == FieldEntry::Lossless) {
        out.resize(start);
        e = encodeLossless(*a, out);
      }
    }
  }
  if (a) previous_ = a->bytes;
  e.crc = crc32(out.data() + start, out.size() - start);
  // A wavelet or hierarchical entry comes only from the checks above, which
  // leave in w_->values (and w_->trial, a wavelet entry's coefficients) what
  // a reader decodes from it: the state takes them as they are.
  if (e.wavelet() || e.hierarchical())
    model_.applyDecoded(e, w_->values, e.wavelet() ? &w_->trial : nullptr, where);
  else
    model_.apply(e, out.data() + start, e.size, where);
  w_ = nullptr;
  return e;
}

} // namespace awc
