// Strain-driven tearing of a Bullet cloth: a tear grows from its tip, a
// link there being cut once it is stretched past its limit, with Bullet's
// own btSoftBody::cutLink; what cutLink leaves for the caller is put right
// (see Tearing.cxx: rest lengths, masses, nodes where a tear goes through).
// The mesh stays a consistently oriented surface, every edge in one or two
// faces, every node in a face, in one piece.  Nodes are only ever appended,
// so node ids stay the same for the whole run.
#pragma once

#include <LinearMath/btVector3.h>

#include <cstdint>
#include <functional>
#include <vector>

class btSoftBody;

namespace awc_sim {

// Where a node made during the run came from: the point t of the way from
// node a to node b (a cut), or a copy of node a (b == a, t == 0) where a tear
// reached a node already on an edge of the cloth.
struct NodeOrigin {
  int a = 0, b = 0;
  double t = 0;
};

class Tearing {
public:
  // body: the cloth as built, its node positions its rest (material) shape;
  // totalMass is spread over the nodes by their share of the rest area, as
  // setTotalMass(mass, true) does; pinned: nodes of infinite mass.
  // strainLimit(a, b): a link whose ends lie at a and b in the uncut cloth
  // is cut once its length exceeds that many times its rest length (the
  // cloth's threads may differ in strength by direction); at most
  // maxCutsPerStep per call of cutOverstretched.
  using StrainLimit = std::function<double(const btVector3& a, const btVector3& b)>;
  Tearing(btSoftBody& body, double totalMass, const std::vector<int>& pinned,
          StrainLimit strainLimit, int maxCutsPerStep);

  // Cuts the link between node0 and node1 (any order) at its middle: false
  // when there is no such link.  For a notch before t = 0, and used by
  // cutOverstretched.
  bool cut(int node0, int node1);

  // A node where a tear ends inside the cloth: the tear grows from there.
  void addTip(int node) { tips_.push_back(node); }
  const std::vector<int>& tips() const { return tips_; }

  // Grows the tears: of the links opposite a tip (in a face at the tip,
  // whose cut makes a slit from the tip through the link to the corner
  // beyond), cuts the one stretched most past its limit, and again from the
  // new tip, at most maxCutsPerStep times.  Called before every solver step,
  // from the state the last one left.  Returns the number cut.
  int cutOverstretched();

  // The origin of node i for i >= initialNodes() (index i - initialNodes()).
  const std::vector<NodeOrigin>& origins() const { return origins_; }
  int initialNodes() const { return initialNodes_; }
  int cuts() const { return cuts_; }
  int splits() const { return splits_; } // nodes split where tears met an edge
  bool isPinned(int node) const { return pinned_[static_cast<size_t>(node)] != 0; }
  // The node's position in the uncut cloth (for a node made by a cut, the
  // point of the cut link).
  const btVector3& restPosition(int node) const { return rest_[static_cast<size_t>(node)]; }

private:
  double load(int link) const; // stretch / its limit
  bool tipOverloaded() const;
  int appendNodeCopy(int node);
  void splitFans(int node);
  void restoreRestState();

  btSoftBody& body_;
  std::vector<btVector3> rest_; // material position of every node
  std::vector<char> pinned_;
  std::vector<NodeOrigin> origins_;
  std::vector<int> tips_;
  StrainLimit strainLimit_;
  int maxCuts_;
  int initialNodes_;
  double massPerTwiceArea_ = 0;
  double minRestLength_ = 0;
  int cuts_ = 0, splits_ = 0;
};

} // namespace awc_sim
