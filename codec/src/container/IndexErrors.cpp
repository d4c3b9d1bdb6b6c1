#include "container/IndexErrors.h"

#include "container/ByteStream.h"
#include "container/FormatConstants.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace awc {

// Truncation-point errors are bounds the reader promises, so they are kept
// rounded *up*: a stored bound is never below the measured error.
uint16_t boundDown(float x) {
  uint32_t b;
  std::memcpy(&b, &x, 4);
  return uint16_t(b >> 16);
}

uint16_t boundUp(float x) {
  uint32_t b;
  std::memcpy(&b, &x, 4);
  if (x > 0 && (b & 0xffffu) != 0 && (b >> 16) < 0x7f7fu) b += 0x10000u;
  return uint16_t(b >> 16);
}

float fromBound(uint16_t h) {
  const uint32_t b = uint32_t(h) << 16;
  float x;
  std::memcpy(&x, &b, 4);
  return x;
}

namespace {

// Format 6 error codes: an error e below the stored frame's is sent as q =
// ceil(kIndexErrorSteps * log2(e / base)) (0 for e <= base), read back as
// base * 2^(q / kIndexErrorSteps) >= e: a bound stays a bound, at most
// 4.4 % high.  q = 255 (an error 2^16 or more times the base, or a base of
// 0) escapes to a bfloat16 rounded up.
constexpr unsigned kErrorEscape = 255;

float errorFromCode(unsigned q, float base) {
  return float(double(base) * std::exp2(double(q) / format::kIndexErrorSteps));
}

unsigned errorCode(float e, float base) {
  if (!(base > 0) || !std::isfinite(base)) return kErrorEscape;
  unsigned q = 0;
  if (e > base) q = unsigned(std::min(254.0, std::ceil(format::kIndexErrorSteps * std::log2(double(e) / double(base)))));
  // The smallest code whose bound (the reader's float product) is >= e:
  // log2 and the product round, so the estimate may be one off either way.
  // Being the smallest, a bound read back codes to the same code again.
  while (q > 0 && errorFromCode(q - 1, base) >= e) --q;
  while (q < kErrorEscape && errorFromCode(q, base) < e) ++q;
  return q;
}

// What the reader gets back for error e sent as code q.
float codeBound(unsigned q, float e, float base) {
  return q < kErrorEscape ? errorFromCode(q, base) : fromBound(boundUp(e));
}

// A code as its byte (and the escape's bfloat16); returns the bound.
float putCode(ByteWriter& w, unsigned q, float e, float base) {
  w.u8(uint8_t(q));
  if (q == kErrorEscape) w.u16(boundUp(e));
  return codeBound(q, e, base);
}

float getCode(ByteReader& r, unsigned q, float base) {
  return q == kErrorEscape ? fromBound(r.u16()) : errorFromCode(q, base);
}

// Format 9: a point as one byte (a << 4) | b, a = its RMSE code minus the
// previous point's (0..14), b = its max code minus the previous one's, + 8
// (0..15); a = 15 escapes to the two codes in full.
constexpr unsigned kPackedEscape = 15;

} // namespace

float putError(ByteWriter& w, float e, float base, unsigned* code) {
  const unsigned q = errorCode(e, base);
  if (code) *code = q;
  return putCode(w, q, e, base);
}

float getError(ByteReader& r, float base, unsigned* code) {
  const unsigned q = r.u8();
  if (code) *code = q;
  return getCode(r, q, base);
}

void putTruncationPoints(ByteWriter& w, const std::vector<const TruncationPoint*>& points, float storedRmse,
                         unsigned storedMaxCode) {
  // The previous point's codes: the stored frame's (its RMSE is 0 steps
  // above itself).
  unsigned previousQ = 0, previousM = storedMaxCode;
  for (size_t k = points.size(); k-- > 0;) {
    const TruncationPoint& t = *points[k];
    const unsigned q = errorCode(t.rmse, storedRmse);
    const float rmseBound = codeBound(q, t.rmse, storedRmse);
    const unsigned m = errorCode(t.maxError, rmseBound);
    const int a = int(q) - int(previousQ), b = int(m) - int(previousM) + 8;
    if (q < kErrorEscape && m < kErrorEscape && a >= 0 && a < int(kPackedEscape) && b >= 0 && b <= 15) {
      w.u8(uint8_t((a << 4) | b));
    } else {
      w.u8(uint8_t(kPackedEscape << 4));
      putCode(w, q, t.rmse, storedRmse);
      putCode(w, m, t.maxError, rmseBound);
    }
    previousQ = q, previousM = m;
  }
}

void getTruncationPoints(ByteReader& r, std::vector<TruncationPoint>& points, float storedRmse,
                         unsigned storedMaxCode, uint16_t major) {
  if (major < 9) {
    for (TruncationPoint& t : points) {
      t.rmse = getError(r, storedRmse);
      t.maxError = getError(r, t.rmse);
    }
    return;
  }
  unsigned previousQ = 0, previousM = storedMaxCode;
  for (size_t k = points.size(); k-- > 0;) {
    TruncationPoint& t = points[k];
    const uint8_t byte = r.u8();
    unsigned q, m;
    if ((byte >> 4) != kPackedEscape) {
      q = previousQ + (byte >> 4);
      m = previousM + (byte & 15u);
      if (q >= kErrorEscape || m < 8 || m - 8 >= kErrorEscape)
        throw Error(r.what() + ": a truncation point's error code is out of range");
      m -= 8;
      t.rmse = errorFromCode(q, storedRmse);
      t.maxError = errorFromCode(m, t.rmse);
    } else {
      if (byte & 15u) throw Error(r.what() + ": bad truncation point escape");
      t.rmse = getError(r, storedRmse, &q);
      t.maxError = getError(r, t.rmse, &m);
    }
    previousQ = q, previousM = m;
  }
}

} // namespace awc
