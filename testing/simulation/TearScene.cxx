// The tear scene: a cloth torn apart, its mesh changing as it tears.
#include "Scenes.h"
#include "Tearing.h"

#include <btBulletDynamicsCommon.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace awc_sim {

// A 1 m x 1 m woven cloth hanging in the x-z plane from a fixed rod along
// its top edge (every top node pinned), with a slit up the middle from its
// bottom edge, 30 % of its height: two legs, as in a trouser tear test.  The
// bottom edge of each leg is held by a grip (those nodes pinned too), and
// the grips move apart along x at constant speed; the legs pull the slit
// open, and the tear runs up from its tip as the links there give way
// (Tearing: a link opposite the tip is cut once stretched past its limit).
//
// The weave: the threads along z (the warp) hold three times their length,
// those along x (the weft) and the shear diagonals 1.2 times.  With both at
// 1.2 the tear wanders off diagonally; stronger warp threads keep it
// running up, across the weft, as a woven cloth tears along its threads.
//
// The slit is cut before t = 0 with the tear's own cuts (Tearing::cut,
// Bullet's cutLink).  A cut of the horizontal link (c, z) - (c + 1, z) makes
// a slit between the corners opposite it, which for an odd c + z - 1 are
// (c, z - 1) and (c, z + 1) (CreatePatch's diagonals alternate with the
// parity of ix + iz): so the cuts at z = 1, 3, 5 ... of an odd column c
// chain into one slit up from the bottom edge, its tip the corner (c, 2k),
// from which the tear can go on straight up the same way.
//
// No bending links (the other cloths have links two nodes away): cutLink
// splits only the links along the cut edge, and a bending link across the
// tear would go on holding its two sides together.
std::unique_ptr<Scene> buildTear(const SceneOptions& o) {
  auto s = std::make_unique<Scene>();
  const double width = 1.0, height = 1.0, bottom = 0.5; // m; the bottom edge at z = 0.5 m
  const double mass = 0.3;             // kg: 300 g/m^2
  const double kStretch = 0.9, kDamping = 0.005;
  const double gripSpeed = 0.25;       // m/s, each grip, away from the other
  const double weftLimit = 1.2, warpLimit = 3.0; // stretch at which a link tears
  const int maxCutsPerStep = 1;
  const double slitFraction = 0.3;     // of the height

  const int n = o.resolution;
  btSoftBodyWorldInfo& info = s->world()->getWorldInfo();
  btSoftBody* cloth = btSoftBodyHelpers::CreatePatch(
    info, btVector3(0, 0, btScalar(bottom)), btVector3(btScalar(width), 0, btScalar(bottom)),
    btVector3(0, 0, btScalar(bottom + height)),
    btVector3(btScalar(width), 0, btScalar(bottom + height)), n, n, 0 /* pins: below */,
    true /* shear diagonals */);
  btSoftBody::Material* mat = cloth->m_materials[0];
  mat->m_kLST = btScalar(kStretch);
  mat->m_kAST = btScalar(kStretch);
  cloth->m_cfg.piterations = o.iterations;
  cloth->m_cfg.kDP = btScalar(kDamping);
  s->setSoftBody(cloth);
  s->nodeFlag = Scene::NodeFlag::Pinned;

  std::vector<int> pinned;
  for (int ix = 0; ix < n; ++ix) pinned.push_back(ix);               // bottom: the grips
  for (int ix = 0; ix < n; ++ix) pinned.push_back((n - 1) * n + ix); // top: the rod
  auto limit = [weftLimit, warpLimit](const btVector3& a, const btVector3& b) {
    const btVector3 d = b - a;
    return std::fabs(d.z()) > 0.99 * d.length() ? warpLimit : weftLimit;
  };
  s->tearing = std::make_unique<Tearing>(*cloth, mass, pinned, limit, maxCutsPerStep);
  Tearing& tearing = *s->tearing;

  auto id = [n](int ix, int iz) { return iz * n + ix; };
  const int c = (n / 2 - 1) | 1; // odd, next to the middle
  const int k = std::max(1, static_cast<int>(std::lround(slitFraction * (n - 1) / 2)));
  for (int j = 0; j < k; ++j)
    if (!tearing.cut(id(c, 2 * j + 1), id(c + 1, 2 * j + 1)))
      throw std::runtime_error("tear: the slit's link is missing");
  tearing.addTip(id(c, 2 * k));

  // The legs: the left one is what the faces below the slit's tip reach
  // from the bottom-left corner; each pinned node in the lower half is in
  // one of the two grips.
  const double slitTop = bottom + height * (2 * k - 0.5) / (n - 1);
  std::vector<char> left(static_cast<size_t>(cloth->m_nodes.size()), 0);
  left[0] = 1;
  for (bool grown = true; grown;) {
    grown = false;
    for (int f = 0; f < cloth->m_faces.size(); ++f) {
      const btSoftBody::Face& face = cloth->m_faces[f];
      bool reached = false, low = true;
      for (int j = 0; j < 3; ++j) {
        const int i = static_cast<int>(face.m_n[j] - &cloth->m_nodes[0]);
        reached = reached || left[i];
        low = low && tearing.restPosition(i).z() < slitTop;
      }
      for (int j = 0; reached && low && j < 3; ++j) {
        const int i = static_cast<int>(face.m_n[j] - &cloth->m_nodes[0]);
        grown = grown || !left[i];
        left[i] = 1;
      }
    }
  }
  // Per node: -1 left grip, +1 right grip, 0 anything else (the rod's nodes
  // keep their place unmoved: pinned, at rest).
  auto grip = std::make_shared<std::vector<int>>();
  for (int i = 0; i < cloth->m_nodes.size(); ++i) {
    const bool held = tearing.isPinned(i) && tearing.restPosition(i).z() < bottom + 0.5 * height;
    grip->push_back(held ? (left[i] ? -1 : 1) : 0);
  }
  Tearing* tear = &tearing;
  s->beforeStep = [tear, cloth, grip, gripSpeed](double t) {
    tear->cutOverstretched();
    // A node made by a cut at a grip is held by it too (cuts never take a
    // pinned link, so this is for completeness).
    for (size_t i = grip->size(); i < static_cast<size_t>(cloth->m_nodes.size()); ++i) {
      const NodeOrigin& from = tear->origins()[i - static_cast<size_t>(tear->initialNodes())];
      grip->push_back(tear->isPinned(static_cast<int>(i)) ? (*grip)[from.a] : 0);
    }
    // The grips, kinematic: at the step's start where they are meant to be,
    // with the velocity that takes them to the next place in the step (Bullet
    // moves a node of infinite mass by its velocity and nothing else).
    for (size_t i = 0; i < grip->size(); ++i) {
      if ((*grip)[i] == 0) continue;
      btSoftBody::Node& node = cloth->m_nodes[static_cast<int>(i)];
      const btVector3 v(btScalar((*grip)[i] * gripSpeed), 0, 0);
      node.m_x = tear->restPosition(static_cast<int>(i)) + v * btScalar(t);
      node.m_v = v;
    }
  };

  s->params.emplace_back("size", "[" + jsonNumber(width) + ", " + jsonNumber(height) + "]");
  s->params.emplace_back("nodes", "[" + std::to_string(n) + ", " + std::to_string(n) + "]");
  s->params.emplace_back("bottom_z", jsonNumber(bottom));
  s->params.emplace_back("mass", jsonNumber(mass));
  s->params.emplace_back("stretch_stiffness", jsonNumber(kStretch));
  s->params.emplace_back("damping", jsonNumber(kDamping));
  s->params.emplace_back("grip_velocity", "[" + jsonVector(-gripSpeed, 0, 0) + ", " +
                                            jsonVector(gripSpeed, 0, 0) + "]");
  s->params.emplace_back("strain_limit_weft", jsonNumber(weftLimit));
  s->params.emplace_back("strain_limit_warp", jsonNumber(warpLimit));
  s->params.emplace_back("max_cuts_per_step", std::to_string(maxCutsPerStep));
  s->params.emplace_back("slit_column", std::to_string(c));
  s->params.emplace_back("slit_cuts", std::to_string(k));
  s->params.emplace_back("slit_tip", "[" + std::to_string(c) + ", " + std::to_string(2 * k) + "]");
  std::string pinnedList;
  for (int i = 0; i < cloth->m_nodes.size(); ++i)
    if (tearing.isPinned(i)) pinnedList += (pinnedList.empty() ? "" : ", ") + std::to_string(i);
  s->params.emplace_back("pinned_nodes", "[" + pinnedList + "]");
  std::string gripList[2];
  for (size_t i = 0; i < grip->size(); ++i)
    if ((*grip)[i] != 0) {
      std::string& list = gripList[(*grip)[i] > 0];
      list += (list.empty() ? "" : ", ") + std::to_string(i);
    }
  s->params.emplace_back("grip_nodes", "[[" + gripList[0] + "], [" + gripList[1] + "]]");
  addCommonParams(*s, o);
  return s;
}

} // namespace awc_sim
