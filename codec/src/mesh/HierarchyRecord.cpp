// The stored form of a ProgressiveHierarchy: a few bits per removed vertex.
// Layout before zstd: varint V, varint numBatches, then per vertex varint
// (batch + 1, 0 = base), then per collapse in order the target's index in the
// removed vertex's ascending neighbour list at its level.  The targets are
// resolved by replaying the collapses, which also validates the record.
#include "awc/ProgressiveHierarchy.h"

#include "awc/Error.h"
#include "mesh/LevelMesh.h"
#include "mesh/LevelRings.h"
#include "container/ByteStream.h"
#include "entropy/Zstd.h"


#include <algorithm>

namespace awc {

namespace {
constexpr uint8_t kRecordVersion = 1;
}

std::vector<uint8_t> ProgressiveHierarchy::serialize() const {
  ByteWriter raw;
  raw.varint(uint64_t(numVertices_));
  raw.varint(uint64_t(numBatches()));
  for (int32_t v = 0; v < numVertices_; ++v) raw.varint(uint64_t(batchOf_[size_t(v)] + 1));
  for (uint32_t k : targetIndex_) raw.varint(k);

  std::vector<uint8_t> out{kRecordVersion};
  const std::vector<uint8_t> packed = zstdPack(raw.bytes());
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

ProgressiveHierarchy ProgressiveHierarchy::deserialize(const uint8_t* data, size_t size, const TriangleMesh& mesh,
                                                       LevelRings* rings) {
  const std::string what = "hierarchy record";
  ByteReader head(data, size, what);
  if (head.u8() != kRecordVersion) throw Error(what + ": unknown version");
  const uint32_t V = uint32_t(mesh.numVertices());
  // V varints of at most 5 bytes, one target varint per collapse, the counts.
  const std::vector<uint8_t> raw = zstdUnpack(data + 1, size - 1, size_t(V) * 10 + 32, what);
  ByteReader r(raw.data(), raw.size(), what);
  if (r.varint() != V)
    throw Error(what + ": written for a different mesh (vertex count does not match " + std::to_string(V) + ")");
  const uint32_t numBatches = uint32_t(r.varint(V, "batch count"));
  std::vector<int32_t> batchOf(V);
  std::vector<int32_t> perBatch(numBatches, 0);
  for (uint32_t v = 0; v < V; ++v) {
    batchOf[v] = int32_t(r.varint(numBatches, "vertex batch")) - 1;
    if (batchOf[v] >= 0) ++perBatch[size_t(batchOf[v])];
  }
  const auto& flags = mesh.vertexFlags();
  Result res;
  res.collapses.reserve(V);
  std::vector<int32_t> byBatch(numBatches + 1, 0);
  for (uint32_t b = 0; b < numBatches; ++b) {
    if (perBatch[b] == 0) throw Error(what + ": batch " + std::to_string(b) + " is empty");
    byBatch[b + 1] = byBatch[b] + perBatch[b];
  }
  std::vector<int32_t> members(size_t(byBatch.back()));
  {
    std::vector<int32_t> fill(byBatch.begin(), byBatch.end() - 1);
    for (uint32_t v = 0; v < V; ++v)
      if (batchOf[v] >= 0) members[size_t(fill[size_t(batchOf[v])]++)] = int32_t(v);
  }

  LevelMesh level(mesh);
  if (rings) rings->reserve(members.size());
  std::vector<int32_t> nb, marked(V, -1);
  res.targetIndex.reserve(V);
  for (uint32_t b = 0; b < numBatches; ++b) {
    std::vector<Collapse> batch;
    for (int32_t i = byBatch[b]; i < byBatch[b + 1]; ++i) {
      const int32_t v = members[size_t(i)];
      const std::string where = what + ": vertex " + std::to_string(v) + " in batch " + std::to_string(b);
      if (flags[size_t(v)] & (kIsolated | kNonManifold)) throw Error(where + " cannot be removed");
      level.sortedNeighbours(v, nb);
      if (nb.empty()) throw Error(where + ": vertex has no neighbours");
      const uint32_t k = uint32_t(r.varint(nb.size() - 1, "target index"));
      const int32_t u = nb[k];
      const char* reason = "";
      if (!level.canCollapse(v, u, &reason)) throw Error(where + ": invalid collapse (" + reason + ")");
      bool disjoint = marked[size_t(v)] != int32_t(b);
      for (int32_t x : nb) disjoint = disjoint && marked[size_t(x)] != int32_t(b);
      if (!disjoint) throw Error(where + ": overlaps another collapse of its batch");
      marked[size_t(v)] = int32_t(b);
      for (int32_t x : nb) marked[size_t(x)] = int32_t(b);
      batch.push_back({v, u});
      res.targetIndex.push_back(k);
      if (rings) rings->recordCollapse(level, v);
    }
    for (const Collapse& c : batch) level.collapse(c.vertex, c.target);
    res.collapses.insert(res.collapses.end(), batch.begin(), batch.end());
    res.batchOffsets.push_back(int32_t(res.collapses.size()));
  }
  if (r.remaining() != 0) throw Error(what + ": trailing bytes");
  ProgressiveHierarchy h = fromCollapses(int32_t(V), std::move(res));
  if (rings) rings->recordBase(level, h.baseVertices());
  return h;
}

} // namespace awc
