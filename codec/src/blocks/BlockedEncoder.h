// Encoder::Blocked: an .awc file of K spatial blocks (format 8,
// BlockTable.h).  The mesh is cut once (SpatialPartition.h); each block is
// coded by its own awc::Encoder into a temporary stream beside the target,
// and finish() puts the streams, the seam records and BLKS into the one
// file.  Relative error targets are scaled per block so that each block
// meets the user's target in units of the whole mesh's diagonal, which
// makes the whole mesh meet it too; seam points are stored exactly.
#pragma once

#include "awc/Encoder.h"
#include "blocks/BlockTable.h"
#include "blocks/SpatialPartition.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace awc {

struct Encoder::Blocked {
  std::string path;
  EncoderOptions options;  // the user's
  SpatialPartition part;
  BlockTable table;
  std::vector<std::unique_ptr<Encoder>> inner;
  std::vector<std::string> innerPaths;
  std::vector<double> blockDiagonal;
  std::vector<std::vector<uint8_t>> seamRecords;
  EncoderStats stats;
  int64_t frames = 0;
  bool finished = false;
  std::vector<EncoderOptions> innerOptions;
  std::vector<std::vector<int64_t>> streamCellIds;  // per block: its own cells, then its halo's
  // Per-frame scratch, reused: each block's positions, the seams.
  std::vector<std::vector<double>> scratchOf;
  std::vector<double> seam;

  Blocked(const std::string& path, const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
          const EncoderOptions& options, const std::vector<FieldInfo>& fields, int blocks);
  ~Blocked();
  void addFrame(double time, const double* X, const std::vector<DataArray>& arrays);
  const EncoderStats& finish();
  void removeStreams();
  // fn(block, its scratch) for every block, on the pool's threads; the
  // first block's error, named, is thrown after all of them ran.
  void forEachBlock(const std::function<void(size_t, std::vector<double>&)>& fn);
};

} // namespace awc
