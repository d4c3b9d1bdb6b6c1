// Meshes the codec tests make themselves: open cloth-like grids (with quads),
// closed spheres, and several components in one mesh.
#pragma once

#include "awc/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace awc_test {

struct PolyMesh {
  std::vector<double> points;  // xyz
  awc::PolygonCells cells;
  int64_t numPoints() const { return int64_t(points.size() / 3); }
  awc::TriangleMesh triangulate() const {
    return awc::TriangleMesh::fromPolygons(points.data(), numPoints(), cells);
  }
};

// nx * ny grid over [0,1]^2 lifted by a smooth wave, as quads or triangles;
// jitter moves interior points in-plane by up to jitter * spacing.
PolyMesh clothGrid(int nx, int ny, bool quads, double jitter = 0.0, double waveAmplitude = 0.1,
                   unsigned seed = 1);
// Subdivided icosahedron of radius r at center c (closed, 10 * 4^s + 2 vertices).
PolyMesh icosphere(int subdivisions, double r = 1.0, double cx = 0, double cy = 0, double cz = 0);
// Appends b to a (a second component).
void append(PolyMesh& a, const PolyMesh& b);
// A mesh with an open quad grid, a closed sphere and a triangle grid.
PolyMesh multiComponentMesh();

// Rotation about axis (unit) by angle, then translation.
void rigidMotion(std::vector<double>& points, const double axis[3], double angle, const double t[3]);

} // namespace awc_test
