// The encoder fuzzer's segments (part of EncoderInput.h, whose tables and
// Mesh it uses): a frame whose Spec::segments entry has a kind starts a new
// segment (Encoder::startSegment) on
//  - a torn version of the current mesh: the vertices on a cut line (up to
//    16, those with cells on both sides) duplicated and appended, the cells on one side of the line
//    switched to the duplicates, and the two sides moved apart -- a mesh
//    that continues the previous one, whose segment may inherit its
//    parametric frame and stores its cells as an edit;
//  - a remeshed surface: another of the Spec's mesh kinds and sizes (the
//    encoder must see that it does not continue the previous mesh);
//  - the same mesh again (re-parametrized, or inherited unchanged).
// Tears work on any mesh, invalid cells included: an index out of range
// or a cut through nothing is input like any other.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace awc_fuzz {

enum class SegmentKind { None, Torn, Remeshed, Same };

inline SegmentKind segmentKind(const SegmentSpec& g) {
  switch (g.kind % 8) {
  case 1: case 2: case 6: return SegmentKind::Torn;
  case 3: case 7: return SegmentKind::Remeshed;
  case 4: case 5: return SegmentKind::Same;
  default: return SegmentKind::None;
  }
}
// The inheritParametricFrame argument of startSegment.
inline bool segmentInherits(const SegmentSpec& g) { return g.kind % 8 != 4 && g.kind % 8 < 6; }

// The segment spec of frame f (nullptr: no new segment).  Frame 0 never
// starts one (only its flags' bit 3 asks for a refused startSegment
// before the first frame).
inline const SegmentSpec* segmentAt(const Spec& s, size_t f) {
  if (f == 0 || f >= s.segments.size() || segmentKind(s.segments[f]) == SegmentKind::None) return nullptr;
  return &s.segments[f];
}

inline Mesh tear(const Mesh& m, const SegmentSpec& g) {
  Mesh t = m;
  const int64_t V = m.numPoints;
  if (V == 0) return t;
  if (t.opening.empty()) t.opening.assign(3 * size_t(V), 0.0);
  const int axis = g.depth >> 7 & 1, other = 1 - axis;
  const int64_t pivot = std::min<int64_t>(V - 1, int64_t(g.cut) * V / 256);
  const double c = m.points[3 * size_t(pivot) + size_t(axis)];
  double lo = INFINITY, hi = -INFINITY, extent = 0;
  {
    double alo = INFINITY, ahi = -INFINITY;
    for (int64_t v = 0; v < V; ++v) {
      const double y = m.points[3 * size_t(v) + size_t(other)], x = m.points[3 * size_t(v) + size_t(axis)];
      if (std::isfinite(y)) lo = std::min(lo, y), hi = std::max(hi, y);
      if (std::isfinite(x)) alo = std::min(alo, x), ahi = std::max(ahi, x);
    }
    if (ahi >= alo) extent = ahi - alo;
  }
  // Which side of the cut each vertex's cells lie on (a cell past the cut:
  // its centroid beyond the pivot's coordinate).
  awc::PolygonCells& cells = t.cells;
  const int64_t C = int64_t(cells.offsets.size()) - 1;
  std::vector<uint8_t> past(size_t(std::max<int64_t>(C, 0)), 0), uses(size_t(V), 0);  // uses: bit 0 before, 1 past
  auto span = [&](int64_t k, int64_t& b, int64_t& e) {
    b = std::max<int64_t>(0, cells.offsets[size_t(k)]);
    e = std::min<int64_t>(int64_t(cells.connectivity.size()), cells.offsets[size_t(k) + 1]);
  };
  for (int64_t k = 0; k < C; ++k) {
    int64_t b, e;
    span(k, b, e);
    double x = 0;
    int n = 0;
    for (int64_t i = b; i < e; ++i) {
      const int64_t v = cells.connectivity[size_t(i)];
      if (v >= 0 && v < V) x += m.points[3 * size_t(v) + size_t(axis)], ++n;
    }
    past[size_t(k)] = n > 0 && x / n > c;
    for (int64_t i = b; i < e; ++i) {
      const int64_t v = cells.connectivity[size_t(i)];
      if (v >= 0 && v < V) uses[size_t(v)] |= uint8_t(past[size_t(k)] ? 2 : 1);
    }
  }
  // The cut: the vertices on the pivot's line with cells on both sides,
  // from one edge of the mesh up to `depth`.
  const double limit = hi >= lo ? lo + (hi - lo) * double((g.depth & 127) + 1) / 128.0 : INFINITY;
  const double tol = 1e-9 * (std::fabs(c) + extent);
  std::vector<int64_t> twin(size_t(V), -1);
  int added = 0;
  for (int64_t v = 0; v < V && added < 16; ++v) {
    const double* p = &m.points[3 * size_t(v)];
    if (!(std::fabs(p[axis] - c) <= tol && p[other] <= limit && uses[size_t(v)] == 3)) continue;
    twin[size_t(v)] = t.numPoints++;
    ++added;
    t.points.insert(t.points.end(), p, p + 3);
    for (int k = 0; k < 3; ++k) {
      const double o = t.opening[3 * size_t(v) + size_t(k)];
      t.opening.push_back(o);
    }
  }
  // The cells past the cut take the duplicates.
  for (int64_t k = 0; k < C; ++k) {
    if (!past[size_t(k)]) continue;
    int64_t b, e;
    span(k, b, e);
    for (int64_t i = b; i < e; ++i) {
      int64_t& v = cells.connectivity[size_t(i)];
      if (v >= 0 && v < V && twin[size_t(v)] >= 0) v = twin[size_t(v)];
    }
  }
  // The sides move apart: the duplicates and every vertex past the cut one
  // way, the rest the other.
  const double pull = 0.5 * pick(kAmplitude, g.pull) * (m.scale == 0 ? 1 : m.scale);
  for (int64_t v = 0; v < t.numPoints; ++v) {
    const bool beyond = v >= V || m.points[3 * size_t(v) + size_t(axis)] > c;
    t.opening[3 * size_t(v) + size_t(axis)] += beyond ? pull : -pull;
  }
  return t;
}

inline Mesh remesh(const Spec& s, const SegmentSpec& g) {
  Spec r = s;
  r.meshKind = g.meshKind, r.nx = g.nx, r.ny = g.ny, r.shape = uint8_t(g.flags >> 4 & 3);
  if (!(g.flags & 2)) r.cellMuts.clear();
  return mesh(r);
}

// The mesh of the segment g starts, from the current one.
inline Mesh segmentMesh(const Spec& s, const Mesh& current, const SegmentSpec& g) {
  switch (segmentKind(g)) {
  case SegmentKind::Torn: return tear(current, g);
  case SegmentKind::Remeshed: return remesh(s, g);
  default: return current;
  }
}

// The first frame given to startSegment: the new mesh's rest shape (as
// open() is given the parametric frame), or the frame's own positions.
inline std::vector<double> segmentFirstFrame(const Spec& s, const Mesh& m, const SegmentSpec& g,
                                             const std::vector<double>& framePositions) {
  if (!(g.flags & 1)) return framePositions;
  std::vector<double> p = m.points;
  for (size_t i = 0; i < m.opening.size() && i < p.size(); ++i) p[i] += m.opening[i];
  applyCoords(s.coords, p);
  tame(p);
  return p;
}

} // namespace awc_fuzz
