#include "sequence/FieldCoder.h"
#include "sequence/FieldValues.h"
#include "sequence/RateControl.h"
#include "container/FormatConstants.h"

#include "container/Crc32.h"
#include "entropy/IntegerCoder.h"
#include "entropy/StaticCodec.h"
#include "entropy/BitplaneCoder.h"
#include "awc/Error.h"
#include "memory/HugePages.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace awc {

using fieldvalues::allFinite;
using fieldvalues::castTo;
using fieldvalues::fromDoubles;
using fieldvalues::toDoubles;

double fieldRange(const double* v, int64_t tuples, int k) {
  double range = 0;
  for (int a = 0; a < k; ++a) {
    double lo = INFINITY, hi = -INFINITY;
    for (int64_t t = 0; t < tuples; ++t) {
      const double x = v[size_t(t) * size_t(k) + size_t(a)];
      if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
    }
    if (hi >= lo) range = std::max(range, hi - lo);
  }
  return range;
}

// ------------------------------------------------------------------ decoder

FieldDecoder::FieldDecoder(const FieldInfo& info, const FieldTransform* transform, int64_t tuples)
    : info_(info), transform_(transform), tuples_(tuples), count_(size_t(tuples) * size_t(info.components)) {}

void FieldDecoder::reset() {
  ready_ = false;
  coefValid_ = false;
  report_ = FieldReport{};
}

void FieldDecoder::setFromBytes(const uint8_t* raw) {
  reserveLarge(bytes_, count_ * size_t(valueTypeSize(info_.type)));
  bytes_.assign(raw, raw + count_ * size_t(valueTypeSize(info_.type)));
  if (isFloatingPoint(info_.type)) {
    resizeLarge(values_, count_);
    toDoubles(raw, info_.type, count_, values_.data());
  }
  coefValid_ = false;
}

const std::vector<double>& FieldDecoder::referenceCoefficients() {
  if (!coefValid_) {
    resizeLarge(coef_, transform_->numCoefficients());
    transform_->analyze(values_.data(), coef_.data());
    coefValid_ = true;
  }
  return coef_;
}

void FieldDecoder::adopt(const std::string& where) {
  // Valid files cannot decode to NaN; a forged one could: never hand it on
  // (the caller resets a decoder whose apply() threw).
  if (!allFinite(values_.data(), count_)) throw Error(where + ": decoded values are not finite (file corrupted)");
  resizeLarge(bytes_, count_ * size_t(valueTypeSize(info_.type)));
  fromDoubles(values_.data(), info_.type, count_, bytes_.data());
  coefValid_ = false;
}

void FieldDecoder::apply(const FieldEntry& e, const uint8_t* data, size_t cut, const std::string& where) {
  const bool predicted = e.predicted();
  if ((predicted || e.kind == FieldEntry::Unchanged) && !ready_)
    throw Error(where + ": refers to an earlier frame that was not decoded (file corrupted)");
  const bool floating = isFloatingPoint(info_.type);
  if (e.lossy() && !floating) throw Error(where + ": lossy entry for an integer array (file corrupted)");
  if (e.lossy() && e.pointKind() != (info_.association == Association::Point))
    throw Error(where + ": entry kind does not match the array's association (file corrupted)");
  if (e.pointKind() && !transform_)
    throw Error(where + ": lossy entry for an array the file codes losslessly (file corrupted)");
  const bool previousBelow = report_.drift || report_.bytesRead < report_.bytesStored;
  char kind = 0;
  switch (e.kind) {
  case FieldEntry::Unchanged:
    report_.bytesRead = 0;
    report_.bytesStored = 0;
    return;
  case FieldEntry::Lossless: {
    const size_t bytes = count_ * size_t(valueTypeSize(info_.type));
    const std::vector<uint8_t> raw = unshuffleZstd(data, e.size, bytes, size_t(valueTypeSize(info_.type)), where);
    setFromBytes(raw.data());
    kind = 'L';
    break;
  }
  case FieldEntry::WaveletIntra:
  case FieldEntry::WaveletPredicted: {
    // In place: coef_ (the reference, when predicted) becomes this frame's
    // coefficients and values_ their synthesis, with no buffer per array
    // beside the state (at a million vertices each was 8 MB per component).
    if (predicted) referenceCoefficients();
    resizeLarge(values_, count_);
    reconstructWavelet(data, std::min<size_t>(cut, e.size), e.scale, predicted, coef_, values_.data());
    adopt(where);
    coefValid_ = true;
    kind = 'W';
    break;
  }
  case FieldEntry::QuantizedIntra:
  case FieldEntry::QuantizedPredicted: {
    resizeLarge(ints_, count_);
    decodeIntegers(data, e.size, count_, ints_.data(), where);
    if (!(e.scale > 0) || !std::isfinite(e.scale)) throw Error(where + ": bad quantizer step (file corrupted)");
    const size_t k = size_t(info_.components);
    // In place: value i reads its own previous value (predicted) or the
    // new value k before it (intra).
    resizeLarge(values_, count_);
    for (size_t i = 0; i < count_; ++i) {
      const double p = predicted ? values_[i] : (i >= k ? values_[i - k] : 0.0);
      values_[i] = castTo(info_.type, p + double(ints_[i]) * e.scale);
    }
    adopt(where);
    kind = 'Q';
    break;
  }
  case FieldEntry::HierarchicalIntra:
  case FieldEntry::HierarchicalPredicted: {
    resizeLarge(next_, count_);
    reconstructHierarchical(e, data, cut, predicted ? values_.data() : nullptr, scratch_, next_.data());
    values_.swap(next_);
    adopt(where);
    kind = 'H';
    break;
  }
  default: throw Error(where + ": unknown entry kind (file corrupted)");
  }
  record(e, cut, previousBelow, kind);
}

void FieldDecoder::copyStateFrom(const FieldDecoder& o) {
  info_ = o.info_;
  transform_ = o.transform_;
  tuples_ = o.tuples_;
  count_ = o.count_;
  ready_ = o.ready_;
  bytes_ = o.bytes_;
  values_ = o.values_;
  coef_ = o.coef_;
  coefValid_ = o.coefValid_;
  report_ = o.report_;
}

void FieldDecoder::applyDecoded(const FieldEntry& e, std::vector<double>& values, std::vector<double>* coefficients,
                                const std::string& where) {
  const bool wavelet = e.wavelet();
  if (!(wavelet || e.hierarchical()) || values.size() != count_ || wavelet != (coefficients != nullptr) ||
      (e.predicted() && !ready_))
    throw Error(where + ": internal error: decoded values that do not fit the entry");
  const bool previousBelow = report_.drift || report_.bytesRead < report_.bytesStored;
  values_.swap(values);
  adopt(where);
  if (wavelet) {
    coef_.swap(*coefficients);
    coefValid_ = true;
  }
  record(e, e.size, previousBelow, wavelet ? 'W' : 'H');
}

void FieldDecoder::record(const FieldEntry& e, size_t cut, bool previousBelow, char kind) {
  const bool predicted = e.predicted();
  FieldReport r;
  r.kind = kind;
  ready_ = true;
  r.bytesStored = e.size;
  r.bytesRead = uint32_t(e.embedded() ? std::min<size_t>(cut, e.size) : e.size);
  r.range = e.range;
  // The measured errors are stored rounded up (bfloat16); the bound caps them.
  r.maxError = e.kind == FieldEntry::Lossless ? 0.0 : std::min(e.maxError, e.bound);
  r.rmse = e.kind == FieldEntry::Lossless ? 0.0 : std::min(e.rmse, e.maxError);
  r.drift = predicted && previousBelow;
  r.maxErrorBound = e.kind == FieldEntry::Lossless ? 0.0 : double(e.bound);
  if (r.drift || r.bytesRead < r.bytesStored) r.maxErrorBound = INFINITY;
  report_ = r;
}

void FieldDecoder::reconstructWavelet(const uint8_t* data, size_t cut, double scale, bool predicted,
                                      std::vector<double>& coef, double* out) const {
  const size_t n = transform_->numCoefficients();
  if (predicted) {
    if (coef.size() != n) throw Error("field: internal error: the reference coefficients are missing");
    BitplaneDecoder::decodeAdding(data, cut, scale, transform_->layout(), coef.data());
  } else {
    resizeLarge(coef, n);
    BitplaneDecoder::decode(data, cut, scale, transform_->layout(), coef.data());
  }
  transform_->synthesize(coef.data(), out);
  for (size_t i = 0; i < count_; ++i) out[i] = castTo(info_.type, out[i]);
}

void FieldDecoder::reconstructHierarchical(const FieldEntry& e, const uint8_t* data, size_t cut,
                                           const double* previous, std::vector<double>& coef, double* out) const {
  if (!(e.scale > 0) || !std::isfinite(e.scale) || e.maxQ > (uint64_t(1) << 52))
    throw Error("bad quantizer of a hierarchical entry (file corrupted)");
  const size_t n = transform_->numCoefficients();
  resizeLarge(coef, n);  // the residuals, as integers once the stream is whole
  BitplaneDecoder::decode(data, std::min<size_t>(cut, e.size), double(e.maxQ), transform_->layout(), coef.data());
  if (cut >= e.size)
    for (double& q : coef) q = std::nearbyint(q);
  const double step = e.scale;
  const ValueType type = info_.type;
  const double* q = coef.data();
  if (e.weight > format::kTemporalWeightOne) throw Error("bad temporal weight of a hierarchical entry (file corrupted)");
  transform_->predictClosedLoop(
      previous, out, [=](size_t c, size_t, double p) { return castTo(type, p + q[c] * step); }, e.weight / double(format::kTemporalWeightOne));
}

void FieldDecoder::output(DataArray& out) const {
  out.name = info_.name;
  out.association = info_.association;
  out.type = info_.type;
  out.components = info_.components;
  out.tuples = tuples_;
  out.bytes = bytes_;
}

} // namespace awc
