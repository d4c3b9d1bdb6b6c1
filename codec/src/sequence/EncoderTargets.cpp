// Encoder::Impl's rate control on one frame's stream: the truncation table
// of a fixed-rate stream (measureCuts), and under an error target the least
// bytes that meet it from a few decoding passes (encodeToTarget), with the
// whole-run target's equal-slope aim (equalSlopeError).
#include "sequence/EncoderImpl.h"

#include <algorithm>
#include <cmath>

namespace awc {

// Under an error target: the frame's coefficients coded, and cut to the
// least bytes that meet the target, from a few decoding passes (a
// bisection of whole decodes ran at 15 frames/s on the 16k-vertex cloth;
// what costs is each measurement: synthesis and error, ~1 ms there).
//   The stream is coded up to 2.5x the last frame of its type (I or P):
//   the size the target needs moves slowly from frame to frame.
//   Pass 1 takes the truncationPoints largest cuts sqrt(2) apart and
//   measures them from the smallest up to the first that meets a
//   per-frame target (every one under a whole-run target); those below
//   the chosen size become the truncation table.  If even the smallest meets
//   the target, it runs again below it; if the largest fails on a capped
//   stream, the stream is coded whole and it runs again.
//   Between the two cuts that bracket the target the error is close to a
//   power of the size: interpolating log(error) over log(bytes) estimates
//   the cut, refined below by regula falsi.
// The chosen size is always one whose measured error meets the target (at
// worst the bracket's upper cut), so the promise holds exactly as before.
// Fills rec's sizes and table and refValues, as measureCuts does.
std::vector<uint8_t> Encoder::Impl::encodeToTarget(const double* X, FrameRecord& rec, std::vector<double>& refValues,
                                                   const std::string& where) {
  const int kPassCuts = std::max(options.truncationPoints, 2);
  const EncoderOptions& o = options;
  const size_t n = model.numCoefficients();
  size_t& last = lastTargetBytes[targetClass];
  size_t cap = last > 0 && last < SIZE_MAX / 4 ? size_t(2.5 * double(last)) + 64 : SIZE_MAX;
  std::vector<uint8_t> stream = BitplaneEncoder::encode(coef.data(), model.layout, rec.maxAbs, cap, 0, true);
  // A whole-run target: this frame may spend what the frames before left
  // of the run's squared-error budget (so every prefix of the run meets
  // the target), measured as its mean squared error against that budget.
  const bool run = o.rateMode == RateMode::SequenceRmse;
  const double allowed = o.targetError * diagonal() * o.targetError * diagonal();  // per vertex
  const double budget = run ? (allowed * (runVertices + double(V)) - runSquaredError) / double(V) : 0;
  double frameMse = budget;  // what this frame aims at (equalSlopeError lowers it)
  auto ratioOf = [&](const FrameError& e) {
    if (run) return e.rmse * e.rmse / frameMse;
    return targetRatio(o.rateMode, o.targetError, e.rmse, e.maxError, rec.spread, diagonal());
  };
  std::vector<size_t> cuts;
  std::vector<TruncationPoint> measured;
  std::vector<double> ratio;
  // The cuts form one series from `top` (format 6 stores it as anchor and
  // first member); ks[j] is the member index of cuts[j].
  std::vector<uint32_t> ks;
  uint64_t top = stream.size();
  uint32_t kBegin = 0;
  for (;;) {
    std::vector<size_t> pass;
    std::vector<uint32_t> pk;
    uint64_t c = top;
    for (uint32_t k = 0; k < kBegin; ++k) c = format::nextTruncationCut(c);
    for (uint32_t k = kBegin; k < kBegin + kPassCuts; ++k, c = format::nextTruncationCut(c)) {
      if (k > 0 && c < 8) break;
      pass.push_back(size_t(c));
      pk.push_back(k);
    }
    if (pass.empty()) break;
    std::reverse(pass.begin(), pass.end());
    std::reverse(pk.begin(), pk.end());
    std::vector<TruncationPoint> pm(pass.size());
    std::vector<double> pr(pass.size());
    // Under a per-frame target the cuts above the first that meets it are
    // neither chosen nor stored (the table keeps the cuts below the chosen
    // size): their syntheses, most of a measurement, are skipped, and they
    // count as meeting it.  Where the error falls with the size, as it does
    // on the benchmark sequences, the choice is the one measuring every cut
    // gave.  A whole-run target reads the whole curve (equalSlopeError).
    bool met = false;
    BitplaneDecoder::decode(stream.data(), pass.back(), rec.maxAbs, model.layout, values.data(), pass,
                            [&](size_t k, const double* v) {
                              if (met) {
                                pm[k] = {uint32_t(pass[k]), 0.0f, 0.0f};
                                pr[k] = 0;
                                return;
                              }
                              const FrameError e = frameError(X, reconstruct(v).data(), V);
                              pm[k] = {uint32_t(pass[k]), float(e.rmse), float(e.maxError)};
                              pr[k] = ratioOf(e);
                              met = !run && pr[k] <= 1;
                            });
    if (kBegin == 0 && !(pr.back() <= 1) && stream.size() >= cap) {  // the cap was too low: code it whole
      stream = BitplaneEncoder::encode(coef.data(), model.layout, rec.maxAbs, SIZE_MAX, 0, true);
      cap = SIZE_MAX;
      top = stream.size();
      continue;
    }
    // Below what this pass measured, keeping what it found above.
    pass.insert(pass.end(), cuts.begin(), cuts.end());
    pk.insert(pk.end(), ks.begin(), ks.end());
    pm.insert(pm.end(), measured.begin(), measured.end());
    pr.insert(pr.end(), ratio.begin(), ratio.end());
    cuts.swap(pass), ks.swap(pk), measured.swap(pm), ratio.swap(pr);
    kBegin = ks.front() + 1;
    if (ratio.front() <= 1 && cuts.front() >= 16 && kBegin < 60) continue;
    break;
  }
  if (!(ratio.back() <= 1))
    throw Error(where + ": the target error " + formatNumber(o.targetError) +
                " is below what 31-bit coefficients can reach");
  // The smallest cut from which every larger one meets it (those the pass
  // left unmeasured above the first meeting one count as meeting).
  auto lowestMeeting = [&] {
    size_t h = cuts.size() - 1;
    while (h > 0 && ratio[h - 1] <= 1) --h;
    return h;
  };
  // Under a whole-run target: the measured cuts against a new aim.
  auto aimAt = [&](double mse) {
    frameMse = mse;
    for (size_t k = 0; k < cuts.size(); ++k) ratio[k] = double(measured[k].rmse) * double(measured[k].rmse) / frameMse;
  };
  size_t hi = lowestMeeting();
  if (run) {
    // The frame's error where the run's slope touches its measured curve,
    // within the budget; then the least bytes that reach it, as for a
    // per-frame target.
    aimAt(std::min(budget, equalSlopeError(cuts, measured, allowed)));
    hi = lowestMeeting();
    if (!(ratio[hi] <= 1)) {  // below every measured cut: the budget itself
      aimAt(budget);
      hi = lowestMeeting();
    }
  }
  const size_t up = cuts[hi];
  // Regula falsi in log-log, aiming 1 % above the first estimate (the curve
  // is convex there, so an estimate tends to fall short) and 1 % more after
  // each miss: at most four measurements, each a decode to the candidate.
  // On the 16k-vertex cloth it measures 1.8 per frame, and the files come
  // out 1.5 % larger than a bisection's (docs/BENCHMARKS.md).
  size_t chosen = up;
  TruncationPoint chosenPoint = measured[hi];
  std::vector<double> chosenValues;
  auto measureAt = [&](size_t c, TruncationPoint& t) {
    BitplaneDecoder::decode(stream.data(), c, rec.maxAbs, model.layout, values.data());
    const FrameError e = frameError(X, reconstruct(values.data()).data(), V);
    t = {uint32_t(c), float(e.rmse), float(e.maxError)};
    return ratioOf(e);
  };
  if (hi > 0) {
    double lo = double(cuts[hi - 1]), rl = ratio[hi - 1], ub = double(up), ru = ratio[hi];
    for (int step = 0; step < 4; ++step) {
      double estimate = std::sqrt(lo * ub);
      if (ru > 0 && std::isfinite(rl) && rl > ru)
        estimate = std::exp(std::log(lo) + std::log(rl) * (std::log(ub) - std::log(lo)) / (std::log(rl) - std::log(ru)));
      const size_t c = size_t(std::llround((1.01 + 0.01 * step) * estimate));
      if (double(c) <= lo || double(c) >= ub) break;
      TruncationPoint t;
      const double r = measureAt(c, t);
      if (r <= 1) {
        chosen = c, chosenPoint = t, chosenValues = values;
        break;
      }
      lo = double(c), rl = r;
    }
  }
  if (chosen == up) {  // the bracket's upper cut: its values
    chosenValues.resize(n);
    BitplaneDecoder::decode(stream.data(), up, rec.maxAbs, model.layout, chosenValues.data());
  }
  // The reference budget's cut, where it lies below.
  const size_t refBudget = o.referenceBitsPerVertex > 0 ? bytesFor(o.referenceBitsPerVertex) : SIZE_MAX;
  TruncationPoint refPoint;
  std::vector<double> refSnapshot;
  if (refBudget < chosen) {
    measureAt(refBudget, refPoint);
    refSnapshot = values;
  }
  stream.resize(chosen);
  last = chosen;
  if (run) {  // the run's account, and the slope for the next frame
    runSquaredError += double(V) * double(chosenPoint.rmse) * double(chosenPoint.rmse);
    runVertices += double(V);
    const double mean = runSquaredError / runVertices;
    runLambda *= std::clamp(mean / allowed, 0.7, 1.4);
  }
  const size_t refCut = std::min(chosen, refBudget);
  refValues = refCut == chosen ? chosenValues : refSnapshot;
  rec.geometryBytes = uint32_t(chosen);
  rec.referenceBytes = uint32_t(refCut);
  // The table: pass 1's cuts below the chosen size (the largest ones, a
  // run of the series), the reference cut, the stored size.
  const size_t kept = std::min(hi, size_t(std::max(o.truncationPoints - 1, 0)));
  for (size_t k = hi - kept; k < hi; ++k) rec.table.push_back(measured[k]);
  rec.tableAnchor = uint32_t(top);
  rec.tableFirst = kept > 0 ? ks[hi - 1] : 1;
  if (refCut < chosen) rec.table.push_back(refPoint);
  rec.table.push_back(chosenPoint);
  std::sort(rec.table.begin(), rec.table.end(),
            [](const TruncationPoint& a, const TruncationPoint& b) { return a.bytes < b.bytes; });
  rec.table.erase(std::unique(rec.table.begin(), rec.table.end(),
                              [](const TruncationPoint& a, const TruncationPoint& b) { return a.bytes == b.bytes; }),
                  rec.table.end());
  rec.coefficientChecksum = valueChecksum(chosenValues.data(), n);
  return stream;
}

// The truncation table (stored size, then down by sqrt(2) per point, and
// the reference cut) with the errors measured at each cut, in one decoding
// pass; refValues receives the coefficients at the reference cut, values
// those of the whole stream.
void Encoder::Impl::measureCuts(const double* X, const std::vector<uint8_t>& stream, FrameRecord& rec,
                                std::vector<double>& refValues) {
  const size_t refCut = options.referenceBitsPerVertex > 0
                          ? std::min(stream.size(), bytesFor(options.referenceBitsPerVertex))
                          : stream.size();
  rec.geometryBytes = uint32_t(stream.size());
  rec.referenceBytes = uint32_t(refCut);
  std::vector<size_t> cuts;
  uint64_t c = stream.size();
  for (int k = 0; k < options.truncationPoints; ++k, c = format::nextTruncationCut(c)) {
    if (c < 8 && k > 0) break;
    cuts.push_back(size_t(c));
  }
  rec.tableAnchor = 0;  // the stored size
  rec.tableFirst = 1;
  cuts.push_back(refCut);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  const size_t n = model.numCoefficients();
  refValues.assign(n, 0.0);
  BitplaneDecoder::decode(stream.data(), stream.size(), rec.maxAbs, model.layout, values.data(), cuts,
                          [&](size_t k, const double* v) {
                            if (cuts[k] == refCut) std::copy(v, v + n, refValues.begin());
                            const FrameError e = frameError(X, reconstruct(v).data(), V);
                            rec.table.push_back({uint32_t(cuts[k]), float(e.rmse), float(e.maxError)});
                          });
  rec.coefficientChecksum = valueChecksum(values.data(), n);
}

// Under a whole-run target: the squared error per vertex at which this
// frame's rate-distortion curve has the run's slope lambda (bits per unit
// of squared error per vertex).  Equal slopes spread the bits where they
// buy the most error: a frame whose error falls fast with its bytes gets
// more of them.  Between two measured cuts the curve is taken as a power
// law R = R_a (D / D_a)^beta (straight in log-log), whose slope 8 dR/dD =
// -lambda V has one solution.  lambda starts at the high-rate model's
// slope at the target, 3 / (2 ln 2 E) (three coordinates, each 1/2 log2
// of its variance over its distortion), and follows the run's mean error
// (addFrame's update).
double Encoder::Impl::equalSlopeError(const std::vector<size_t>& cuts, const std::vector<TruncationPoint>& measured,
                                      double allowed) {
  if (!(runLambda > 0)) runLambda = 3.0 / (2.0 * std::log(2.0) * allowed);
  // cuts ascend, errors fall: segment (a, b) with a the smaller cut.
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double Ra = double(cuts[k]), Rb = double(cuts[k + 1]);
    const double Da = double(measured[k].rmse) * double(measured[k].rmse);
    const double Db = double(measured[k + 1].rmse) * double(measured[k + 1].rmse);
    if (!(Ra > 0 && Db > 0 && Da > Db)) continue;
    const double beta = std::log(Rb / Ra) / std::log(Db / Da);  // < 0
    const double D = Da * std::pow(-runLambda * double(V) * Da / (8.0 * beta * Ra), 1.0 / (beta - 1.0));
    if (D <= Da && D >= Db) return D;
  }
  return allowed;
}

} // namespace awc
