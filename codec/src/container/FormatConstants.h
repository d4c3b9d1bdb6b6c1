// FormatConstants: every number the decoded output depends on that a file
// does not store.  They are constants of the format: the same in versions
// 3 and 4, and a change to any of them changes what existing files decode
// to, which needs a new major version (docs/FORMAT.md, "Versioning"); the
// golden-file test fails until there is one.  What a file does store (the
// encoder's options, the predictor's TransformOptions) is in HEAD instead.
#pragma once

#include <cstddef>
#include <cstdint>

namespace awc::format {

// Range coder (FORMAT.md section 8).
constexpr int kProbabilityBits = 12;          // binary models: p0 out of 4096
constexpr uint32_t kProbabilityOne = 1u << kProbabilityBits;
constexpr int kAdaptShift = 5;                // p0 moves 1/32 of the way per bit
constexpr uint32_t kRangeTop = 1u << 24;      // renormalize below this range
constexpr int kModelIncrement = 24;           // multi-symbol models: count step
constexpr int kModelLimit = 1 << 13;          // ... halved above this total

// Embedded bit-plane coder (section 9).
constexpr int kBitplaneBlock = 16;            // coefficients per block flag
constexpr size_t kBitplaneSuperBlock = 16;    // blocks per super-block flag
constexpr double kBitplaneScale = 2147483648.0;  // 2^31: magnitudes < 2^31

// Cells (section 4.1) and integers (section 11).
constexpr int kCellCache = 32;                // move-to-front list of recent vertices
constexpr int kCellCandidates = 4;            // format 9: vertices the open edges offer per index
constexpr int kCellOpenEdges = 4;             // ... open half-edges kept per vertex and direction
constexpr int64_t kMaxCellSize = 1024;        // vertices of one polygon
constexpr int kIntegerMaxLength = 62;         // |v| < 2^62
constexpr int kIntegerClasses = 3;            // context classes of the integer coder

// Predictor and local frames (section 4.5).
constexpr double kMaxCurveTurn = 0.9;         // radians: boundary corners left out of curve differences
constexpr double kMinHingeHeight = 1e-4;      // relative: flatter hinges left out of the second difference
constexpr double kLocalFrameTiny = 1e-24;     // x the ring's spread: a degenerate local frame
constexpr double kLocalFrameNormal = 1e-18;   // relative: a degenerate normal
constexpr double kBaseMotionRank = 1e-12;     // relative singular value: no reliable rotation

// Arrays (section 11): a hierarchical P entry's temporal weight is
// weight / kTemporalWeightOne, weight stored in 0..kTemporalWeightOne.
constexpr int kTemporalWeightOne = 16;

// Context layout of AxisAndLevel (section 10): 4 axes x 6 level classes,
// the four finest levels one by one.
constexpr int kAxisLevelContexts = 24;
constexpr int kFinestLevelClasses = 4;

// Frame index (section 6, format 6): the truncation cuts below a frame's
// stored size are a series c, c * s, c * s^2, ... from the frame's anchor
// c, with s = kTruncationStep / 2^16 (1/sqrt(2)), in integers so that every
// platform computes the same cuts; errors below the stored frame's are
// coded in steps of 1/kIndexErrorSteps of an octave above it.
constexpr uint64_t kTruncationStep = 46341;
constexpr int kIndexErrorSteps = 16;
// The largest error an array entry's index record can hold: its max error
// and RMSE are bfloat16s rounded up, whose largest finite value is 0x7f7f
// (3.3895314e38); the decoder refuses infinite ones.
constexpr float kLargestIndexError = 3.38953139e38f;
inline uint64_t nextTruncationCut(uint64_t c) { return (c * kTruncationStep) >> 16; }

} // namespace awc::format
