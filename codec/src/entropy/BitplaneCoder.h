// BitplaneEncoder / BitplaneDecoder: progressive coding of one frame's
// coefficient vector (paper 4.2, DESIGN 2.5).
//
// |c_i| is quantized against max|c| to 31-bit integers.  Bit-planes are sent
// in groups (planes 30..27, then pairs, then plane 0).  Per group: for every
// block of 16 coefficients that still has insignificant ones, an adaptive
// binary flag says whether any becomes significant in this group; inside a
// flagged block each insignificant coefficient sends its most significant bit
// position within the group (or "none") with an adaptive multi-symbol model
// chosen by its context (axis x hierarchy level), and its sign as a raw bit.
// Then each plane of the group sends the refinement bits of all significant
// coefficients, raw.  The stream can be cut at any byte; the decoder
// reconstructs each coefficient at the middle of the interval its received
// bits leave open.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace awc {

struct BitplaneLayout {
  std::vector<uint8_t> context;  // per coefficient, < numContexts
  int numContexts = 1;
  // Optional, per coefficient: an earlier coefficient whose significance so
  // far selects the model of this one's significance bit (-1: none).
  std::vector<int32_t> parent;
  std::vector<int32_t> sibling;  // the same, a second one (-1: none); with parent or not at all
  size_t size() const { return context.size(); }
};

class BitplaneEncoder {
public:
  // Encodes c (layout.size() values) and returns the stream; encoding stops
  // once the stream reaches maxBytes (the stream is then cut there), or
  // after the group of planes that holds lowestPlane.
  // maxAbs receives max|c| (0 for an all-zero vector, which needs no bytes),
  // or with powerOfTwoScale the smallest power of two at or above it (what
  // format 6 stores for geometry streams).
  static std::vector<uint8_t> encode(const double* c, const BitplaneLayout& layout, double& maxAbs,
                                     size_t maxBytes = SIZE_MAX, int lowestPlane = 0, bool powerOfTwoScale = false);
};

class BitplaneDecoder {
public:
  // Decodes a (possibly cut) stream into values (layout.size()).  For each
  // byte count in snapshots (ascending), onSnapshot(k, v) receives the values
  // a stream cut at snapshots[k] would give -- one pass serves a reference
  // budget and a display budget, or every point of a truncation table.
  static void decode(const uint8_t* data, size_t size, double maxAbs, const BitplaneLayout& layout, double* values,
                     const std::vector<size_t>& snapshots = {},
                     const std::function<void(size_t, const double*)>& onSnapshot = {});
  // The same, added to values (a predicted frame's residual onto its
  // reference, in place): values[i] + decoded[i], bit for bit what a
  // decode into a buffer of its own and a sum would give.
  static void decodeAdding(const uint8_t* data, size_t size, double maxAbs, const BitplaneLayout& layout,
                           double* values);
};

} // namespace awc
