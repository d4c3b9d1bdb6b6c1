// Second differences on a parametric mesh (GSS99, DESIGN 2.2).
//
// Hinge of an interior edge e = (j, k) with opposite vertices l1 (triangle t1)
// and l2 (triangle t2): D_e g = sum_i c_{e,i} g(i), the jump of the normal
// derivative of the piecewise-linear interpolant of g across e.  The
// coefficients sum to zero and D_e vanishes on any function linear over the
// flattened hinge.  Boundary curves get the 1-D analogue along the curve.
#pragma once

namespace awc {

struct HingeCoefficients {
  double j = 0, k = 0, l1 = 0, l2 = 0;
  bool valid = false;  // false when a triangle of the hinge is a sliver
  double angle = 0;    // hingeDihedralAngle's, where asked for and valid
};

// Points are 3 doubles each (positions in M_par).  withAngle: also the
// dihedral angle, from the same cross products (bit for bit
// hingeDihedralAngle's).
HingeCoefficients hingeCoefficients(const double* pj, const double* pk, const double* pl1, const double* pl2,
                                    bool withAngle = false);

// Angle (radians) between the normals of t1 = (j, k, l1) and t2 = (k, j, l2),
// both in the orientation of a consistently oriented mesh: 0 for a flat hinge.
double hingeDihedralAngle(const double* pj, const double* pk, const double* pl1, const double* pl2);

// Boundary curve a - c - b: coefficients of the 1-D second difference
// (g(b)-g(c))/|b-c| - (g(c)-g(a))/|c-a|, vanishing on functions linear in arc
// length.  turnAngle: angle between c-a and b-c.
struct CurveCoefficients {
  double a = 0, c = 0, b = 0;
  double turnAngle = 0;
  bool valid = false;
};
CurveCoefficients curveCoefficients(const double* pa, const double* pc, const double* pb);

// w_e = epsilon + exp(-theta^2 / (2 sigma^2)): creases (large theta) get the
// smallest weight.  The paper's printed formula has it the wrong way round.
double anisotropicWeight(double theta, double epsilon, double sigma);

} // namespace awc
