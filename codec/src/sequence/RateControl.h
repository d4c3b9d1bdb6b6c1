// RateControl: how budgets and targets turn into bytes and decisions, for
// the encoder, the decoder and the field coder alike.
//   budgetBytes  bits per value (vertex, array value) -> bytes of a stream
//   kgPercent    an RMSE as the KG error of a frame of a given spread
//   meetsTarget  whether a frame's measured errors meet a per-frame target
#pragma once

#include "awc/EncoderOptions.h"

#include <cstddef>
#include <cstdint>

namespace awc {

// floor(bitsPerValue * count / 8), computed in double and saturating at
// SIZE_MAX: a huge budget means "everything", never an overflow to 0.
size_t budgetBytes(double bitsPerValue, uint64_t count);

// 100 * rmse / spread; a frame without spread (all vertices at one point)
// is 0 when exact and infinite otherwise.
double kgPercent(double rmse, double spread);

// rmse and maxError absolute; diagonal the file's; target as in
// EncoderOptions::targetError.  FixedBitsPerVertex has no error target.
bool meetsTarget(RateMode mode, double target, double rmse, double maxError, double spread, double diagonal);

// The measured error over the target, in the mode's own measure (<= 1
// meets it; infinity for a frame without spread under a KG target that is
// not exact): what the encoder interpolates between measured cuts.
double targetRatio(RateMode mode, double target, double rmse, double maxError, double spread, double diagonal);

} // namespace awc
