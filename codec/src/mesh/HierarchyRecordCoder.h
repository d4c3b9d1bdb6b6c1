// The hierarchy record's symbols and their two stored forms.
//
// What a record says: per vertex its batch + 1 (0: a base vertex), in vertex
// order, and per collapse (batch by batch, each batch's vertices ascending)
// the target's index in the removed vertex's ascending neighbour list at
// its level.  The replay (HierarchyRecord.cpp) resolves and checks them.
//
// Version 1 (formats 3 to 13): varint V, varint batch count, the V batch
// varints and the target varints, through zstd.  Version 2 (format 14):
// varint V and batch count, then the range coder: a batch's bit length in
// an adaptive model whose context is the previous vertex's bit length (the
// user's vertex order is mostly spatial, and neighbours' batches alike),
// the bits below its leading one in a binary tree of adaptive models per
// length (bypass beyond six); a target index in an adaptive model of 16
// values and an escape.  On the benchmark meshes 0.8-1.5 bits per vertex
// below version 1 (DESIGN.md, "Static part").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace awc {

struct RecordSymbols {
  uint32_t numVertices = 0, numBatches = 0;
  std::vector<uint32_t> batchPlusOne;  // per vertex, <= numBatches
  std::vector<uint32_t> targets;       // per collapse, in the record's order
};

constexpr uint8_t kRecordVersionZstd = 1;
constexpr uint8_t kRecordVersionRange = 2;

// The stored record, its version byte first (version 2).
std::vector<uint8_t> encodeRecordSymbols(const RecordSymbols& s);
// Either version; throws awc::Error naming `what` where the bytes end early,
// a value is out of range, or the record is for another vertex count.
// Targets are only range-checked by the replay (it knows the neighbours).
RecordSymbols decodeRecordSymbols(const uint8_t* data, size_t size, uint32_t numVertices, const std::string& what);

} // namespace awc
