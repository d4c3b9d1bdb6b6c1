// The STAT section: everything a decoder needs once per segment (cells,
// quad diagonals, the parametric frame and the hierarchy record).
//
// From format 5 on a segment's STAT may refer to the previous segment's:
// its cells as an edit of the previous cells (a tear changes a few cells
// in place and appends some), and its parametric frame inherited (the old
// vertices keep their place, the new ones are stored).  Two source bytes
// at the start of the payload say which, so a decoder can find the chain
// of segments it needs without decoding them.
#pragma once

#include "transform/ParametricGeometry.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace awc {

enum class CellSource : uint8_t {
  Coded = 0,   // the cells coded on their own (the only kind before 5.0)
  Edited = 1,  // the previous segment's cells, some replaced, some appended
};

enum class ParametricSource : uint8_t {
  Coded = 0,      // `geometry` is the coded frame (the only kind before 5.0)
  Inherited = 1,  // the previous segment's frame and the added vertices
};

struct StaticPart {
  uint16_t formatMajor = 0;  // the file's format version, set by decodeStaticPart (the geometry's coder follows it)
  CellSource cellSource = CellSource::Coded;
  ParametricSource source = ParametricSource::Coded;
  PolygonCells cells;  // the segment's cells, whichever way they were stored
  std::vector<uint8_t> quadSplits;
  // One spatial block (the format has room for several).
  ParametricQuantizer quantizer;
  std::vector<uint8_t> geometry;  // Coded: the coded parametric frame
  // Inherited: vertices 0..keptVertices-1 sit where the previous segment's
  // vertices of the same index are; the others at the quantized positions
  // `added` (3 per vertex, on `quantizer`, which is the previous segment's).
  int64_t keptVertices = 0;
  std::vector<int64_t> added;
  std::vector<uint8_t> hierarchyRecord;  // ProgressiveHierarchy::serialize()
};

struct StaticPartSizes {
  uint64_t connectivity = 0, geometry = 0, hierarchy = 0;
  bool cellsEdited = false;
};

// What a segment's STAT may refer to: the previous segment (none for the
// first).
struct PreviousSegment {
  int64_t numPoints = 0, numCells = 0;
  const PolygonCells* cells = nullptr;  // needed to decode edited cells
};

// previous: the previous segment's cells, or nullptr (the cells are then
// coded on their own).  Edited cells are written where that is smaller.
std::vector<uint8_t> encodeStaticPart(const StaticPart& s, StaticPartSizes& sizes, const PolygonCells* previous);
// major: the file's format version (the source bytes exist from 5 on).
StaticPart decodeStaticPart(const uint8_t* data, size_t size, int64_t numPoints, int64_t numCells, uint16_t major,
                            const PreviousSegment& previous);
// The sizes of a STAT payload's parts (as encodeStaticPart reports them:
// the cells with their quad diagonals, the parametric frame, the hierarchy
// record), read from their length prefixes without decoding them.  Throws
// on a payload whose prefixes do not fit.
StaticPartSizes peekStaticPartSizes(const uint8_t* data, size_t size, uint16_t major);
// The source bytes of a format-5 STAT payload, without decoding it.
void peekSources(const uint8_t* data, size_t size, CellSource& cells, ParametricSource& frame);
// Positions of an inherited parametric frame from the previous segment's.
std::vector<double> inheritPositions(const StaticPart& s, const std::vector<double>& previous);

} // namespace awc
