#include "Tearing.h"

#include <BulletSoftBody/btSoftBody.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

// What btSoftBody::cutLink(node0, node1, t) does (Bullet 3.24, btSoftBody.cpp),
// and what it leaves undone:
//
// - It appends two nodes at the point t of the link, one for each side, and
//   splits each face on the edge in two at that point: face (a, b, c)
//   becomes (a, n0, c) and (n1, b, c), keeping its orientation, and links
//   n0-c and n1-c are appended.  The faces stay a consistently oriented
//   surface with every edge in at most two faces, but the cut is a slit
//   between the two opposite corners c and d, which stay single nodes: a
//   slit reaching a corner that already lies on an edge of the cloth (the
//   rim or an earlier slit) leaves that node joining two fans of faces that
//   touch only there.  splitFans gives each such fan a node of its own,
//   which is how the tear goes on through a node.
// - The new nodes get a mass of 1 kg each (the tear scene's cloth weighs
//   0.3 kg in all),
//   and the split faces and links keep the rest area and rest length of the
//   whole ones.  Masses are recomputed from the rest area here.
// - Every append sets m_bUpdateRtCst, and the next step's predictMotion then
//   calls updateConstants, which resets every link's rest length to its
//   current length: the stretched cloth would become the new rest shape at
//   each cut, and no link would stay overstretched.  Instead the rest
//   lengths are recomputed from the material positions (the flat cloth the
//   nodes came from), the constants that depend on the masses and areas are
//   updated the way updateConstants does, and the flag is cleared.

namespace awc_sim {

namespace {

// Bullet's AreaOf: twice the triangle's area.
btScalar twiceArea(const btVector3& a, const btVector3& b, const btVector3& c) {
  return btCross(b - a, c - a).length();
}

int nodeId(const btSoftBody& body, const btSoftBody::Node* n) {
  return static_cast<int>(n - &body.m_nodes[0]);
}

} // namespace

Tearing::Tearing(btSoftBody& body, double totalMass, const std::vector<int>& pinned,
                 StrainLimit strainLimit, int maxCutsPerStep)
  : body_(body), strainLimit_(std::move(strainLimit)), maxCuts_(maxCutsPerStep),
    initialNodes_(body.m_nodes.size()) {
  for (int i = 0; i < body_.m_nodes.size(); ++i) rest_.push_back(body_.m_nodes[i].m_x);
  pinned_.assign(rest_.size(), 0);
  for (int id : pinned) pinned_.at(static_cast<size_t>(id)) = 1;
  double total = 0;
  for (int f = 0; f < body_.m_faces.size(); ++f) {
    const btSoftBody::Face& face = body_.m_faces[f];
    total += 3.0 * twiceArea(face.m_n[0]->m_x, face.m_n[1]->m_x, face.m_n[2]->m_x);
  }
  if (!(total > 0)) throw std::runtime_error("Tearing: a cloth without area");
  massPerTwiceArea_ = totalMass / total;
  double shortest = 0;
  for (int i = 0; i < body_.m_links.size(); ++i) {
    const double l = (body_.m_links[i].m_n[0]->m_x - body_.m_links[i].m_n[1]->m_x).length();
    shortest = i == 0 ? l : std::min(shortest, l);
  }
  minRestLength_ = 0.75 * shortest;
  restoreRestState();
}

// Rest lengths from the material positions, masses from the rest areas
// (pinned nodes: infinite), then what updateConstants would do with them,
// without its reset of the rest lengths.
void Tearing::restoreRestState() {
  std::vector<double> share(static_cast<size_t>(body_.m_nodes.size()), 0.0);
  for (int f = 0; f < body_.m_faces.size(); ++f) {
    const btSoftBody::Face& face = body_.m_faces[f];
    int id[3];
    for (int k = 0; k < 3; ++k) id[k] = nodeId(body_, face.m_n[k]);
    const double a = twiceArea(rest_[id[0]], rest_[id[1]], rest_[id[2]]);
    for (int k = 0; k < 3; ++k) share[id[k]] += a;
  }
  for (int i = 0; i < body_.m_nodes.size(); ++i) {
    if (!(share[i] > 0)) throw std::runtime_error("Tearing: node " + std::to_string(i) + " is in no face");
    body_.m_nodes[i].m_im =
      pinned_[i] ? btScalar(0) : btScalar(1.0 / (share[i] * massPerTwiceArea_));
  }
  for (int i = 0; i < body_.m_links.size(); ++i) {
    btSoftBody::Link& l = body_.m_links[i];
    l.m_rl = (rest_[nodeId(body_, l.m_n[0])] - rest_[nodeId(body_, l.m_n[1])]).length();
    l.m_c1 = l.m_rl * l.m_rl;
  }
  body_.updateLinkConstants();
  body_.updateArea();
  body_.m_bUpdateRtCst = false;
}

int Tearing::appendNodeCopy(int node) {
  const btSoftBody::Node& n = body_.m_nodes[node];
  const btVector3 x = n.m_x, v = n.m_v;
  btSoftBody::Material* material = n.m_material;
  body_.appendNode(x, 1); // the mass is set by restoreRestState
  const int id = body_.m_nodes.size() - 1;
  body_.m_nodes[id].m_v = v;
  body_.m_nodes[id].m_material = material;
  body_.m_nodes[id].index = id;
  rest_.push_back(rest_[node]);
  pinned_.push_back(pinned_[node]);
  origins_.push_back({node, node, 0.0});
  return id;
}

// Gives every fan of faces around node (faces joined through the edges at
// the node) but the first a node of its own, with the links along its edges.
void Tearing::splitFans(int node) {
  std::vector<int> faces;                   // faces at node
  std::vector<std::pair<int, int>> others;  // their other two corners
  for (int f = 0; f < body_.m_faces.size(); ++f) {
    const btSoftBody::Face& face = body_.m_faces[f];
    for (int k = 0; k < 3; ++k) {
      if (nodeId(body_, face.m_n[k]) == node) {
        faces.push_back(f);
        others.emplace_back(nodeId(body_, face.m_n[(k + 1) % 3]), nodeId(body_, face.m_n[(k + 2) % 3]));
      }
    }
  }
  // Union-find over the fan: two faces at node sharing another corner share
  // an edge at node.
  std::vector<int> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (size_t i = 0; i < faces.size(); ++i)
    for (size_t j = i + 1; j < faces.size(); ++j) {
      const auto [a, b] = others[i];
      const auto [c, d] = others[j];
      if (a == c || a == d || b == c || b == d) parent[root(int(j))] = root(int(i));
    }
  // The fan of the lowest face keeps the node; the others, in the order of
  // their lowest face, get copies.
  std::vector<int> fanRoots;
  for (size_t i = 0; i < faces.size(); ++i)
    if (std::find(fanRoots.begin(), fanRoots.end(), root(int(i))) == fanRoots.end())
      fanRoots.push_back(root(int(i)));
  for (size_t r = 1; r < fanRoots.size(); ++r) {
    const int copy = appendNodeCopy(node); // may move m_nodes: ids from here on
    std::vector<int> corners;
    for (size_t i = 0; i < faces.size(); ++i) {
      if (root(int(i)) != fanRoots[r]) continue;
      btSoftBody::Face& face = body_.m_faces[faces[i]];
      for (int k = 0; k < 3; ++k)
        if (nodeId(body_, face.m_n[k]) == node) face.m_n[k] = &body_.m_nodes[copy];
      corners.push_back(others[i].first);
      corners.push_back(others[i].second);
    }
    for (int l = 0; l < body_.m_links.size(); ++l) {
      btSoftBody::Link& link = body_.m_links[l];
      for (int k = 0; k < 2; ++k) {
        const int other = nodeId(body_, link.m_n[1 - k]);
        if (nodeId(body_, link.m_n[k]) == node &&
            std::find(corners.begin(), corners.end(), other) != corners.end())
          link.m_n[k] = &body_.m_nodes[copy];
      }
    }
    ++splits_;
  }
}

bool Tearing::cut(int node0, int node1) {
  const btScalar t = btScalar(0.5);
  const int before = body_.m_nodes.size();
  if (!body_.cutLink(node0, node1, t)) return false;
  if (body_.m_nodes.size() != before + 2) throw std::runtime_error("Tearing: cutLink made no two nodes");
  const btVector3 mid = rest_[node0] + (rest_[node1] - rest_[node0]) * t; // Bullet's Lerp
  for (int k = 0; k < 2; ++k) {
    body_.m_nodes[before + k].index = before + k;
    rest_.push_back(mid);
    pinned_.push_back(pinned_[node0] && pinned_[node1]);
    origins_.push_back({node0, node1, double(t)});
  }
  // The split faces' corners opposite the cut: where the slit may have met
  // the cloth's edge.
  std::vector<int> corners;
  for (int f = 0; f < body_.m_faces.size(); ++f) {
    const btSoftBody::Face& face = body_.m_faces[f];
    int id[3];
    bool split = false;
    for (int k = 0; k < 3; ++k) {
      id[k] = nodeId(body_, face.m_n[k]);
      split = split || id[k] >= before;
    }
    for (int k = 0; split && k < 3; ++k)
      if (id[k] < before && id[k] != node0 && id[k] != node1 &&
          std::find(corners.begin(), corners.end(), id[k]) == corners.end())
        corners.push_back(id[k]);
  }
  std::sort(corners.begin(), corners.end());
  for (int c : corners) splitFans(c);
  ++cuts_;
  restoreRestState();
  return true;
}

// Whether an edge opposite a tip is stretched past its limit (its link's
// rest length is the rest positions' distance): most steps cut nothing, and
// this saves them building the maps below.
bool Tearing::tipOverloaded() const {
  for (int f = 0; f < body_.m_faces.size(); ++f) {
    const btSoftBody::Face& face = body_.m_faces[f];
    for (int k = 0; k < 3; ++k) {
      const int tip = nodeId(body_, face.m_n[k]);
      if (std::find(tips_.begin(), tips_.end(), tip) == tips_.end()) continue;
      const int a = nodeId(body_, face.m_n[(k + 1) % 3]), b = nodeId(body_, face.m_n[(k + 2) % 3]);
      // As load() computes it, with m_rl as restoreRestState sets it.
      const btScalar rl = (rest_[a] - rest_[b]).length();
      const btScalar length = (face.m_n[(k + 1) % 3]->m_x - face.m_n[(k + 2) % 3]->m_x).length();
      if (double(length) / double(rl) / strainLimit_(rest_[a], rest_[b]) > 1)
        return true;
    }
  }
  return false;
}

int Tearing::cutOverstretched() {
  int done = 0;
  while (done < maxCuts_ && !tips_.empty() && tipOverloaded()) {
    // The corners opposite each edge (one or two faces), the links by their
    // nodes, and the nodes on the cloth's edge (an edge of one face).
    const int64_t numNodes = body_.m_nodes.size();
    auto key = [numNodes](int a, int b) { return int64_t(std::min(a, b)) * numNodes + std::max(a, b); };
    std::unordered_map<int64_t, std::vector<int>> opposite;
    for (int f = 0; f < body_.m_faces.size(); ++f) {
      int id[3];
      for (int k = 0; k < 3; ++k) id[k] = nodeId(body_, body_.m_faces[f].m_n[k]);
      for (int k = 0; k < 3; ++k) opposite[key(id[k], id[(k + 1) % 3])].push_back(id[(k + 2) % 3]);
    }
    std::vector<char> rim(static_cast<size_t>(numNodes), 0);
    for (const auto& [edge, corners] : opposite)
      if (corners.size() == 1) rim[edge / numNodes] = rim[edge % numNodes] = 1;
    std::unordered_map<int64_t, int> linkOf;
    for (int i = 0; i < body_.m_links.size(); ++i)
      linkOf.emplace(key(nodeId(body_, body_.m_links[i].m_n[0]), nodeId(body_, body_.m_links[i].m_n[1])), i);

    // The candidates: for each tip, the links opposite it in its faces, whose
    // cut makes a slit from the tip through the link's middle to the corner
    // beyond.  The most overloaded one is cut (ties: the lower link index,
    // then the lower tip: the map's order does not matter).
    double best = 1;
    int bestLink = -1, bestTip = -1, bestFar = -1;
    for (int tip : tips_) {
      for (const auto& [edge, corners] : opposite) {
        if (corners.size() != 2 || (corners[0] != tip && corners[1] != tip)) continue;
        const int a = static_cast<int>(edge / numNodes), b = static_cast<int>(edge % numNodes);
        const int far = corners[0] == tip ? corners[1] : corners[0];
        const auto link = linkOf.find(edge);
        // The grips and the rod hold; a half of a cut link does not tear
        // again (it would cut a sliver off the tear's side); and a slit from
        // the tip to the cloth's edge would cut a piece off: not made, so the
        // cloth stays one piece and no scrap flies off.
        if (link == linkOf.end() || pinned_[a] || pinned_[b] || rim[far] ||
            body_.m_links[link->second].m_rl < minRestLength_)
          continue;
        const double l = load(link->second);
        if (l > best || (l == best && bestLink >= 0 &&
                         (link->second < bestLink || (link->second == bestLink && tip < bestTip)))) {
          best = l;
          bestLink = link->second;
          bestTip = tip;
          bestFar = far;
        }
      }
    }
    if (bestLink < 0) break; // overloaded, but none may be cut
    const int a = nodeId(body_, body_.m_links[bestLink].m_n[0]);
    const int b = nodeId(body_, body_.m_links[bestLink].m_n[1]);
    if (!cut(a, b)) throw std::runtime_error("Tearing: cutLink refused a link of two faces");
    tips_.erase(std::find(tips_.begin(), tips_.end(), bestTip));
    tips_.push_back(bestFar);
    ++done;
  }
  return done;
}

double Tearing::load(int link) const {
  const btSoftBody::Link& l = body_.m_links[link];
  const double s = double((l.m_n[0]->m_x - l.m_n[1]->m_x).length()) / double(l.m_rl);
  return s / strainLimit_(rest_[nodeId(body_, l.m_n[0])], rest_[nodeId(body_, l.m_n[1])]);
}

} // namespace awc_sim
