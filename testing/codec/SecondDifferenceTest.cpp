#include "transform/SecondDifference.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

using P3 = std::array<double, 3>;

namespace {

P3 randomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return {u(rng), u(rng), u(rng)};
}

double lin(const P3& a, const P3& p, double b) { return a[0] * p[0] + a[1] * p[1] + a[2] * p[2] + b; }

P3 rotate(const P3& p, double ax, double ay) {
  const P3 q = {p[0], std::cos(ax) * p[1] - std::sin(ax) * p[2], std::sin(ax) * p[1] + std::cos(ax) * p[2]};
  return {std::cos(ay) * q[0] + std::sin(ay) * q[2], q[1], -std::sin(ay) * q[0] + std::cos(ay) * q[2]};
}

} // namespace

TEST(SecondDifference, HingeCoefficientsSumToZero) {
  std::mt19937 rng(3);
  int valid = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    P3 j = randomPoint(rng), k = randomPoint(rng), l1 = randomPoint(rng), l2 = randomPoint(rng);
    auto c = awc::hingeCoefficients(j.data(), k.data(), l1.data(), l2.data());
    if (!c.valid) continue;
    ++valid;
    const double scale = std::fabs(c.j) + std::fabs(c.k) + std::fabs(c.l1) + std::fabs(c.l2);
    EXPECT_NEAR(c.j + c.k + c.l1 + c.l2, 0.0, 1e-12 * scale);
    EXPECT_GT(c.l1, 0);
    EXPECT_GT(c.l2, 0);
  }
  EXPECT_GT(valid, 900);
}

TEST(SecondDifference, VanishesOnLinearFunctionsOverAFlatHinge) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    // A planar hinge in z = 0, then rotated into a random plane.
    const double ax = 3 * u(rng), ay = 3 * u(rng);
    P3 j = rotate({u(rng) - 1, 0.2 * u(rng), 0}, ax, ay), k = rotate({u(rng) + 1, 0.2 * u(rng), 0}, ax, ay);
    P3 l1 = rotate({u(rng), 1 + u(rng) * 0.5, 0}, ax, ay), l2 = rotate({u(rng), -1 - u(rng) * 0.5, 0}, ax, ay);
    auto c = awc::hingeCoefficients(j.data(), k.data(), l1.data(), l2.data());
    ASSERT_TRUE(c.valid);
    const P3 a = randomPoint(rng);
    const double b = u(rng);
    const double D = c.j * lin(a, j, b) + c.k * lin(a, k, b) + c.l1 * lin(a, l1, b) + c.l2 * lin(a, l2, b);
    EXPECT_NEAR(D, 0.0, 1e-11 * (std::fabs(c.j) + std::fabs(c.k) + c.l1 + c.l2));
    EXPECT_NEAR(awc::hingeDihedralAngle(j.data(), k.data(), l1.data(), l2.data()), 0.0, 1e-6);
  }
}

TEST(SecondDifference, VanishesOnLinearFunctionsOfTheFlattenedBentHinge) {
  // Hinge along the x axis, t1 in the xy plane, t2 folded by angle phi.  A
  // function linear in the unfolded coordinates has no normal-derivative jump.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double phi : {0.3, 1.0, 2.0}) {
    const P3 j = {-1, 0, 0}, k = {1.2, 0, 0};
    const double x1 = 0.3 * u(rng), y1 = 1.0 + 0.3 * u(rng), x2 = 0.3 * u(rng), y2 = 0.8 + 0.3 * u(rng);
    const P3 l1 = {x1, y1, 0};
    const P3 l2 = {x2, -y2 * std::cos(phi), y2 * std::sin(phi)};
    // Unfolded coordinates: l2 -> (x2, -y2).
    const double a = u(rng), b = u(rng), c0 = u(rng);
    auto f = [&](double x, double y) { return a * x + b * y + c0; };
    auto c = awc::hingeCoefficients(j.data(), k.data(), l1.data(), l2.data());
    ASSERT_TRUE(c.valid);
    const double D = c.j * f(-1, 0) + c.k * f(1.2, 0) + c.l1 * f(x1, y1) + c.l2 * f(x2, -y2);
    EXPECT_NEAR(D, 0.0, 1e-12);
    EXPECT_NEAR(awc::hingeDihedralAngle(j.data(), k.data(), l1.data(), l2.data()), phi, 1e-9);
    // A function that bends with the hinge (the height z) does jump.
    const double Dz = c.j * j[2] + c.k * k[2] + c.l1 * l1[2] + c.l2 * l2[2];
    EXPECT_GT(std::fabs(Dz), 0.1);
  }
}

// The stencils' hinges share their cross products between the coefficients
// and the dihedral angle: the same values as each computed on its own (the
// cotangent at a corner: dot(u, w) / |u x w| of the edges from it).
TEST(SecondDifference, SharedCrossProductsGiveTheSameHinge) {
  auto cotAt = [](const P3& a, const P3& b, const P3& c) {
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2], z = u[0] * w[1] - u[1] * w[0];
    return (u[0] * w[0] + u[1] * w[1] + u[2] * w[2]) / std::sqrt(x * x + y * y + z * z);
  };
  std::mt19937 rng(11);
  int valid = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    P3 j = randomPoint(rng), k = randomPoint(rng), l1 = randomPoint(rng), l2 = randomPoint(rng);
    const auto plain = awc::hingeCoefficients(j.data(), k.data(), l1.data(), l2.data());
    const auto both = awc::hingeCoefficients(j.data(), k.data(), l1.data(), l2.data(), true);
    ASSERT_EQ(plain.valid, both.valid);
    if (!both.valid) continue;
    ++valid;
    EXPECT_EQ(both.angle, awc::hingeDihedralAngle(j.data(), k.data(), l1.data(), l2.data()));
    EXPECT_EQ(plain.j, both.j);
    EXPECT_EQ(plain.k, both.k);
    const double L = std::sqrt((k[0] - j[0]) * (k[0] - j[0]) + (k[1] - j[1]) * (k[1] - j[1]) + (k[2] - j[2]) * (k[2] - j[2]));
    EXPECT_DOUBLE_EQ(both.j, -(cotAt(k, j, l1) + cotAt(k, j, l2)) / L);
    EXPECT_DOUBLE_EQ(both.k, -(cotAt(j, k, l1) + cotAt(j, k, l2)) / L);
  }
  EXPECT_GT(valid, 900);
}

TEST(SecondDifference, SliverHingesAreReportedInvalid) {
  const P3 j = {0, 0, 0}, k = {1, 0, 0}, l1 = {0.5, 1e-9, 0}, l2 = {0.5, -1, 0};
  EXPECT_FALSE(awc::hingeCoefficients(j.data(), k.data(), l1.data(), l2.data()).valid);
}

TEST(SecondDifference, AnisotropicWeightFallsAcrossCreases) {
  EXPECT_DOUBLE_EQ(awc::anisotropicWeight(0.0, 0.1, 0.3), 1.1);
  double prev = 2;
  for (double t = 0; t < 3.2; t += 0.1) {
    const double w = awc::anisotropicWeight(t, 0.1, 0.3);
    if (t < 2.0) EXPECT_LT(w, prev);
    else EXPECT_LE(w, prev);
    EXPECT_GE(w, 0.1);
    prev = w;
  }
  EXPECT_NEAR(awc::anisotropicWeight(M_PI / 2, 0.1, 0.3), 0.1, 1e-5);
}

TEST(SecondDifference, CurveDifferenceVanishesOnAStraightLine) {
  const P3 a = {0, 0, 0}, c = {0.7, 0.7, 0.7}, b = {2, 2, 2};
  auto cc = awc::curveCoefficients(a.data(), c.data(), b.data());
  ASSERT_TRUE(cc.valid);
  EXPECT_NEAR(cc.a + cc.b + cc.c, 0, 1e-14);
  EXPECT_NEAR(cc.turnAngle, 0, 1e-7);
  const P3 g = {0.3, -2, 5};
  EXPECT_NEAR(cc.a * lin(g, a, 1) + cc.c * lin(g, c, 1) + cc.b * lin(g, b, 1), 0, 1e-12);
  const P3 corner = {2, 0, 0};
  EXPECT_NEAR(awc::curveCoefficients(a.data(), corner.data(), b.data()).turnAngle, M_PI / 2, 1e-12);
}
