// The arrays awc_simulate writes with every frame, taken from the soft
// body's state in Bullet (btSoftBody's nodes, links, faces, rigid contacts
// and pressure coefficient), and the frame's mesh: the body's faces, over
// the nodes that are in a face.  README.md, "What it writes", defines each.
#pragma once

#include "Scenes.h"
#include "SeriesWriter.h"

#include <LinearMath/btVector3.h>

#include <memory>
#include <string>
#include <vector>

class btSoftBody;

namespace awc_sim {

class Tearing;

class SoftBodyFields {
public:
  // body as it is at frame 0: its node positions now are the rest positions
  // AreaRatio refers to.  tearing: where the nodes made during the run come
  // from (the tear scene), or nullptr for a body whose nodes never change.
  // dt: seconds between frames.  Pressure is written when the body has a
  // pressure coefficient (kPR != 0).
  SoftBodyFields(const btSoftBody& body, Scene::NodeFlag flag, double dt,
                 const Tearing* tearing = nullptr);

  // The body's state now as the next frame: its mesh (the faces, over the
  // nodes in a face, in node order), points, Velocity, Acceleration,
  // Stretch, [Pressure,] Contact or Pinned; AreaRatio.  Acceleration is the
  // change of the node velocities since the previous call, over dt; the
  // first call has none to compare with and gives zeros (awc_simulate then
  // gives frame 0 frame 1's, copyAcceleration).  Frames with the same faces
  // as the one before share its triangle list.
  FrameData capture(const btSoftBody& body);

  // Gives the first frame captured the Acceleration the last capture found,
  // node by node (its nodes are still there: nodes are only ever added).
  void copyAcceleration(FrameData& first) const;

  // The name of the first point or cell array (or "points") holding a
  // non-finite value; empty when all are finite.
  static std::string nonFinite(const FrameData& frame);

  static constexpr const char* kAcceleration = "Acceleration";

private:
  void addNewNodes(const btSoftBody& body);
  void updateMesh(const btSoftBody& body);

  Scene::NodeFlag flag_;
  double dt_;
  bool pressure_;
  const Tearing* tearing_;
  std::vector<btVector3> rest_;       // per node: frame 0's position, or its origin's
  std::vector<float> lastVelocity_;   // per node, 3 each, at the last capture
  std::vector<float> acceleration_;   // per node, 3 each, at the last capture
  std::vector<int> linkCount_;        // per node
  int linksCounted_ = -1;             // m_links.size() linkCount_ was made for
  Triangles faces_;                   // the body's faces as node ids
  std::shared_ptr<const Triangles> triangles_; // the same over point ids
  std::vector<int> pointNode_;        // node of each point
  std::vector<int> firstPointNode_;   // pointNode_ of the first frame
  std::vector<double> restArea_;      // per triangle
  bool first_ = true;
};

} // namespace awc_sim
