// Encoder::Blocked: an .awc file of K spatial blocks (format 8,
// BlockTable.h) encoded in one process: the file's side
// (BlockedFileEncoder: the cut, the seams, the assembly) and each block's
// stream encoder (BlockStreamEncoder) side by side on the pool's threads,
// opened by the messages a parallel writer carries between processes
// (awc/BlockedEncoding.h) and fed the shares its frame messages carry, so
// both write the same bytes (BlockedEncodingTest compares them).
#pragma once

#include "awc/BlockedEncoding.h"
#include "awc/Encoder.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace awc {

struct Encoder::Blocked {
  BlockedFileEncoder file;
  std::vector<std::unique_ptr<BlockStreamEncoder>> streams;

  Blocked(const std::string& path, const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
          const EncoderOptions& options, const std::vector<FieldInfo>& fields, int blocks);
  // The blocks' shares of a frame that file.addFrame took (checked and
  // recorded), coded by their encoders.
  void codeFrame(double time, const double* X, const std::vector<DataArray>& arrays);
  const EncoderStats& finish();
  const EncoderStats& stats() const { return stats_; }
  // fn(block) for every block, on the pool's threads; the first block's
  // error, named, is thrown after all of them ran.
  void forEachBlock(const std::function<void(size_t)>& fn);

private:
  EncoderStats stats_;
  // Per block, reused from frame to frame: its share of the frame.
  std::vector<std::vector<double>> positionsOf;
  std::vector<std::vector<DataArray>> arraysOf;
};

} // namespace awc
