// The messages between a blocked file's encoder and its blocks' stream
// encoders (awc/BlockedEncoding.h): plain bytes, so that a caller can carry
// them between processes.  They are not a file format: both ends run the
// same build, which the first bytes check (a tag and kFormatMajor), and
// every count is checked before anything is allocated by it.
#pragma once

#include "awc/DataArray.h"
#include "awc/Encoder.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace awc {

// What a block's stream encoder opens with.
struct BlockOpening {
  int block = 0;
  EncoderOptions options;          // the block's (rates and targets scaled, blocks = 1)
  std::vector<FieldInfo> fields;   // with the coding of each
  double pointRmseFactor = 1, cellRmseFactor = 1;  // BlockedEncoder.cpp says why
  std::vector<double> positions;   // the block's first frame
  PolygonCells cells;              // the block's cells, in its points' indices
};

std::vector<uint8_t> encodeBlockOpening(const BlockOpening& o);
BlockOpening decodeBlockOpening(const std::vector<uint8_t>& bytes);

// A frame's share for a block: the positions of its points (pointIds) and
// the tuples of each array it holds (its points', or its cells' cellIds).
std::vector<uint8_t> encodeBlockFrame(int block, double time, const double* positions,
                                      const std::vector<int64_t>& pointIds, const std::vector<DataArray>& arrays,
                                      const std::vector<int64_t>& cellIds);
struct BlockFrame {
  int block = 0;
  double time = 0;
  std::vector<double> positions;
  std::vector<DataArray> arrays;
};
BlockFrame decodeBlockFrame(const std::vector<uint8_t>& bytes);

// The tuples `ids` of `a` into out (ids.size() tuples): a block's share of
// a user array, for a message or for an encoder in the same process.
void copyTuples(const DataArray& a, const std::vector<int64_t>& ids, uint8_t* out);
// The same of positions (3 per point): the points `ids` of X into out.
void copyPoints(const double* X, const std::vector<int64_t>& ids, double* out);

std::vector<uint8_t> encodeBlockStats(int block, const EncoderStats& s);
EncoderStats decodeBlockStats(const std::vector<uint8_t>& bytes, int& block);

} // namespace awc
