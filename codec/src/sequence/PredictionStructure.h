// PredictionStructure: which frames a frame is predicted from, derived the
// same way by encoder and decoder from the header's options and the
// segment's extent (nothing of it is stored but the frame types, which the
// reader checks against it).
//
// Chain (groupSize <= 1, the only structure before format 7): an I-frame
// every keyframeInterval frames, each other frame a P-frame on the one
// before it.
//
// Hierarchical groups (format 7, groupSize G >= 2): the anchors are the
// segment's keyframes (every keyframeInterval frames from its first), the
// frames at multiples of G after each keyframe, and its last frame.  An anchor is an I-frame at a multiple
// of the keyframe interval, else a P-frame on the anchor before it.  The
// frames between two anchors lo < hi are B-frames, coded by bisection:
// mid = (lo + hi) / 2 is predicted from lo and hi (interpolated at its
// time), then each half the same way, depth first.  A frame is thus
// reached from its keyframe through the anchors before it and at most
// ceil(log2 G) B-frames; a B-frame whose half has no frame between its
// ends is no frame's reference (a leaf), so any cut of it decodes without
// drift.
#pragma once

#include "awc/EncoderOptions.h"
#include "container/AwcFile.h"

#include <cstdint>
#include <vector>

namespace awc {

struct FrameRole {
  FrameType type = FrameType::I;
  int64_t ref0 = -1;      // P: the frame it is predicted from; B: the earlier reference
  int64_t ref1 = -1;      // B: the later reference
  // B (format 12): the far end of the interval the bisection halved to
  // reach [ref0, ref1] (for the middle of a group, the anchor before
  // ref0), through which a quadratic interpolates; -1 where there is none
  // (the middle of a group that starts at a keyframe).  Always on the
  // frame's way from its keyframe, so using it replays no other stream.
  int64_t ref2 = -1;
  bool isReference = true;  // some frame is predicted from it
  int level = 0;          // B: depth of the bisection (1: the middle of a group)
};

class PredictionStructure {
public:
  // Frames [first, end) of one segment.
  PredictionStructure(const EncoderOptions& o, int64_t first, int64_t end);
  PredictionStructure() : first_(0), end_(1), group_(1), keyframe_(1), intraOnly_(false) {}
  bool hierarchical() const { return group_ >= 2; }
  bool isAnchor(int64_t i) const;
  FrameRole role(int64_t i) const;
  // The anchor at or before i (i itself for an anchor).
  int64_t anchorAtOrBefore(int64_t i) const;
  // The frames of (lo, hi) in coding order, lo and hi anchors (or a pair
  // bisection reaches): depth-first bisection.
  static void bisectionOrder(int64_t lo, int64_t hi, std::vector<int64_t>& out);
  // Whether an anchor may be the last frame of its segment only (the
  // encoder learns that a segment ends when the next one starts).
  bool anchorByPosition(int64_t i) const;

private:
  int64_t first_, end_, group_, keyframe_;
  bool intraOnly_;
};

// True when the options give the format-7 hierarchical structure.
inline bool usesGroups(const EncoderOptions& o) { return o.frameMode == FrameMode::PFrames && o.groupSize >= 2; }

} // namespace awc

namespace awc {

// A B-frame's weight of its later reference, from the time values.
inline double interpolationWeight(double t, double t0, double t1) { return (t - t0) / (t1 - t0); }
// A B-frame's quadratic through its references (t0, t1) and the third
// (t2), at t: the weights of R0, R1 and R2 (Lagrange).
inline void quadraticWeights(double t, double t0, double t1, double t2, double out[3]) {
  out[0] = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2));
  out[1] = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2));
  out[2] = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1));
}
// A second-order P-anchor's extrapolation factor R0 + a (R0 - R00).
inline double extrapolationFactor(double t, double t0, double t00) { return (t - t0) / (t0 - t00); }

} // namespace awc
