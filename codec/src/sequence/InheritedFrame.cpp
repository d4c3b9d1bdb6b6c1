#include "sequence/InheritedFrame.h"

#include "container/StaticPart.h"
#include "mesh/Vec3.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <utility>

namespace awc {
namespace {

double edgeLength(const double* p, int64_t a, int64_t b) { return norm(load3(p, a) - load3(p, b)); }

// The unique edges of the triangles, as vertex pairs (a < b).
std::vector<std::pair<int64_t, int64_t>> edgesOf(const std::vector<int32_t>& tris) {
  std::vector<std::pair<int64_t, int64_t>> e;
  e.reserve(tris.size());
  for (size_t t = 0; t < tris.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const int64_t a = tris[t + size_t(k)], b = tris[t + size_t((k + 1) % 3)];
      e.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  return e;
}

// Old vertices (< kept) near v in the new mesh: breadth first over its
// edges, up to three rings or until eight are found.
std::vector<int64_t> oldNeighbours(const std::vector<std::vector<int64_t>>& adjacency, int64_t v, int64_t kept) {
  std::vector<int64_t> found, frontier = {v}, seen = {v};
  for (int ring = 0; ring < 3 && found.size() < 8; ++ring) {
    std::vector<int64_t> next;
    for (int64_t a : frontier)
      for (int64_t b : adjacency[size_t(a)]) {
        if (std::find(seen.begin(), seen.end(), b) != seen.end()) continue;
        seen.push_back(b);
        next.push_back(b);
        if (b < kept) found.push_back(b);
      }
    frontier = std::move(next);
  }
  return found;
}

// Where the similarity transform that best maps X[ids] onto P[ids] (least
// squares, Kabsch with scale) takes x; false for a degenerate neighbourhood.
bool mapPoint(const double* X, const double* P, const std::vector<int64_t>& ids, const double* x, double* out) {
  if (ids.size() < 3) return false;
  Eigen::Vector3d cx = Eigen::Vector3d::Zero(), cp = Eigen::Vector3d::Zero();
  for (int64_t i : ids) cx += Eigen::Vector3d(X + 3 * i), cp += Eigen::Vector3d(P + 3 * i);
  cx /= double(ids.size()), cp /= double(ids.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double spread = 0;
  for (int64_t i : ids) {
    const Eigen::Vector3d a = Eigen::Vector3d(X + 3 * i) - cx, b = Eigen::Vector3d(P + 3 * i) - cp;
    H += a * b.transpose();
    spread += a.squaredNorm();
  }
  if (!(spread > 0)) return false;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(1) > 1e-9 * sv(0))) return false;  // collinear neighbours: no plane to map
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  const double scale = (sv(0) + sv(1) + D(2, 2) * sv(2)) / spread;
  const Eigen::Vector3d y = cp + scale * (R * (Eigen::Vector3d(x) - cx));
  for (int k = 0; k < 3; ++k) out[k] = y(k);
  return std::isfinite(y(0)) && std::isfinite(y(1)) && std::isfinite(y(2));
}

// A triangle the transform cannot use: twice its area at most `tiny`
// (1e-10 x the frame's squared bounding-box diagonal).
bool degenerate(const double* P, const int32_t* tri, double tiny) {
  return !(2 * triangleArea(P, tri[0], tri[1], tri[2]) > tiny);
}

double degeneracyThreshold(const std::vector<double>& positions) {
  const double d = boundingBoxDiagonal(positions.data(), int64_t(positions.size() / 3));
  return 1e-10 * d * d;
}

// A new vertex of a tear is a twin of an old one, where the cut just
// opened: on a coarse grid (automatic ParametricBits) it can land on the
// same grid point as a neighbour, or on the line through two, and leave a
// degenerate triangle.  The decoder reads the added vertices' grid
// positions as stored, so the encoder may move one: each added vertex in
// a degenerate triangle tries the grid points one step away (26), then
// two steps away along the same directions, in a fixed order, and keeps
// the first that leaves none of its triangles degenerate.
void separateOnTheGrid(const std::vector<int32_t>& t, const ParametricQuantizer& quantizer, int64_t kept,
                       InheritedFrame& out) {
  const int64_t numPoints = int64_t(out.positions.size() / 3);
  std::vector<std::vector<size_t>> trianglesOf(static_cast<size_t>(numPoints - kept));
  for (size_t k = 0; k < t.size(); k += 3)
    for (int c = 0; c < 3; ++c)
      if (t[k + size_t(c)] >= kept) trianglesOf[size_t(t[k + size_t(c)] - kept)].push_back(k);
  const double tiny = degeneracyThreshold(out.positions);
  const double* P = out.positions.data();
  auto sound = [&](int64_t v) {
    for (size_t k : trianglesOf[size_t(v - kept)])
      if (degenerate(P, &t[k], tiny)) return false;
    return true;
  };
  const int64_t top = (int64_t(1) << quantizer.bits) - 1;
  for (int64_t v = kept; v < numPoints; ++v) {
    if (sound(v)) continue;
    int64_t* g = &out.added[size_t(3 * (v - kept))];
    const int64_t base[3] = {g[0], g[1], g[2]};
    bool fixed = false;
    for (int step = 1; step <= 2 && !fixed; ++step)
      for (int d = 0; d < 27 && !fixed; ++d) {
        const int64_t o[3] = {int64_t(d % 3 - 1) * step, int64_t(d / 3 % 3 - 1) * step, int64_t(d / 9 - 1) * step};
        if (o[0] == 0 && o[1] == 0 && o[2] == 0) continue;
        for (int c = 0; c < 3; ++c) {
          g[c] = std::clamp<int64_t>(base[c] + o[c], 0, top);
          out.positions[size_t(3 * v + c)] = quantizer.origin[c] + double(g[c]) * quantizer.step;
        }
        fixed = sound(v);
      }
    if (!fixed)
      for (int c = 0; c < 3; ++c) {
        g[c] = base[c];
        out.positions[size_t(3 * v + c)] = quantizer.origin[c] + double(g[c]) * quantizer.step;
      }
  }
}

} // namespace

bool inheritParametricFrame(const std::vector<double>& previous, const ParametricQuantizer& quantizer,
                            const TriangleMesh& actual, InheritedFrame& out) {
  const int64_t numPoints = actual.numVertices();
  const double* first = actual.positions().data();
  const int64_t previousPoints = int64_t(previous.size() / 3);
  const int64_t kept = std::min(numPoints, previousPoints);
  // Mostly new vertices: not a continuation.
  if (numPoints < 3 || kept < 3 || numPoints - kept > kept / 2) return false;
  const std::vector<std::pair<int64_t, int64_t>> edges = edgesOf(actual.triangles());
  if (edges.empty()) return false;

  out.keptVertices = kept;
  out.positions.assign(previous.begin(), previous.begin() + 3 * kept);
  out.added.clear();
  if (numPoints > kept) {
    std::vector<std::vector<int64_t>> adjacency(static_cast<size_t>(numPoints));
    for (const auto& [a, b] : edges) adjacency[size_t(a)].push_back(b), adjacency[size_t(b)].push_back(a);
    std::vector<double> placed(3 * size_t(numPoints - kept));
    for (int64_t v = kept; v < numPoints; ++v)
      if (!mapPoint(first, previous.data(), oldNeighbours(adjacency, v, kept), first + 3 * v,
                    placed.data() + 3 * (v - kept)))
        return false;  // a new vertex with no old surface around it: not a cut
    out.added = quantizer.quantize(placed.data(), numPoints - kept);
    const std::vector<double> q = quantizer.dequantize(out.added);
    out.positions.insert(out.positions.end(), q.begin(), q.end());
    separateOnTheGrid(actual.triangles(), quantizer, kept, out);
  }

  // A sound parametric frame for the triangulation the segment is coded on
  // (the first frame's, whose quad diagonals are stored): no triangle is
  // degenerate on it, and it is the same surface (edge lengths within a
  // factor 4 of the first frame's, nearly everywhere).
  const double tiny = degeneracyThreshold(out.positions);
  const std::vector<int32_t>& t = actual.triangles();
  const double* P = out.positions.data();
  for (size_t k = 0; k < t.size(); k += 3)
    if (degenerate(P, &t[k], tiny)) return false;
  size_t similar = 0;
  for (const auto& [a, b] : edges) {
    const double p = edgeLength(P, a, b), x = edgeLength(first, a, b);
    similar += p <= 4 * x && x <= 4 * p;
  }
  return double(similar) >= 0.95 * double(edges.size());
}

} // namespace awc
