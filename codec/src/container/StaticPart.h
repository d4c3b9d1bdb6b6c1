// The STAT section: everything a decoder needs once per file.
#pragma once

#include "transform/ParametricGeometry.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace awc {

struct StaticPart {
  PolygonCells cells;
  std::vector<uint8_t> quadSplits;
  // One spatial block (the format has room for several).
  ParametricQuantizer quantizer;
  std::vector<uint8_t> geometry;         // coded parametric frame
  std::vector<uint8_t> hierarchyRecord;  // ProgressiveHierarchy::serialize()
};

struct StaticPartSizes {
  uint64_t connectivity = 0, geometry = 0, hierarchy = 0;
};

std::vector<uint8_t> encodeStaticPart(const StaticPart& s, StaticPartSizes& sizes);
StaticPart decodeStaticPart(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells);

} // namespace awc
