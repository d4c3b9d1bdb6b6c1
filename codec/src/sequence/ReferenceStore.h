// ReferenceStore: decoded frames kept as references, and the reference a
// frame's coefficients are differences to, built from them the same way by
// the encoder and the decoder (DESIGN, "Frame coding"), so the two sides
// cannot drift apart.  A reference is kept in the coefficient domain (base
// coordinates and details in local frames), where prediction is linear:
//   I-frame: M_par's base coordinates and zero details; from format 11,
//     on the parts its mask names (bit 1 + l for level l < 30, bit 31 for
//     level 30 and every finer one), M_par's own details.
//   P-frame: its reference frame R0 (PredictionStructure.h), or on the
//     parts its predictor mask names (bit 0 the base, bit 1 + l detail
//     level l, coarse to fine) the extrapolation from R0's own reference
//     R00: 2 R0 - R00 on the chain (format 6), R0 + a (R0 - R00) with a
//     from the time values between anchors (format 7).
//     From format 11 the levels its parametric mask names (as an I-frame's)
//     take M_par's details instead.
//   B-frame: R0 + w (R1 - R0), w = (t - t0) / (t1 - t0); on the parts its
//     mask names (two bits per part, 1: R0 alone,
//     2: R1 alone; from format 12 the parts are the finest levels, see
//     bPart), the nearer or farther reference itself, where the
//     motion is not smooth across the span; from format 12, 3: the
//     quadratic through R0, R1 and the frame's third reference R2
//     (PredictionStructure.h), where it is smooth enough to curve.
// Entries are owned here and keep their slots when released, so a run
// of frames allocates nothing per frame.
#pragma once

#include "awc/Decoder.h"
#include "sequence/ReferenceSlab.h"
#include "sequence/SequenceModel.h"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace awc {

// A kept reference's coefficients: nb or nd doubles of its slot in the
// store's slab (ReferenceSlab.h).
struct CoefficientSpan {
  double* p = nullptr;
  size_t n = 0;
  double* data() { return p; }
  const double* data() const { return p; }
  size_t size() const { return n; }
  const double* begin() const { return p; }
  const double* end() const { return p + n; }
  double& operator[](size_t i) { return p[i]; }
  const double& operator[](size_t i) const { return p[i]; }
};

struct StoredReference {
  int64_t frame = -1;
  Budget budget;       // decoder: the (normalized) budget its cuts came from
  bool drift = false;  // decoder: some cut on its way, its own included, was below a reference cut
  bool referencesDrift = false;  // decoder: ... on the way to its own reference
  uint64_t lastUse = 0;
  CoefficientSpan base, det;  // valid while the store is (the slot stays with the entry)
};

class ReferenceStore {
public:
  // Sizes for the model; empties the store.  parametric: M_par's positions
  // (3 per vertex), which I-frames' masks predict from; they must stay
  // valid while the store is used.
  // finestBParts: B-frame masks as format 12 reads them (bPart).
  void init(const SequenceModel& m, const double* parametric, bool finestBParts);
  void clear();
  // The bits a predictor mask may use for this model (base, then each level).
  static uint32_t allParts(const SequenceModel& m);

  StoredReference* find(int64_t frame, const Budget& budget);
  const StoredReference* find(int64_t frame, const Budget& budget) const {
    return const_cast<ReferenceStore*>(this)->find(frame, budget);
  }
  StoredReference* find(int64_t frame);  // any budget (the encoder keeps one)
  // A free entry, sized for the model (a released one when there is one).
  StoredReference& acquire(int64_t frame);
  void release(StoredReference* r);
  const std::vector<std::unique_ptr<StoredReference>>& entries() const { return live_; }

  // The predicted reference of the next frame.  `factor` < 0 selects the
  // chain's exact 2 R0 - R00.
  // An I-frame's reference: M_par's base, and (format 11) on the parts in
  // `mask` M_par's own details (bit intraPart(l) for level l; bit 0, the
  // base, never set).  Details in local frames are what a deformation
  // leaves of a surface's shape, so M_par's predict a later pose's; they
  // are computed on first use (a file whose I-frames do not use them never
  // pays for them: 24 MB at a million vertices).
  void predictIntra(const SequenceModel& m, uint32_t mask = 0);
  static int intraBit(int32_t level) { return 1 + std::min<int32_t>(level, 30); }
  static uint32_t intraPart(int32_t level) { return uint32_t(1) << intraBit(level); }
  // Every level's bit of such a mask (levels 30 and finer share bit 31).
  static uint32_t allLevels(const SequenceModel& m);
  static bool validIntraMask(const SequenceModel& m, uint32_t mask) { return (mask & (~allParts(m) | 1u)) == 0; }
  void predictP(const SequenceModel& m, const StoredReference& r0, const StoredReference* r00, uint32_t mask,
                double factor);
  // Code 3 of `choice` (format 12) takes q[0] R0 + q[1] R1 + q[2] R2,
  // the quadratic through the third reference r2 (quadraticWeights).
  void predictB(const SequenceModel& m, const StoredReference& r0, const StoredReference& r1, double w,
                uint32_t choice = 0, const StoredReference* r2 = nullptr, const double* q = nullptr);
  // The part of a B-frame's choice mask (2 bits each, kBChoiceParts of
  // them, part 0 the base) that detail level l of L is predicted under, -1
  // for none (interpolated).  Before format 12 the parts are levels 0..14,
  // the coarsest, which hold a few dozen of a mesh's details; from format
  // 12 the finest 14 levels have a part each (15 the finest) and part 1
  // holds every coarser level: there the choice reaches the details.
  int32_t bPart(int32_t l, int32_t L) const {
    if (!finestBParts_) return l + 1 < kBChoiceParts ? l + 1 : -1;
    const int32_t fromFinest = L - 1 - l;
    return fromFinest < kBChoiceParts - 2 ? kBChoiceParts - 1 - fromFinest : 1;
  }
  // Whether a B-frame choice mask is one for this model (no code on a part
  // no level uses; code 3 only where `quadratic`: a format-12 frame that
  // has a third reference).
  bool validBChoice(const SequenceModel& m, uint32_t choice, bool quadratic) const;
  static bool usesQuadratic(uint32_t choice) {
    for (int p = 0; p < kBChoiceParts; ++p)
      if (((choice >> (2 * p)) & 3u) == 3u) return true;
    return false;
  }
  static constexpr int kBChoiceParts = 16;
  const double* base() const { return base_; }
  const double* detail() const { return detail_; }  // nullptr: zero details (I-frame)
  // base/det of the frame whose coefficients are c, on the predicted reference.
  void reconstruct(const SequenceModel& m, const double* c, double* base, double* det) const {
    m.fromCoefficients(c, base_, detail_, base, det);
  }

  // Format 11: after predictP, the details of the levels in `mask` (as an
  // I-frame's) replaced by M_par's own: where a P-frame's reference frame
  // is farther from its shape than the parametric frame is (a pose that
  // comes back, a body that keeps its shape while its last frame wobbled).
  void takeParametricLevels(const SequenceModel& m, uint32_t mask);

private:
  void ensureParametricDetail(const SequenceModel& m);
  void copyParametricLevels(const SequenceModel& m, uint32_t mask);  // into predDetail_
  std::vector<std::unique_ptr<StoredReference>> live_, spare_;
  ReferenceSlab slab_;  // every entry's slot; freed by init()
  std::vector<double> intraBase_;             // M_par's base
  const double* parametric_ = nullptr;        // M_par's positions (the caller's, outlive the store)
  std::vector<double> parametricDetail_;      // M_par's details, on first use by an I-frame's mask
  std::vector<double> predBase_, predDetail_;  // a computed prediction, sized on first use
  const double* base_ = nullptr;
  const double* detail_ = nullptr;
  size_t nb_ = 0, nd_ = 0;
  bool finestBParts_ = true;
};

} // namespace awc
