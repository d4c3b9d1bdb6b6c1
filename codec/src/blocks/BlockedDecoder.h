// Decoder::Blocked: a format 8 file (BlockTable.h) read through one
// awc::Decoder per spatial block.  frame() decodes every block, puts each
// point's values where the user had them (a seam point from the first block
// holding it, then its exact seam position over it) and cells and cell
// arrays by the blocks' cell ids; blockFrame() decodes one block alone.
// Relative budgets and bounds are converted between the whole mesh's
// diagonal and each block's, so a budget means the same on every block.
#pragma once

#include "awc/Decoder.h"
#include "blocks/BlockTable.h"

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace awc {

struct Decoder::Blocked {
  std::string path;
  uint64_t fileSize = 0, tableBytes = 0;
  uint16_t major = 0;  // the file header's: 8 (format 7 streams) or 9
  BlockTable table;
  std::vector<std::unique_ptr<Decoder>> blocks;
  std::vector<double> blockDiagonal;
  double heldPerPoint = 1;                   // points the blocks hold per user point (>= 1)
  EncoderOptions options;                    // block 0's, with the user's target
  std::vector<int32_t> owner;                // per user point: the first block holding it
  std::vector<std::vector<std::pair<int64_t, int64_t>>> seamsOf;  // per block: (local point, seam index)
  std::vector<std::vector<int64_t>> ownedLocal;                   // per block: local points it owns
  std::vector<std::vector<uint8_t>> haloLocal;                    // per block: 1 for points only its halo uses
  std::vector<std::vector<int64_t>> streamCellIds;                // per block: own cells, then the halo's
  std::vector<int32_t> cellOwner;                                 // per user cell: its block
  PolygonCells cells;                        // the user's, assembled on first use
  bool cellsReady = false;
  // Closed with the object, also when the constructor throws (a member's
  // destructor runs then; the object's does not).
  std::unique_ptr<FILE, int (*)(FILE*)> file{nullptr, &std::fclose};
  std::vector<uint8_t> seamRecord;
  std::vector<double> seamPositions;
  DecodedFrame scratch;
  std::vector<DecodedFrame> scratchOf;       // per block, for frame() and arrays()

  explicit Blocked(const std::string& path);
  static bool isBlocked(const std::string& path);  // the header says major 8

  void requireFrame(int64_t i) const;
  Budget blockBudget(size_t b, const Budget& budget) const;
  void readSeams(int64_t i);
  // `to`: the caller's array destination (Decoder::setArrayDestination),
  // into which the blocks' arrays are gathered directly; null or empty,
  // into out.arrays' bytes.
  void frame(int64_t i, const Budget& budget, DecodedFrame& out, const ArrayDestination* to = nullptr);
  void arrays(int64_t i, DecodedFrame& out, const ArrayDestination* to = nullptr);
  void blockFrame(int64_t k, int64_t i, const Budget& budget, DecodedFrame& out);
  // blockFrame with frame i's seam record already read (readSeams(i)).
  void blockFrameWithSeams(int64_t k, int64_t i, const Budget& budget, DecodedFrame& out);
  // The user's arrays from the blocks' (scratchOf), and their reports
  // merged; alsoPerBlock(b) runs beside block b's share, on its thread.
  void gatherArrays(DecodedFrame& out, const std::function<void(size_t)>& alsoPerBlock,
                    const ArrayDestination* to = nullptr);
  void piece(int64_t first, int64_t last, int ghostLevels, int64_t i, const Budget& budget, PieceLayout& layout,
             DecodedFrame& out, const ArrayDestination* to = nullptr);
  void buildLayout(int64_t first, int64_t last, int ghostLevels, PieceLayout& layout);
  // Two ghost levels or more (GhostRings.cpp): the piece's blocks' own
  // cells, then the other blocks' cells within the rings, from their streams.
  void buildRingLayout(int64_t first, int64_t last, int ghostLevels, PieceLayout& layout);
  // What both layouts end with: with ghost levels, the points other pieces
  // own flagged (layout.ghostPoint); the request noted.
  void finishLayout(int64_t first, int64_t last, int ghostLevels, PieceLayout& layout) const;
  // Point id's index in the sorted layout.pointIds, or -1.
  static int64_t layoutIndex(const PieceLayout& layout, int64_t id);
  const PolygonCells& userCells();
  FieldReport storedField(int64_t i, size_t k) const;
  // Geometry reports of one block's frame in units of the whole diagonal,
  // pooled over blocks: squares of RMSE weighted by points, max of maxima.
  void pool(size_t b, const DecodedFrame& f, double& squares, DecodedFrame& out) const;
};

} // namespace awc
