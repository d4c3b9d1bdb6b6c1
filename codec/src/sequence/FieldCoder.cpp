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


FieldDecoder::FieldDecoder(const FieldInfo& info, const FieldTransform* transform, int64_t tuples, Shelf* shelf)
    : info_(info), transform_(transform), tuples_(tuples), count_(size_t(tuples) * size_t(info.components)),
      shelf_(shelf) {}

void FieldDecoder::reset() {
  ready_ = false;
  coefValid_ = false;
  report_ = FieldReport{};
}

void FieldDecoder::setFromBytes(const uint8_t* raw) {
  reserveLarge(bytes_, count_ * size_t(valueTypeSize(info_.type)));
  bytes_.assign(raw, raw + count_ * size_t(valueTypeSize(info_.type)));
  dropCoefficients();
}

void FieldDecoder::valuesInto(std::vector<double>& out) const {
  if (!isFloatingPoint(info_.type) || bytes_.size() != count_ * size_t(valueTypeSize(info_.type))) {
    out.clear();
    return;
  }
  resizeLarge(out, count_);
  toDoubles(bytes_.data(), info_.type, count_, out.data());
}

void FieldDecoder::dropCoefficients() {
  coefValid_ = false;
  std::vector<double>().swap(coef_);
}

const std::vector<double>& FieldDecoder::referenceCoefficients() {
  if (coefValid_) return coef_;
  Shelf::Loan w(shelf_);
  return referenceCoefficients(*w);
}

const std::vector<double>& FieldDecoder::referenceCoefficients(Work& w) {
  if (!coefValid_) {
    std::vector<double>& values = w.values;
    valuesInto(values);
    resizeLarge(coef_, transform_->numCoefficients());
    transform_->analyze(values.data(), coef_.data());
    coefValid_ = true;
  }
  return coef_;
}

void FieldDecoder::adopt(const double* values, const std::string& where) {
  // Valid files cannot decode to NaN; a forged one could: never hand it on
  // (the caller resets a decoder whose apply() threw).
  if (!allFinite(values, count_)) throw Error(where + ": decoded values are not finite (file corrupted)");
  resizeLarge(bytes_, count_ * size_t(valueTypeSize(info_.type)));
  fromDoubles(values, info_.type, count_, bytes_.data());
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
    // coefficients, their synthesis goes to the entry's work buffer.
    Shelf::Loan w(shelf_);
    if (predicted) referenceCoefficients(*w);
    std::vector<double>& values = w->values;
    resizeLarge(values, count_);
    reconstructWavelet(data, std::min<size_t>(cut, e.size), e.scale, predicted, coef_, values.data());
    adopt(values.data(), where);
    coefValid_ = true;
    kind = 'W';
    break;
  }
  case FieldEntry::QuantizedIntra:
  case FieldEntry::QuantizedPredicted: {
    Shelf::Loan loan(shelf_);
    Work& w = *loan;
    resizeLarge(w.ints, count_);
    decodeIntegers(data, e.size, count_, w.ints.data(), where);
    if (!(e.scale > 0) || !std::isfinite(e.scale)) throw Error(where + ": bad quantizer step (file corrupted)");
    const size_t k = size_t(info_.components);
    // In place: value i reads its own previous value (predicted) or the
    // new value k before it (intra).
    resizeLarge(w.values, count_);
    if (predicted) toDoubles(bytes_.data(), info_.type, count_, w.values.data());
    double* v = w.values.data();
    const int64_t* q = w.ints.data();
    for (size_t i = 0; i < count_; ++i) {
      const double p = predicted ? v[i] : (i >= k ? v[i - k] : 0.0);
      v[i] = castTo(info_.type, p + double(q[i]) * e.scale);
    }
    adopt(v, where);
    dropCoefficients();
    kind = 'Q';
    break;
  }
  case FieldEntry::HierarchicalIntra:
  case FieldEntry::HierarchicalPredicted: {
    // The prediction reads the state (the previous frame) in its own type.
    Shelf::Loan loan(shelf_);
    Work& w = *loan;
    resizeLarge(w.values, count_);
    reconstructHierarchical(e, data, cut, predicted ? bytes_.data() : nullptr, w.residuals, w.values.data());
    adopt(w.values.data(), where);
    dropCoefficients();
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
  shelf_ = o.shelf_;
  ready_ = o.ready_;
  bytes_ = o.bytes_;
  if (o.coefValid_)
    coef_ = o.coef_;
  else
    std::vector<double>().swap(coef_);
  coefValid_ = o.coefValid_;
  report_ = o.report_;
}

void FieldDecoder::applyDecoded(const FieldEntry& e, const std::vector<double>& values,
                                std::vector<double>* coefficients, const std::string& where) {
  const bool wavelet = e.wavelet();
  if (!(wavelet || e.hierarchical()) || values.size() != count_ || wavelet != (coefficients != nullptr) ||
      (e.predicted() && !ready_))
    throw Error(where + ": internal error: decoded values that do not fit the entry");
  const bool previousBelow = report_.drift || report_.bytesRead < report_.bytesStored;
  adopt(values.data(), where);
  if (wavelet) {
    coef_.swap(*coefficients);
    coefValid_ = true;
  } else {
    dropCoefficients();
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
                                           const uint8_t* previous, std::vector<double>& coef, double* out) const {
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
  auto value = [=](size_t c, size_t, double p) { return castTo(type, p + q[c] * step); };
  const double weight = e.weight / double(format::kTemporalWeightOne);
  // The state's bytes hold values of the array's type (memcpy'd there).
  if (!previous)
    transform_->predictClosedLoop(static_cast<const double*>(nullptr), out, value, weight);
  else if (type == ValueType::Float32)
    transform_->predictClosedLoop(reinterpret_cast<const float*>(previous), out, value, weight);
  else
    transform_->predictClosedLoop(reinterpret_cast<const double*>(previous), out, value, weight);
}

void FieldDecoder::output(DataArray& out) const {
  describeAs(out);
  out.bytes = bytes_;
}

void FieldDecoder::describe(DataArray& out) const {
  describeAs(out);
  out.bytes.clear();
  out.bytes.shrink_to_fit();  // what an earlier call put there goes
}

void FieldDecoder::describeAs(DataArray& out) const {
  out.name = info_.name;
  out.association = info_.association;
  out.type = info_.type;
  out.components = info_.components;
  out.tuples = tuples_;
}

void FieldDecoder::copyValues(void* to) const {
  if (!bytes_.empty()) std::memcpy(to, bytes_.data(), bytes_.size());
}

} // namespace awc
