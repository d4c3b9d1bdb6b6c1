// BaseMotion: how a frame's base vertices moved relative to its reference,
// as one mean translation G, then per group (connected component; isolated
// vertices form one group) a rigid motion -- translation relative to G and a
// rotation about the group's reference centroid, fitted by Kabsch -- and what
// is left per base vertex.  An object that moves or turns as a whole then
// costs a few coefficients, not three per base vertex (I-frames refer to
// M_par, so articulated parts far from their pose there are the common case).
//
// Coefficients: [ G (3) | per group: t_g - G (3), rotation vector (3) ] then
// the base residuals.  Each value decodes independently of the others' coding
// errors, so none accumulates.  Scales follow the transform's normalization:
// the square root of the number of vertices a value moves (and for rotations
// times the group's RMS radius), so equal coefficient errors cost about equal
// per-vertex error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace awc {

struct BaseMotion {
  std::vector<int32_t> group;      // per base vertex
  std::vector<double> groupScale;  // per group: sqrt(vertices in the group)
  double globalScale = 1;          // sqrt(all vertices)

  size_t numGroups() const { return groupScale.size(); }
  size_t numCoefficients() const { return 3 + 6 * numGroups(); }

  // base, ref: 3 per base vertex.  baseScale: per base vertex.
  void analyze(const double* base, const double* ref, const double* baseScale, double* motion,
               double* residual) const;
  void synthesize(const double* motion, const double* residual, const double* ref, const double* baseScale,
                  double* base) const;
};

} // namespace awc
