// The parametric frame's coder (format 14): exact round trips on the meshes
// that take either prediction (a flat grid the ring mean predicts, curved
// and jittered meshes with fitted weights, several components with base
// vertices and boundaries), the older coder's path, and damaged streams
// refused by name.
#include "MeshFixtures.h"

#include "awc/Error.h"
#include "awc/ProgressiveHierarchy.h"
#include "mesh/LevelRings.h"
#include "transform/ParametricGeometry.h"

#include <gtest/gtest.h>

#include <string>

namespace {

struct Coded {
  awc::TriangleMesh mesh;
  awc::ProgressiveHierarchy hierarchy;
  awc::LevelRings rings;
  std::vector<int64_t> q;
  int32_t bits = 0;
  std::vector<uint8_t> bytes;
};

Coded code(const awc_test::PolyMesh& m, int32_t bits) {
  Coded c;
  c.bits = bits;
  const awc::ParametricQuantizer quantizer = awc::ParametricQuantizer::fit(m.points.data(), m.numPoints(), bits);
  c.q = quantizer.quantize(m.points.data(), m.numPoints());
  c.mesh = m.triangulate();
  c.mesh.setPositions(quantizer.dequantize(c.q).data());
  c.hierarchy = awc::ProgressiveHierarchy::build(c.mesh, {}, &c.rings);
  c.bytes = awc::encodeParametricGeometry(c.q, c.hierarchy, c.rings, bits);
  return c;
}

std::vector<int64_t> decode(const Coded& c, const std::vector<uint8_t>& bytes) {
  return awc::decodeParametricGeometry(bytes.data(), bytes.size(), c.hierarchy, c.rings, c.bits, 14);
}

std::string refusal(const Coded& c, const std::vector<uint8_t>& bytes) {
  try {
    decode(c, bytes);
  } catch (const awc::Error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(ParametricGeometry, RoundTripsExactlyWithEitherPrediction) {
  struct Case {
    const char* name;
    awc_test::PolyMesh mesh;
    int32_t bits;
  };
  const Case cases[] = {
    {"flat grid", awc_test::clothGrid(24, 20, false, 0.0, 0.0), 12},
    {"waved jittered quads", awc_test::clothGrid(30, 25, true, 0.3, 0.2), 14},
    {"sphere", awc_test::icosphere(3), 16},
    {"components", awc_test::multiComponentMesh(), 20},
  };
  bool meanOnly = false, fitted = false;
  for (const Case& k : cases) {
    const Coded c = code(k.mesh, k.bits);
    ASSERT_GE(c.bytes.size(), 2u) << k.name;
    const int alpha = int8_t(c.bytes[0]), beta = int8_t(c.bytes[1]);
    meanOnly = meanOnly || (alpha == 0 && beta == 0);
    fitted = fitted || alpha != 0 || beta != 0;
    EXPECT_EQ(decode(c, c.bytes), c.q) << k.name << " (weights " << alpha << "/16, " << beta << "/16)";
  }
  // Both kinds of prediction were exercised (the grid's vertices sit at
  // their rings' means; the curved meshes fit weights of their own).
  EXPECT_TRUE(meanOnly);
  EXPECT_TRUE(fitted);
}

TEST(ParametricGeometry, DamagedStreamsAreRefusedByName) {
  const Coded c = code(awc_test::icosphere(2), 14);
  std::vector<uint8_t> bad = c.bytes;
  bad[0] = uint8_t(int8_t(100));
  EXPECT_NE(refusal(c, bad).find("prediction weights 100/16"), std::string::npos) << refusal(c, bad);
  bad = c.bytes;
  bad[1] = uint8_t(int8_t(-40));
  EXPECT_NE(refusal(c, bad).find("out of range"), std::string::npos) << refusal(c, bad);
  EXPECT_NE(refusal(c, {c.bytes[0]}).find("no prediction weights"), std::string::npos);
  bad.assign(c.bytes.begin(), c.bytes.begin() + long(c.bytes.size() / 3));
  const std::string cut = refusal(c, bad);
  EXPECT_TRUE(cut.find("truncated geometry") != std::string::npos || cut.find("off the grid") != std::string::npos) << cut;
  // Noise instead of the residuals: refused (off the grid or truncated), or
  // decoded to other positions on the grid -- never out of it.
  bad = c.bytes;
  for (size_t i = 2; i < bad.size(); ++i) bad[i] = uint8_t(37 * i + 11);
  const std::string noise = refusal(c, bad);
  if (noise.empty()) {
    for (int64_t x : decode(c, bad)) {
      EXPECT_GE(x, 0);
      EXPECT_LT(x, int64_t(1) << c.bits);
    }
  } else {
    EXPECT_NE(noise.find("parametric frame"), std::string::npos) << noise;
  }
}
