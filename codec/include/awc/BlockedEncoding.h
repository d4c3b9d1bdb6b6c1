// A file of spatial blocks encoded by several processes (ParaView's writer
// under MPI; docs/DESIGN.md, "Spatial blocks").
//
// The process that holds the whole mesh cuts it and writes the file
// (BlockedFileEncoder).  Each block's stream is coded by a
// BlockStreamEncoder, in that process or in another one, fed with messages:
// plain bytes the caller carries between the processes.
//
//   rank 0:  BlockedFileEncoder file(path, frame0, V, cells, options, fields, K);
//            send file.openingMessage(b) to block b's process
//            per frame: file.addFrame(t, X, arrays); send file.frameMessage(b, t, X, arrays)
//   block b: BlockStreamEncoder e(awc::blockStreamPath(path, b), opening);
//            per frame: e.addFrame(message);
//            at the end: stats = e.finish(); send stats and the stream file's bytes
//   rank 0:  put block b's stream at file.streamPath(b); file.finish(allStats)
//
// Encoder with EncoderOptions::blocks > 1 runs both sides in one process,
// opened by the same messages and fed the same shares (frameShare), so a
// file encoded across processes has the bytes of the one-process file.
#pragma once

#include "awc/DataArray.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace awc {

class Encoder;
struct EncoderStats;

// Where this process writes block b's stream for the file at `target`:
// beside it, named after this process (so that processes sharing a
// directory do not collide, and a killed write's streams are recognisable).
std::string blockStreamPath(const std::string& target, int block);

class BlockedFileEncoder {
public:
  // Cuts the mesh into `blocks` blocks (> 1) and plans each block's coding.
  // Throws awc::Error for a mesh or options the codec cannot take.
  BlockedFileEncoder(const std::string& path, const double* firstFrame, int64_t numPoints, const PolygonCells& cells,
                     const EncoderOptions& options, const std::vector<FieldInfo>& fields, int blocks);
  ~BlockedFileEncoder();  // unfinished: removes the streams put at streamPath()
  BlockedFileEncoder(const BlockedFileEncoder&) = delete;
  BlockedFileEncoder& operator=(const BlockedFileEncoder&) = delete;

  int numBlocks() const;
  // What block b's encoder starts from: its options, arrays, first frame,
  // cells.  Made with the cut; handed out once per block.
  std::vector<uint8_t> openingMessage(int block);
  // Checks a frame of the whole mesh (its time, points and arrays, as the
  // one-stream encoder does) and records its seams; once per frame, before
  // its frameMessage()s.  A refused frame is not recorded: the blocks'
  // encoders never see it, and the next frame may follow.
  void addFrame(double time, const double* positions, const std::vector<DataArray>& arrays);
  // Block b's share of that frame.
  std::vector<uint8_t> frameMessage(int block, double time, const double* positions,
                                    const std::vector<DataArray>& arrays) const;
  // The same share for an encoder in this process, without the message:
  // the block's positions and its tuples of each array, into buffers the
  // caller reuses.
  void frameShare(int block, const double* positions, const std::vector<DataArray>& arrays,
                  std::vector<double>& blockPositions, std::vector<DataArray>& blockArrays) const;
  int64_t frames() const;
  // Where block b's finished stream must be when finish() is called.
  const std::string& streamPath(int block) const;
  // statsMessages[b]: block b's BlockStreamEncoder::finish().  Writes the
  // file (it appears only now) and removes the streams.
  const EncoderStats& finish(const std::vector<std::vector<uint8_t>>& statsMessages);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class BlockStreamEncoder {
public:
  // path: where the stream goes (blockStreamPath); opening: openingMessage(b).
  BlockStreamEncoder(const std::string& path, const std::vector<uint8_t>& opening);
  ~BlockStreamEncoder();  // unfinished: removes its stream
  BlockStreamEncoder(const BlockStreamEncoder&) = delete;
  BlockStreamEncoder& operator=(const BlockStreamEncoder&) = delete;

  int block() const;
  void addFrame(const std::vector<uint8_t>& frameMessage);
  // A share from frameShare() in this process.
  void addFrame(double time, const std::vector<double>& positions, const std::vector<DataArray>& arrays);
  // Finishes the stream (then at path) and returns its statistics as a message.
  std::vector<uint8_t> finish();

private:
  int block_ = 0;
  int64_t numPoints_ = 0;
  std::unique_ptr<Encoder> encoder_;
};

} // namespace awc
