// The writer under MPI with spatial blocks: each rank encodes its share of
// the blocks (block b on the rank whose range [K r / P, K (r + 1) / P)
// holds it, as the reader shares them out), rank 0 cuts the merged mesh,
// stores the seams and puts the one file together (awc/BlockedEncoding.h).
//
// These classes only pack what travels between the ranks into bundles of
// bytes; vtkAWCWriterPieces.cxx sends them.  A bundle is a list of
// entries (kind, block, length, the codec's message).  A rank's result is
// a list of (block, its figures, its stream's bytes).
#pragma once

#include "awc/BlockedEncoding.h"
#include "awc/DataArray.h"
#include "awc/Encoder.h"
#include "awc/EncoderOptions.h"
#include "awc/FieldCoding.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace awc_vtk {

// The first block of rank r of `ranks` (block count K): K r / ranks.
int firstBlockOfRank(int rank, int blocks, int ranks);

// Rank 0's side: the cut, each rank's queued messages, the file.
class BlocksOnRanks {
public:
  BlocksOnRanks(const std::string& path, const double* firstFrame, int64_t numPoints, const awc::PolygonCells& cells,
                const awc::EncoderOptions& options, const std::vector<awc::FieldInfo>& fields, int blocks,
                int ranks);
  int numBlocks() const { return this->File.numBlocks(); }
  // Queues each block's share of a frame for its rank (and, for the first
  // frame, its opening before it).
  void AddFrame(double time, const double* positions, const std::vector<awc::DataArray>& arrays);
  // The queued entries of `rank`, as one bundle; the queue empties.
  std::vector<char> TakeBundle(int rank);
  // results[r]: rank r's RankBlocks::Finish() packed (rank 0's own too).
  const awc::EncoderStats& Finish(const std::vector<std::vector<char>>& results);
  // After Finish(): the blocks whose streams came from other ranks.
  int FromOtherRanks() const { return this->Received; }

private:
  awc::BlockedFileEncoder File;
  int Ranks;
  bool Opened = false;
  int Received = 0;
  std::vector<std::vector<char>> Queued;  // per rank
};

// Any rank's blocks: their stream encoders, fed by bundles.
class RankBlocks {
public:
  explicit RankBlocks(std::string target) : Target(std::move(target)) {}
  ~RankBlocks();  // removes streams not handed over
  RankBlocks(const RankBlocks&) = delete;
  RankBlocks& operator=(const RankBlocks&) = delete;
  // Opens or feeds the blocks a bundle names.
  void Take(const std::vector<char>& bundle);
  // Finishes every block: (block, figures, stream bytes) packed, or where
  // `withStreams` is false (rank 0, whose streams already lie where the
  // file is put together) without the stream bytes.
  std::vector<char> Finish(bool withStreams);
  bool Empty() const { return this->Streams.empty(); }

private:
  std::string Target;
  std::vector<std::unique_ptr<awc::BlockStreamEncoder>> Streams;
  std::vector<std::string> Finished;  // stream files to remove
};

} // namespace awc_vtk
