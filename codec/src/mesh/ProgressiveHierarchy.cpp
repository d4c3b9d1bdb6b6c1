// Batched half-edge-collapse simplification of the parametric mesh
// (paper 3.2, DESIGN 2.1).  Each batch: every removable vertex proposes its
// cheapest valid collapse (memoryless quadric of its current triangles), the
// proposals are taken greedily by cost while their closed one-rings stay
// disjoint, then the whole batch is collapsed at once.
#include "awc/ProgressiveHierarchy.h"

#include "awc/Error.h"
#include "mesh/LevelMesh.h"
#include "mesh/LevelRings.h"
#include "mesh/Vec3.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace awc {
namespace {

struct Proposal {
  double cost = std::numeric_limits<double>::infinity();
  int32_t target = -1;
};

// Shape quality of a triangle: 1 for equilateral, 0 for degenerate.
double triangleQuality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l2 = norm2(b - a) + norm2(c - b) + norm2(a - c);
  if (!(l2 > 0)) return 0;
  return 2.0 * std::sqrt(3.0) * norm(cross(b - a, c - a)) / l2;
}

class Simplifier {
public:
  Simplifier(const TriangleMesh& mesh, const HierarchyOptions& opt)
      : mesh_(mesh), opt_(opt), level_(mesh), pos_(mesh.positions().data()) {}

  Vec3 p(int32_t v) const { return load3(pos_, v); }

  // Over the alive vertices in ascending order, each triangle once (at its
  // first vertex), summed in that order: the terms are computed on all
  // threads into slots, the sum is one thread's, so the mean is the same
  // on any thread count.
  double meanEdgeLength(const std::vector<int32_t>& alive, const std::vector<int64_t>& slot,
                        std::vector<double>& terms) const {
    const int64_t n = int64_t(alive.size());
    constexpr double kNotOwn = -1.0;  // a triangle counted at another vertex (a sum of lengths is never < 0)
#pragma omp parallel for schedule(static, 4096)
    for (int64_t i = 0; i < n; ++i) {
      const int32_t v = alive[size_t(i)];
      double* out = terms.data() + slot[size_t(i)];
      for (int32_t t : level_.trianglesOf(v)) {
        const auto& tr = level_.triangle(t);
        *out++ = tr[0] != v ? kNotOwn : norm(p(tr[1]) - p(tr[0])) + norm(p(tr[2]) - p(tr[1])) + norm(p(tr[0]) - p(tr[2]));
      }
    }
    double sum = 0;
    int64_t count = 0;
    for (int64_t i = 0; i < n; ++i) {
      const double* term = terms.data() + slot[size_t(i)];
      for (int64_t k = 0, m = slot[size_t(i) + 1] - slot[size_t(i)] - 1; k < m; ++k)  // its triangle count
        if (term[k] != kNotOwn) sum += term[k], count += 3;
    }
    return count ? sum / double(count) : 0;
  }

  // The cheapest valid collapse of v within the edge-length cap; `sorted`
  // gets v's neighbours in ascending order when there is one.
  Proposal propose(int32_t v, double cap, std::vector<int32_t>& ring, std::vector<int32_t>& sorted) const {
    Proposal best;
    const auto& ts = level_.trianglesOf(v);
    bool boundary = false;
    if (ts.empty() || !level_.orderedRing(v, ring, boundary)) return best;
    // Memoryless quadric of v's current triangles, plus planes through the
    // boundary edges perpendicular to their triangle so outlines are kept.
    double Q[6] = {0, 0, 0, 0, 0, 0}, area = 0;
    auto addPlane = [&](const Vec3& n, double w) {
      Q[0] += w * n.x * n.x, Q[1] += w * n.x * n.y, Q[2] += w * n.x * n.z;
      Q[3] += w * n.y * n.y, Q[4] += w * n.y * n.z, Q[5] += w * n.z * n.z;
    };
    const Vec3 pv = p(v);
    if (boundary) {
      const Vec3 in = pv - p(ring.back()), out = p(ring.front()) - pv;
      const double c = dot(in, out) / (norm(in) * norm(out));
      if (!(c > std::cos(opt_.boundaryCornerAngle))) return best;
    }
    for (int32_t t : ts) {
      const auto& tr = level_.triangle(t);
      const Vec3 n2 = cross(p(tr[1]) - p(tr[0]), p(tr[2]) - p(tr[0]));
      const double a = 0.5 * norm(n2);
      if (a <= 0) continue;
      addPlane(n2 / (2 * a), a);
      area += a;
      if (boundary) {
        for (int s = 0; s < 3; ++s) {
          const int32_t x = tr[size_t(s)], y = tr[size_t((s + 1) % 3)];
          int32_t o[2];
          if ((x == v || y == v) && level_.opposite(x, y, o) == 1) {
            const Vec3 e = p(y) - p(x);
            const Vec3 m = cross(e, n2);
            const double lm = norm(m);
            if (lm > 0) addPlane(m / lm, norm2(e));
          }
        }
      }
    }
    if (!(area > 0)) return best;

    thread_local std::vector<std::pair<double, int32_t>> candidates;
    candidates.clear();
    for (int32_t u : ring) {
      const Vec3 d = p(u) - pv;
      const double q = Q[0] * d.x * d.x + Q[3] * d.y * d.y + Q[5] * d.z * d.z +
                       2 * (Q[1] * d.x * d.y + Q[2] * d.x * d.z + Q[4] * d.y * d.z);
      // Quadric error per unit area, plus a small length term that breaks the
      // ties of flat regions in favour of short collapses.
      candidates.emplace_back(q / area + 1e-3 * norm2(d), u);
    }
    std::sort(candidates.begin(), candidates.end());
    // One fan, no neighbour repeated: its vertices are v's neighbours.
    sorted.assign(ring.begin(), ring.end());
    std::sort(sorted.begin(), sorted.end());
    for (const auto& [cost, u] : candidates) {
      if (geometryValid(v, u, cap) && level_.canCollapse(v, u, sorted, boundary)) {
        best.cost = cost;
        best.target = u;
        break;
      }
    }
    return best;
  }

  // Edge-length cap, normal turn and triangle shape after moving v onto u.
  bool geometryValid(int32_t v, int32_t u, double cap) const {
    const Vec3 pu = p(u);
    const double cosMax = std::cos(opt_.maxNormalTurn);
    for (int32_t t : level_.trianglesOf(v)) {
      const auto& tr = level_.triangle(t);
      if (tr[0] == u || tr[1] == u || tr[2] == u) continue;
      Vec3 q[3];
      for (int s = 0; s < 3; ++s) {
        q[s] = p(tr[size_t(s)]);
        if (tr[size_t(s)] != v && norm(q[s] - pu) > cap) return false;
      }
      const Vec3 before = cross(q[1] - q[0], q[2] - q[0]);
      for (int s = 0; s < 3; ++s)
        if (tr[size_t(s)] == v) q[s] = pu;
      const Vec3 after = cross(q[1] - q[0], q[2] - q[0]);
      const double nb = norm(before), na = norm(after);
      if (!(na > 0) || !(nb > 0)) return false;
      if (dot(before, after) < cosMax * na * nb) return false;
      if (triangleQuality(q[0], q[1], q[2]) < opt_.minTriangleQuality) return false;
    }
    return true;
  }

  const LevelMesh& level() const { return level_; }

  // levelRings: each batch's rings recorded on its level before it is collapsed
  // (what LevelRings::build's replay would record), or nullptr.
  ProgressiveHierarchy::Result run(LevelRings* levelRings) {
    const int32_t V = mesh_.numVertices();
    const auto& flags = mesh_.vertexFlags();
    const auto& comp = mesh_.vertexComponent();
    std::vector<int32_t> compAlive(size_t(std::max(mesh_.diagnostics().components, 1)), 0);
    for (int32_t v = 0; v < V; ++v)
      if (comp[size_t(v)] >= 0) ++compAlive[size_t(comp[size_t(v)])];

    ProgressiveHierarchy::Result out;
    std::vector<Proposal> proposals(static_cast<size_t>(V));
    std::vector<int32_t> marked(size_t(V), -1);
    // The alive vertices in ascending order (every loop visits them in the
    // order a scan of all vertices would), and per alive vertex a slot of
    // its triangle count + 1 in `rings` (its sorted neighbours, written
    // where it proposes) and in `terms` (meanEdgeLength's).
    std::vector<int32_t> alive(static_cast<size_t>(V));
    std::iota(alive.begin(), alive.end(), 0);
    std::vector<int64_t> slot;
    std::vector<int32_t> rings, ringSize(size_t(V), 0);
    std::vector<double> terms;
    std::vector<std::pair<double, int32_t>> order;
    std::vector<LevelRings> parts;
    if (levelRings) levelRings->reserve(size_t(V));
    const int32_t base = std::max<int32_t>(opt_.baseVerticesPerComponent, 4);
    for (int32_t batch = 0;; ++batch) {
      const int64_t n = int64_t(alive.size());
      slot.resize(size_t(n) + 1);
      slot[0] = 0;
      for (int64_t i = 0; i < n; ++i) slot[size_t(i) + 1] = slot[size_t(i)] + int64_t(level_.trianglesOf(alive[size_t(i)]).size()) + 1;
      rings.resize(size_t(slot[size_t(n)]));
      terms.resize(size_t(slot[size_t(n)]));
      double cap = opt_.edgeLengthCapFactor * meanEdgeLength(alive, slot, terms);
      int32_t found = 0;
      // Relax the cap further when it blocks every collapse of this level.
      for (int attempt = 0; attempt < 4 && found == 0; ++attempt, cap *= 2) {
        if (attempt == 3) cap = std::numeric_limits<double>::infinity();
#pragma omp parallel reduction(+ : found)
        {
          std::vector<int32_t> ring, sorted;
#pragma omp for schedule(dynamic, 256)
          for (int64_t i = 0; i < n; ++i) {
            const int32_t v = alive[size_t(i)];
            proposals[size_t(v)] = Proposal{};
            if ((flags[size_t(v)] & (kIsolated | kNonManifold)) || compAlive[size_t(comp[size_t(v)])] <= base) continue;
            proposals[size_t(v)] = propose(v, cap, ring, sorted);
            if (proposals[size_t(v)].target < 0) continue;
            std::copy(sorted.begin(), sorted.end(), rings.begin() + slot[size_t(i)]);
            ringSize[size_t(v)] = int32_t(sorted.size());
            ++found;
          }
        }
      }
      if (found == 0) break;

      // By cost, ties by vertex: the same order on any thread count.
      order.clear();
      for (int64_t i = 0; i < n; ++i) {
        const int32_t v = alive[size_t(i)];
        if (proposals[size_t(v)].target >= 0) order.emplace_back(proposals[size_t(v)].cost, int32_t(i));
      }
      std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
        return a.first != b.first ? a.first < b.first : a.second < b.second;
      });
      // Greedy selection with disjoint closed one-rings: no removed vertex is
      // then in another's ring or flaps, so stencils never meet.
      std::vector<Collapse> chosen;
      std::vector<std::pair<int32_t, uint32_t>> chosenIndex;
      for (const auto& [cost, i] : order) {
        const int32_t v = alive[size_t(i)];
        int32_t& left = compAlive[size_t(comp[size_t(v)])];
        if (left <= base) continue;
        const int32_t* ring = rings.data() + slot[size_t(i)];
        const int32_t* ringEnd = ring + ringSize[size_t(v)];
        bool free = marked[size_t(v)] != batch;
        for (const int32_t* x = ring; x != ringEnd; ++x) free = free && marked[size_t(*x)] != batch;
        if (!free) continue;
        marked[size_t(v)] = batch;
        for (const int32_t* x = ring; x != ringEnd; ++x) marked[size_t(*x)] = batch;
        chosen.push_back({v, proposals[size_t(v)].target});
        chosenIndex.emplace_back(v, uint32_t(std::lower_bound(ring, ringEnd, chosen.back().target) - ring));
        --left;
      }
      std::sort(chosen.begin(), chosen.end(), [](const Collapse& a, const Collapse& b) { return a.vertex < b.vertex; });
      if (levelRings) levelRings->recordBatch(level_, chosen.data(), chosen.size(), parts);
      std::sort(chosenIndex.begin(), chosenIndex.end());
      for (const auto& vi : chosenIndex) out.targetIndex.push_back(vi.second);
      level_.collapseBatch(chosen.data(), chosen.size());
      out.collapses.insert(out.collapses.end(), chosen.begin(), chosen.end());
      out.batchOffsets.push_back(int32_t(out.collapses.size()));
      alive.erase(std::remove_if(alive.begin(), alive.end(), [&](int32_t v) { return !level_.alive(v); }), alive.end());
    }
    return out;
  }

private:
  const TriangleMesh& mesh_;
  HierarchyOptions opt_;
  LevelMesh level_;
  const double* pos_;
};

} // namespace

ProgressiveHierarchy ProgressiveHierarchy::build(const TriangleMesh& mesh, const HierarchyOptions& options,
                                                 LevelRings* rings) {
  Simplifier s(mesh, options);
  if (rings) *rings = LevelRings{};
  ProgressiveHierarchy h = fromCollapses(mesh.numVertices(), s.run(rings));
  if (rings) rings->recordBase(s.level(), h.baseVertices());
  return h;
}

ProgressiveHierarchy ProgressiveHierarchy::fromCollapses(int32_t numVertices, Result result) {
  ProgressiveHierarchy h;
  h.numVertices_ = numVertices;
  h.collapses_ = std::move(result.collapses);
  h.batchOffsets_ = std::move(result.batchOffsets);
  h.targetIndex_ = std::move(result.targetIndex);
  if (h.targetIndex_.size() != h.collapses_.size()) throw Error("hierarchy: target index count mismatch");
  h.batchOf_.assign(size_t(numVertices), -1);
  for (int32_t b = 0; b + 1 < int32_t(h.batchOffsets_.size()); ++b)
    for (int32_t i = h.batchOffsets_[size_t(b)]; i < h.batchOffsets_[size_t(b) + 1]; ++i)
      h.batchOf_[size_t(h.collapses_[size_t(i)].vertex)] = b;
  for (int32_t v = 0; v < numVertices; ++v)
    if (h.batchOf_[size_t(v)] < 0) h.baseVertices_.push_back(v);
  return h;
}

void ProgressiveHierarchy::replay(const TriangleMesh& mesh,
                                  const std::function<void(int32_t, const LevelMesh&)>& visit) const {
  if (mesh.numVertices() != numVertices_)
    throw Error("hierarchy: built for " + std::to_string(numVertices_) + " vertices, mesh has " +
                std::to_string(mesh.numVertices()));
  LevelMesh level(mesh);
  for (int32_t b = 0; b < numBatches(); ++b) {
    if (visit) visit(b, level);
    level.collapseBatch(collapses_.data() + batchOffsets_[size_t(b)],
                        size_t(batchOffsets_[size_t(b) + 1] - batchOffsets_[size_t(b)]));
  }
  if (visit) visit(numBatches(), level);
}

} // namespace awc
