// How the encoder codes a point or cell data array (a "field": velocity,
// pressure, strain, ...) and what a decoder reports about it.
//
// Floating-point arrays are coded lossily by default, with an error the
// encoder *verifies* on every value of every frame it stores; integer arrays
// and arrays marked Lossless stay bit-exact.  "Relative" targets are relative
// to the run's range so far: the largest range (max - min of the widest
// component) of any frame up to and including the one coded, stored per
// frame in the index.  Until an array first varies (a constant array, a
// body at rest or in uniform motion) that range is 0, so those frames are
// kept exactly (they cost a few bytes).  See docs/DESIGN.md, "Fields".
#pragma once

#include "awc/DataArray.h"

#include <cstdint>
#include <string>
#include <vector>

namespace awc {

enum class FieldMode : uint8_t {
  Lossless = 0,      // bit-exact
  AbsoluteMax = 1,   // |decoded - original| <= target for every value (guaranteed)
  RelativeMax = 2,   // ... <= target x the run's range so far (guaranteed)
  RelativeRmse = 3,  // RMSE over the frame's values <= target x the run's range so far (verified)
  BitsPerValue = 4,  // target bits per value (point arrays; cell arrays: at most that many)
};

struct FieldCoding {
  FieldMode mode = FieldMode::RelativeMax;
  double target = 1e-3;
  bool operator==(const FieldCoding& o) const { return mode == o.mode && target == o.target; }
};

// A per-array choice: the array named `name` (of either association when
// `anyAssociation`) is coded with `coding` instead of the default.
struct NamedFieldCoding {
  std::string name;
  Association association = Association::Point;
  bool anyAssociation = true;
  FieldCoding coding;
};

// An array of the series: its shape, and (in a file) how it was coded.
struct FieldInfo {
  std::string name;
  Association association = Association::Point;
  ValueType type = ValueType::Float32;
  int32_t components = 1;
  FieldCoding coding;  // filled in by the encoder from its options
};

FieldInfo fieldInfoOf(const DataArray& a);
// "point array 'Velocity'": how messages name an array.
std::string describeArray(const FieldInfo& f);
bool isFloatingPoint(ValueType t);

// "lossless", "abs-max:1e-3", "rel-max:1e-4", "rel-rmse:1e-4", "bpv:4".
// Throws awc::Error naming the text for anything else.
FieldCoding parseFieldCoding(const std::string& text);
std::string formatFieldCoding(const FieldCoding& c);
// Checks a coding's target (finite, positive where it must be).
void validateFieldCoding(const FieldCoding& c, const std::string& where);

// What a decoder says about one decoded array of one frame.
struct FieldReport {
  char kind = 'L';  // 'L' lossless, 'W' wavelet stream, 'H' hierarchical quantized, 'Q' quantized, 'U' unchanged
  uint32_t bytesRead = 0;     // this frame's bytes of this array that were decoded
  uint32_t bytesStored = 0;
  double range = 0;           // the run's range so far (see above)
  double maxErrorBound = 0;   // guaranteed max |error| (absolute); infinity: none at this budget
  double maxError = 0;        // the encoder's measured max |error| at the stored cut
  double rmse = 0;            // ... and RMSE
  bool drift = false;         // read below the stored cut somewhere in its chain
};

} // namespace awc
