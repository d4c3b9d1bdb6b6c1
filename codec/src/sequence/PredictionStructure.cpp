#include "sequence/PredictionStructure.h"

#include "awc/Error.h"

#include <algorithm>

namespace awc {

PredictionStructure::PredictionStructure(const EncoderOptions& o, int64_t first, int64_t end)
    : first_(first), end_(end), group_(usesGroups(o) ? o.groupSize : 1), keyframe_(std::max(o.keyframeInterval, 1)),
      intraOnly_(o.frameMode == FrameMode::IOnly) {
  if (end <= first) throw Error("prediction structure: empty segment");
}

// Groups restart at every keyframe: a keyframe interval that is not a
// multiple of G ends with a shorter group.
bool PredictionStructure::anchorByPosition(int64_t i) const { return (i - first_) % keyframe_ % group_ == 0; }

bool PredictionStructure::isAnchor(int64_t i) const { return anchorByPosition(i) || i == end_ - 1; }

int64_t PredictionStructure::anchorAtOrBefore(int64_t i) const {
  const int64_t k = i - first_, key = k / keyframe_ * keyframe_;
  return first_ + key + (k - key) / group_ * group_;
}

void PredictionStructure::bisectionOrder(int64_t lo, int64_t hi, std::vector<int64_t>& out) {
  if (hi - lo < 2) return;
  const int64_t mid = lo + (hi - lo) / 2;
  out.push_back(mid);
  bisectionOrder(lo, mid, out);
  bisectionOrder(mid, hi, out);
}

FrameRole PredictionStructure::role(int64_t i) const {
  FrameRole r;
  if (i < first_ || i >= end_) throw Error("prediction structure: frame outside its segment");
  if (intraOnly_ || (i - first_) % keyframe_ == 0) return r;  // I
  if (!hierarchical()) {
    r.type = FrameType::P;
    r.ref0 = i - 1;
    return r;
  }
  if (isAnchor(i)) {
    r.type = FrameType::P;
    r.ref0 = anchorAtOrBefore(i - 1);
    return r;
  }
  // Between the anchors around i, bisect down to i.
  int64_t lo = anchorAtOrBefore(i), hi = lo + 1;
  while (!isAnchor(hi)) ++hi;  // at most G - 1 steps
  r.type = FrameType::B;
  // The group's middle: the anchor before lo, unless lo is a keyframe.
  int64_t outer = (lo - first_) % keyframe_ == 0 ? -1 : anchorAtOrBefore(lo - 1);
  for (int level = 1;; ++level) {
    const int64_t mid = lo + (hi - lo) / 2;
    if (mid == i) {
      r.ref0 = lo, r.ref1 = hi, r.ref2 = outer, r.level = level;
      r.isReference = mid - lo >= 2 || hi - mid >= 2;
      return r;
    }
    outer = i < mid ? hi : lo;  // the end of [lo, hi] the half to bisect next leaves
    (i < mid ? hi : lo) = mid;
  }
}

} // namespace awc
