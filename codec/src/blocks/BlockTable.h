// BlockTable: the BLKS section of a format 8 file (spatial blocks), and the
// per-frame seam records (docs/FORMAT.md, section 14).
//
//   header (major 8) | block stream 0 | ... | block stream K-1 |
//   seam record of frame 0 | ... | BLKS | trailer -> BLKS
//
// Each block stream is a whole format 7 file image (its own HEAD, STAT,
// frames, INDX and trailer) of the block's sub-mesh, decodable alone: its
// own cells, then its halo (the other blocks' cells around it, a parallel
// reader's ghost cells).  BLKS
// maps the blocks back to the user's points and cells and locates each
// frame's seam record: the exact positions of the points two or more
// blocks hold, so that blocks meet without cracks at every budget.
#pragma once

#include "container/AwcFile.h"

#include <cstdint>
#include <string>
#include <vector>

namespace awc {
constexpr int kMaxBlocks = 256;

struct BlockStream {
  uint64_t offset = 0, length = 0;  // in the file
};

struct SeamRecord {
  uint64_t offset = 0;  // in the file
  uint32_t size = 0, crc = 0;
};

struct BlockTable {
  int64_t numPoints = 0, numCells = 0;  // the user's mesh
  double diagonal = 0;                  // of the user's first frame: the unit of relative errors
  double targetError = 0;               // the user's option (each block's HEAD has its own, scaled)
  uint8_t seamBytes = 8;                // per seam coordinate: 4 (float32 input) or 8
  std::vector<BlockStream> streams;
  std::vector<std::vector<int64_t>> pointIds;      // per block: user point indices, increasing (its halo's too)
  std::vector<std::vector<int64_t>> cellIds;       // per block: its own cells' user indices, increasing
  std::vector<std::vector<int64_t>> haloCellIds;   // per block: its halo cells (other blocks' own), increasing
  std::vector<std::vector<int64_t>> haloPointIds;  // per block: the points only its halo uses, increasing
  std::vector<SeamRecord> seams;               // one per frame
  std::vector<int64_t> seamPoints;             // derived when decoded: held by >= 2 blocks, increasing
  // Derived (orderBlockPoints): per block, its points in its stream's
  // order, the user point of each local index.  Format 10: the points its
  // own cells use, then haloPointIds, each increasing (the cells coder's
  // "lowest unused point" then follows the own cells; halo points among
  // them stayed unused until the halo, which tripled a block's cells);
  // before: pointIds.
  std::vector<std::vector<int64_t>> localPointIds;
  bool ownPointsFirst = false;
  int64_t numBlocks() const { return int64_t(streams.size()); }
};

std::vector<uint8_t> encodeBlockTable(const BlockTable& t);
// Checks every count, offset and id against the file (everything before
// BLKS, which starts at tableOffset) before it allocates by it; `what`
// names the file in messages.
BlockTable decodeBlockTable(const uint8_t* data, size_t size, uint64_t tableOffset,
                            const std::string& what);

// Sets t.localPointIds (and ownPointsFirst) from pointIds and haloPointIds.
void orderBlockPoints(BlockTable& t, bool ownPointsFirst);
// Block b's local index of user point p, one of its points.
int64_t localPointIndex(const BlockTable& t, size_t b, int64_t p);

// A frame's seam positions (3 per seam point): byte-shuffled, zstd.
std::vector<uint8_t> encodeSeamRecord(const double* positions, size_t numSeamPoints, uint8_t seamBytes);
void decodeSeamRecord(const uint8_t* data, size_t size, size_t numSeamPoints, uint8_t seamBytes, double* positions,
                      const std::string& what);

} // namespace awc
