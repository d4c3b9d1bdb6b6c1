// Batched half-edge-collapse simplification of the parametric mesh
// (paper 3.2, DESIGN 2.1).  Each batch: every removable vertex proposes its
// cheapest valid collapse (memoryless quadric of its current triangles), the
// proposals are taken greedily by cost while their closed one-rings stay
// disjoint, then the whole batch is collapsed at once.
#include "awc/ProgressiveHierarchy.h"

#include "awc/Error.h"
#include "mesh/LevelMesh.h"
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

  double meanEdgeLength() const {
    double sum = 0;
    int64_t count = 0;
    for (int32_t v = 0; v < level_.numVertices(); ++v)
      for (int32_t t : level_.trianglesOf(v)) {
        const auto& tr = level_.triangle(t);
        if (tr[0] != v) continue;  // each triangle once
        sum += norm(p(tr[1]) - p(tr[0])) + norm(p(tr[2]) - p(tr[1])) + norm(p(tr[0]) - p(tr[2]));
        count += 3;
      }
    return count ? sum / double(count) : 0;
  }

  // The cheapest valid collapse of v within the edge-length cap.
  Proposal propose(int32_t v, double cap) const {
    Proposal best;
    const auto& ts = level_.trianglesOf(v);
    thread_local std::vector<int32_t> ring;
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
    for (const auto& [cost, u] : candidates) {
      if (geometryValid(v, u, cap) && level_.canCollapse(v, u)) {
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

  ProgressiveHierarchy::Result run() {
    const int32_t V = mesh_.numVertices();
    const auto& flags = mesh_.vertexFlags();
    const auto& comp = mesh_.vertexComponent();
    std::vector<int32_t> compAlive(size_t(std::max(mesh_.diagnostics().components, 1)), 0);
    for (int32_t v = 0; v < V; ++v)
      if (comp[size_t(v)] >= 0) ++compAlive[size_t(comp[size_t(v)])];

    ProgressiveHierarchy::Result out;
    std::vector<Proposal> proposals(static_cast<size_t>(V));
    std::vector<int32_t> order, marked(size_t(V), -1), ring;
    const int32_t base = std::max<int32_t>(opt_.baseVerticesPerComponent, 4);
    for (int32_t batch = 0;; ++batch) {
      double cap = opt_.edgeLengthCapFactor * meanEdgeLength();
      int32_t found = 0;
      // Relax the cap further when it blocks every collapse of this level.
      for (int attempt = 0; attempt < 4 && found == 0; ++attempt, cap *= 2) {
        if (attempt == 3) cap = std::numeric_limits<double>::infinity();
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : found)
        for (int32_t v = 0; v < V; ++v) {
          proposals[size_t(v)] = Proposal{};
          if (!level_.alive(v) || (flags[size_t(v)] & (kIsolated | kNonManifold)) ||
              compAlive[size_t(comp[size_t(v)])] <= base)
            continue;
          proposals[size_t(v)] = propose(v, cap);
          found += proposals[size_t(v)].target >= 0;
        }
      }
      if (found == 0) break;

      order.clear();
      for (int32_t v = 0; v < V; ++v)
        if (proposals[size_t(v)].target >= 0) order.push_back(v);
      std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
        const double ca = proposals[size_t(a)].cost, cb = proposals[size_t(b)].cost;
        return ca != cb ? ca < cb : a < b;
      });
      // Greedy selection with disjoint closed one-rings: no removed vertex is
      // then in another's ring or flaps, so stencils never meet.
      std::vector<Collapse> chosen;
      std::vector<std::pair<int32_t, uint32_t>> chosenIndex;
      for (int32_t v : order) {
        int32_t& left = compAlive[size_t(comp[size_t(v)])];
        if (left <= base) continue;
        level_.sortedNeighbours(v, ring);
        bool free = marked[size_t(v)] != batch;
        for (int32_t x : ring) free = free && marked[size_t(x)] != batch;
        if (!free) continue;
        marked[size_t(v)] = batch;
        for (int32_t x : ring) marked[size_t(x)] = batch;
        chosen.push_back({v, proposals[size_t(v)].target});
        chosenIndex.emplace_back(v, uint32_t(std::lower_bound(ring.begin(), ring.end(), chosen.back().target) - ring.begin()));
        --left;
      }
      std::sort(chosen.begin(), chosen.end(), [](const Collapse& a, const Collapse& b) { return a.vertex < b.vertex; });
      std::sort(chosenIndex.begin(), chosenIndex.end());
      for (const auto& vi : chosenIndex) out.targetIndex.push_back(vi.second);
      for (const Collapse& c : chosen) level_.collapse(c.vertex, c.target);
      out.collapses.insert(out.collapses.end(), chosen.begin(), chosen.end());
      out.batchOffsets.push_back(int32_t(out.collapses.size()));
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

ProgressiveHierarchy ProgressiveHierarchy::build(const TriangleMesh& mesh, const HierarchyOptions& options) {
  Simplifier s(mesh, options);
  return fromCollapses(mesh.numVertices(), s.run());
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
    for (int32_t i = batchOffsets_[size_t(b)]; i < batchOffsets_[size_t(b) + 1]; ++i)
      level.collapse(collapses_[size_t(i)].vertex, collapses_[size_t(i)].target);
  }
  if (visit) visit(numBatches(), level);
}

} // namespace awc
