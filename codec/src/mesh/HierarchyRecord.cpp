// The stored form of a ProgressiveHierarchy: a few bits per removed vertex
// (its symbols and their coding: HierarchyRecordCoder.h).  The targets are
// resolved by replaying the collapses, which also validates the record.
#include "awc/ProgressiveHierarchy.h"

#include "awc/Error.h"
#include "mesh/HierarchyRecordCoder.h"
#include "mesh/LevelMesh.h"
#include "mesh/LevelRings.h"
#include "parallel/WorkPool.h"

#include <algorithm>
#include <atomic>

namespace awc {

namespace {
// Large batches are checked on all threads as LevelRings::build records
// them (LevelRings::kParallelBatch, in runs of LevelRings::kRun).
constexpr int32_t kParallelBatch = LevelRings::kParallelBatch;
constexpr int64_t kBatchGrain = LevelRings::kRun;

// v's ordered ring (what LevelRings records: `fan` is orderedRing's result)
// and from it v's neighbours in ascending order and whether v is on the
// boundary.  Where the ring is one fan they are its vertices and whether it
// is open; elsewhere LevelMesh's own queries answer (which give the same
// values on a fan, so the checks decide as they always have).
void ringAndNeighbours(const LevelMesh& level, int32_t v, std::vector<int32_t>& ring, bool& fan, bool& open,
                       std::vector<int32_t>& nb, bool& boundary) {
  open = false;
  fan = level.orderedRing(v, ring, open);
  if (fan) {
    nb.assign(ring.begin(), ring.end());
    std::sort(nb.begin(), nb.end());
    boundary = open;
  } else {
    level.sortedNeighbours(v, nb);
    boundary = level.isBoundaryVertex(v);
  }
}

// Checks one batch of the record's collapses against the level before it
// (which the checks only read), resolves their targets and records their
// rings; the caller then applies the batch.  Marks: a vertex the batch
// touches (a removed vertex or a neighbour) holds 2b in the sequential
// check and 2b + 1 in the parallel one, so that a batch checked again in
// order after the parallel check gave up sees none of its marks.
struct BatchCheck {
  const LevelMesh& level;
  const std::vector<uint8_t>& flags;
  const std::vector<int32_t>& members;
  const std::vector<uint32_t>& recordTargets;  // the record's, all batches in order
  LevelRings* rings;
  std::vector<int64_t> marked;
  std::vector<Collapse> batch;
  std::vector<uint32_t> targets;
  std::vector<LevelRings> parts;  // the parallel check's rings, one per run

  // In order; throws naming the first invalid collapse.
  void sequential(const std::string& what, uint32_t b, int32_t i0, int32_t n) {
    std::vector<int32_t> nb, ring;
    batch.clear();
    targets.clear();
    const int64_t tag = 2 * int64_t(b);
    for (int32_t i = i0; i < i0 + n; ++i) {
      const int32_t v = members[size_t(i)];
      auto where = [&] { return what + ": vertex " + std::to_string(v) + " in batch " + std::to_string(b); };
      if (flags[size_t(v)] & (kIsolated | kNonManifold)) throw Error(where() + " cannot be removed");
      bool fan = false, open = false, boundary = false;
      ringAndNeighbours(level, v, ring, fan, open, nb, boundary);
      if (nb.empty()) throw Error(where() + ": vertex has no neighbours");
      const uint32_t k = recordTargets[size_t(i)];
      if (k >= nb.size())
        throw Error(where() + ": target index = " + std::to_string(k) + " exceeds " + std::to_string(nb.size() - 1));
      const int32_t u = nb[k];
      const char* reason = "";
      if (!level.canCollapse(v, u, nb, boundary, &reason))
        throw Error(where() + ": invalid collapse (" + reason + ")");
      bool disjoint = marked[size_t(v)] != tag;
      for (int32_t x : nb) disjoint = disjoint && marked[size_t(x)] != tag;
      if (!disjoint) throw Error(where() + ": overlaps another collapse of its batch");
      marked[size_t(v)] = tag;
      for (int32_t x : nb) marked[size_t(x)] = tag;
      batch.push_back({v, u});
      targets.push_back(k);
      if (rings) rings->recordCollapse(level, v, ring, fan, open);
    }
  }

  // On all threads, with the same result where the batch is valid; false
  // (and nothing recorded) where any check fails.
  bool parallel(uint32_t b, int32_t i0, int32_t n) {
    targets.assign(recordTargets.begin() + i0, recordTargets.begin() + i0 + n);
    batch.resize(size_t(n));
    const int64_t runs = (n + kBatchGrain - 1) / kBatchGrain;
    if (rings && parts.size() < size_t(runs)) parts.resize(size_t(runs));
    const int64_t tag = 2 * int64_t(b) + 1;
    std::atomic<bool> failed{false};
    WorkPool::shared().parallelFor(
        runs, 1,
        [&](int64_t first, int64_t last) {
          thread_local std::vector<int32_t> nb, ring;
          // A vertex two collapses touch: whichever marks it second sees the tag.
          auto mark = [&](int32_t x) { return __atomic_exchange_n(&marked[size_t(x)], tag, __ATOMIC_RELAXED) != tag; };
          for (int64_t run = first; run < last; ++run) {
            LevelRings* part = rings ? &parts[size_t(run)] : nullptr;
            if (part) part->clearCollapses();
            for (int64_t k = run * kBatchGrain; k < std::min<int64_t>(n, (run + 1) * kBatchGrain); ++k) {
              if (failed.load(std::memory_order_relaxed)) return;
              const int32_t v = members[size_t(i0 + k)];
              level.prefetchAhead(k, n, [&](int64_t j) { return members[size_t(i0 + j)]; });
              bool ok = !(flags[size_t(v)] & (kIsolated | kNonManifold));
              bool fan = false, open = false, boundary = false;
              if (ok) ringAndNeighbours(level, v, ring, fan, open, nb, boundary);
              ok = ok && targets[size_t(k)] < nb.size();
              const int32_t u = ok ? nb[targets[size_t(k)]] : -1;
              ok = ok && level.canCollapse(v, u, nb, boundary) && mark(v);
              for (size_t j = 0; ok && j < nb.size(); ++j) ok = mark(nb[j]);
              if (!ok) {
                failed.store(true, std::memory_order_relaxed);
                return;
              }
              batch[size_t(k)] = {v, u};
              if (part) part->recordCollapse(level, v, ring, fan, open);
            }
          }
        },
        WorkPool::Split::ByThread);
    if (failed.load()) return false;
    if (rings)
      for (int64_t run = 0; run < runs; ++run) rings->append(parts[size_t(run)]);
    return true;
  }
};
} // namespace

std::vector<uint8_t> ProgressiveHierarchy::serialize() const {
  RecordSymbols s;
  s.numVertices = uint32_t(numVertices_);
  s.numBatches = uint32_t(numBatches());
  s.batchPlusOne.resize(size_t(numVertices_));
  for (int32_t v = 0; v < numVertices_; ++v) s.batchPlusOne[size_t(v)] = uint32_t(batchOf_[size_t(v)] + 1);
  s.targets = targetIndex_;
  return encodeRecordSymbols(s);
}

ProgressiveHierarchy ProgressiveHierarchy::deserialize(const uint8_t* data, size_t size, const TriangleMesh& mesh,
                                                       LevelRings* rings) {
  const std::string what = "hierarchy record";
  const uint32_t V = uint32_t(mesh.numVertices());
  const RecordSymbols symbols = decodeRecordSymbols(data, size, V, what);
  const uint32_t numBatches = symbols.numBatches;
  std::vector<int32_t> batchOf(V);
  std::vector<int32_t> perBatch(numBatches, 0);
  for (uint32_t v = 0; v < V; ++v) {
    batchOf[v] = int32_t(symbols.batchPlusOne[v]) - 1;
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
  BatchCheck check{level, flags, members, symbols.targets, rings, std::vector<int64_t>(V, -1), {}, {}, {}};
  res.targetIndex.reserve(V);
  for (uint32_t b = 0; b < numBatches; ++b) {
    const int32_t i0 = byBatch[b], n = byBatch[b + 1] - i0;
    // A large batch on all threads; where that finds anything wrong, the
    // batch again in order, which reports the first error as it always has.
    bool checked = false;
    if (n >= kParallelBatch && WorkPool::shared().threads() > 1) checked = check.parallel(b, i0, n);
    if (!checked) check.sequential(what, b, i0, n);
    res.targetIndex.insert(res.targetIndex.end(), check.targets.begin(), check.targets.end());
    level.collapseBatch(check.batch.data(), check.batch.size());
    res.collapses.insert(res.collapses.end(), check.batch.begin(), check.batch.end());
    res.batchOffsets.push_back(int32_t(res.collapses.size()));
  }
  ProgressiveHierarchy h = fromCollapses(int32_t(V), std::move(res));
  if (rings) rings->recordBase(level, h.baseVertices());
  return h;
}

} // namespace awc
