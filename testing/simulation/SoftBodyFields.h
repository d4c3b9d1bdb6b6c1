// The arrays awc_simulate writes with every frame, taken from the soft
// body's state in Bullet (btSoftBody's nodes, links, faces, rigid contacts
// and pressure coefficient).  README.md, "What it writes", defines each.
#pragma once

#include "Scenes.h"
#include "SeriesWriter.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

class btSoftBody;

namespace awc_sim {

class SoftBodyFields {
public:
  // body as it is at frame 0: its triangle areas now are AreaRatio's
  // reference.  triangles: the body's faces as node ids; dt: seconds
  // between frames.  Pressure is written when the body has a pressure
  // coefficient (kPR != 0).
  SoftBodyFields(const btSoftBody& body, std::vector<std::array<int64_t, 3>> triangles,
                 Scene::NodeFlag flag, double dt);

  // The body's state now as the next frame: points, Velocity, Acceleration,
  // Stretch, [Pressure,] Contact or Pinned; AreaRatio.  Acceleration is the
  // change of the node velocities since the previous call, over dt; the
  // first call has none to compare with and gives zeros (awc_simulate then
  // copies frame 1's into frame 0).
  FrameData capture(const btSoftBody& body);

  // The name of the first point or cell array (or "points") holding a
  // non-finite value; empty when all are finite.
  static std::string nonFinite(const FrameData& frame);

  static constexpr const char* kAcceleration = "Acceleration";

private:
  std::vector<std::array<int64_t, 3>> triangles_;
  Scene::NodeFlag flag_;
  double dt_;
  bool pressure_;
  std::vector<double> restArea_;  // per triangle, at frame 0
  std::vector<int> linkCount_;    // per node
  std::vector<float> lastVelocity_;
  bool first_ = true;
};

} // namespace awc_sim
