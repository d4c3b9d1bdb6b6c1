// The error values of a frame's truncation table in INDX (FORMAT.md section
// 6.2.1): bounds rounded up, coded as steps above the stored frame's RMSE,
// and (format 9) a point's steps as one byte of differences to the point
// above it.  The frame record itself is SequenceIndex.cpp.
#pragma once

#include "container/AwcFile.h"

#include <cstdint>
#include <vector>

namespace awc {

class ByteReader;
class ByteWriter;

// bfloat16 (the upper half of a float32), rounded down or up, and back.
uint16_t boundDown(float x);
uint16_t boundUp(float x);
float fromBound(uint16_t h);

// An error e >= 0 as a code above base: the reader gets back a bound >= e,
// at most 4.4 % high (or a bfloat16 rounded up where no code fits).
// putError returns what the reader gets back; code: the code byte.
float putError(ByteWriter& w, float e, float base, unsigned* code = nullptr);
float getError(ByteReader& r, float base, unsigned* code = nullptr);

// The truncation points below the stored frame (ascending cuts; `points`'
// bytes already set), their RMSE coded above the stored frame's and each
// max error above its own RMSE bound.  Format 9 writes them from the
// largest cut down, each as one byte of the two codes' differences to the
// point before it (the first: to the stored frame, whose max code is
// storedMaxCode) where they fit, a 4-bit step up in RMSE and a step of
// -8..7 in max over RMSE, else as the two codes; before 9, as the two codes
// from the smallest cut up.
void putTruncationPoints(ByteWriter& w, const std::vector<const TruncationPoint*>& points, float storedRmse,
                         unsigned storedMaxCode);
void getTruncationPoints(ByteReader& r, std::vector<TruncationPoint>& points, float storedRmse,
                         unsigned storedMaxCode, uint16_t major);

} // namespace awc
