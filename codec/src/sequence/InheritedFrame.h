// The parametric frame of a new segment, inherited from the previous one.
//
// A mesh that changes by tearing, cutting or refining keeps most of its
// vertices: Bullet's cutLink, for instance, keeps every node's index and
// appends the nodes it inserts.  Such a segment is better coded on the
// previous segment's parametric frame (the rest shape the run started
// from) than on its own first frame: the hierarchy and the predictor are
// built on an undeformed shape, as the method intends, and the frame costs
// the new vertices' coordinates instead of a coded geometry (about 20-30
// bits per vertex).  Vertex v < min(V, V_prev) keeps its index and place;
// each further vertex is placed by the similarity transform that best maps
// the old vertices near it (up to three rings, in the new cells) from the
// segment's first frame onto the previous parametric frame.  The result is
// used only where it is a sound parametric frame for the new cells: no
// degenerate triangle, and edge lengths within a factor 4 of the first
// frame's for 95 % of the edges (an unrelated remeshed surface fails this).
#pragma once

#include "transform/ParametricGeometry.h"
#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace awc {

struct InheritedFrame {
  int64_t keptVertices = 0;
  std::vector<int64_t> added;     // 3 per vertex from keptVertices on, quantized
  std::vector<double> positions;  // the whole frame, as the decoder rebuilds it
};

// previous: the previous segment's parametric frame (3 * V_prev doubles),
// quantizer: its quantizer; first: the new segment's mesh on its first
// frame, triangulated as it will be coded.  False where the new mesh does
// not continue the old one.
bool inheritParametricFrame(const std::vector<double>& previous, const ParametricQuantizer& quantizer,
                            const TriangleMesh& first, InheritedFrame& out);

} // namespace awc
