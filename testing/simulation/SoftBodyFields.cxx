#include "SoftBodyFields.h"

#include "Tearing.h"

#include <BulletSoftBody/btSoftBody.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace awc_sim {

namespace {

double triangleArea(const btVector3& a, const btVector3& b, const btVector3& c) {
  const double u[3] = {double(b.x()) - a.x(), double(b.y()) - a.y(), double(b.z()) - a.z()};
  const double v[3] = {double(c.x()) - a.x(), double(c.y()) - a.y(), double(c.z()) - a.z()};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

int nodeIndex(const btSoftBody& body, const btSoftBody::Node* n) {
  const std::ptrdiff_t i = n - &body.m_nodes[0];
  if (i < 0 || i >= body.m_nodes.size()) throw std::runtime_error("a link, face or contact names no node of the body");
  return static_cast<int>(i);
}

template <class T> bool allFinite(const std::vector<T>& v) {
  for (const T& x : v)
    if (!std::isfinite(static_cast<double>(x))) return false;
  return true;
}

// The values of the nodes in order, tuples of n components.
template <class T>
std::vector<T> gather(const std::vector<T>& perNode, const std::vector<int>& nodes, int n) {
  std::vector<T> out(nodes.size() * static_cast<size_t>(n));
  for (size_t p = 0; p < nodes.size(); ++p)
    for (int c = 0; c < n; ++c) out[n * p + c] = perNode[static_cast<size_t>(n) * nodes[p] + c];
  return out;
}

} // namespace

SoftBodyFields::SoftBodyFields(const btSoftBody& body, Scene::NodeFlag flag, double dt,
                               const Tearing* tearing)
  : flag_(flag), dt_(dt), pressure_(body.m_cfg.kPR != 0), tearing_(tearing) {
  for (int i = 0; i < body.m_nodes.size(); ++i) rest_.push_back(body.m_nodes[i].m_x);
  lastVelocity_.assign(3 * rest_.size(), 0.0f);
}

// A node made since the last capture gets its origin's rest position and,
// as its velocity at the last capture, its origin's (Bullet's cutLink gives
// the new nodes the velocity interpolated in the same way).  Origins come
// before the nodes made from them, so the parents are known.
void SoftBodyFields::addNewNodes(const btSoftBody& body) {
  const size_t numNodes = static_cast<size_t>(body.m_nodes.size());
  if (numNodes == rest_.size()) return;
  if (!tearing_ || numNodes < rest_.size())
    throw std::runtime_error("the soft body's node count changed from " +
                             std::to_string(rest_.size()) + " to " + std::to_string(numNodes));
  for (size_t i = rest_.size(); i < numNodes; ++i) {
    const size_t k = i - static_cast<size_t>(tearing_->initialNodes());
    if (i < static_cast<size_t>(tearing_->initialNodes()) || k >= tearing_->origins().size())
      throw std::runtime_error("node " + std::to_string(i) + " has no known origin");
    const NodeOrigin& o = tearing_->origins()[k];
    const btScalar t = btScalar(o.t);
    rest_.push_back(rest_[o.a] + (rest_[o.b] - rest_[o.a]) * t);
    for (int c = 0; c < 3; ++c) {
      const double va = lastVelocity_[3 * o.a + c], vb = lastVelocity_[3 * o.b + c];
      lastVelocity_.push_back(static_cast<float>(va + (vb - va) * o.t));
    }
  }
}

// The faces as triangles over the points: the nodes in a face, in node
// order (a node in no face is not written).  Kept while the faces stay.
void SoftBodyFields::updateMesh(const btSoftBody& body) {
  Triangles faces(static_cast<size_t>(body.m_faces.size()));
  for (int f = 0; f < body.m_faces.size(); ++f)
    for (int k = 0; k < 3; ++k) faces[f][k] = nodeIndex(body, body.m_faces[f].m_n[k]);
  if (triangles_ && faces == faces_) return;
  faces_ = std::move(faces);
  std::vector<int> point(rest_.size(), -1);
  for (const auto& t : faces_)
    for (int64_t id : t) point[id] = 0;
  pointNode_.clear();
  for (size_t i = 0; i < point.size(); ++i)
    if (point[i] == 0) {
      point[i] = static_cast<int>(pointNode_.size());
      pointNode_.push_back(static_cast<int>(i));
    }
  auto triangles = std::make_shared<Triangles>(faces_.size());
  restArea_.resize(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    for (int k = 0; k < 3; ++k) (*triangles)[f][k] = point[faces_[f][k]];
    restArea_[f] = triangleArea(rest_[faces_[f][0]], rest_[faces_[f][1]], rest_[faces_[f][2]]);
    if (!(restArea_[f] > 0))
      throw std::runtime_error("triangle " + std::to_string(f) + " has no rest area");
  }
  triangles_ = std::move(triangles);
  linksCounted_ = -1;
}

FrameData SoftBodyFields::capture(const btSoftBody& body) {
  addNewNodes(body);
  updateMesh(body);
  const size_t n = rest_.size();
  if (linksCounted_ != body.m_links.size()) {
    linkCount_.assign(n, 0);
    for (int i = 0; i < body.m_links.size(); ++i)
      for (int k = 0; k < 2; ++k) ++linkCount_[nodeIndex(body, body.m_links[i].m_n[k])];
    for (int i : pointNode_)
      if (linkCount_[i] == 0)
        throw std::runtime_error("node " + std::to_string(i) + " has no link (no Stretch)");
    linksCounted_ = body.m_links.size();
  }

  FrameData frame;
  frame.triangles = triangles_;
  std::vector<float> xyz(3 * n), velocity(3 * n);
  acceleration_.assign(3 * n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    const btSoftBody::Node& node = body.m_nodes[static_cast<int>(i)];
    for (int c = 0; c < 3; ++c) {
      xyz[3 * i + c] = static_cast<float>(node.m_x[c]);
      velocity[3 * i + c] = static_cast<float>(node.m_v[c]);
    }
  }
  if (!first_) {
    for (size_t j = 0; j < 3 * n; ++j)
      acceleration_[j] = static_cast<float>(
        (static_cast<double>(velocity[j]) - static_cast<double>(lastVelocity_[j])) / dt_);
  } else {
    firstPointNode_ = pointNode_;
  }
  first_ = false;
  lastVelocity_ = velocity;

  // Stretch: per node, the mean of current length / rest length (Bullet's
  // m_rl) over every link at the node.
  std::vector<double> stretchSum(n, 0.0);
  for (int i = 0; i < body.m_links.size(); ++i) {
    const btSoftBody::Link& l = body.m_links[i];
    const btVector3& a = l.m_n[0]->m_x;
    const btVector3& b = l.m_n[1]->m_x;
    const double d[3] = {double(b.x()) - a.x(), double(b.y()) - a.y(), double(b.z()) - a.z()};
    const double ratio = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / double(l.m_rl);
    stretchSum[nodeIndex(body, l.m_n[0])] += ratio;
    stretchSum[nodeIndex(body, l.m_n[1])] += ratio;
  }
  std::vector<float> stretch(n, 0.0f);
  for (int i : pointNode_) stretch[i] = static_cast<float>(stretchSum[i] / linkCount_[i]);

  const std::vector<int>& nodes = pointNode_;
  frame.xyz = gather(xyz, nodes, 3);
  frame.pointArrays.push_back({"Velocity", 3, gather(velocity, nodes, 3)});
  frame.pointArrays.push_back({kAcceleration, 3, gather(acceleration_, nodes, 3)});
  frame.pointArrays.push_back({"Stretch", 1, gather(stretch, nodes, 1)});
  if (pressure_) {
    // Bullet's pressure model (btSoftBody::applyForces): every node gets
    // the force normal * node area * kPR / |volume|, the volume that of the
    // closed surface now; the expression is Bullet's own, in btScalar.
    const btScalar p = 1 / btFabs(body.getVolume()) * body.m_cfg.kPR;
    frame.pointArrays.push_back({"Pressure", 1, std::vector<float>(nodes.size(), static_cast<float>(p))});
  }
  std::vector<uint8_t> flags(n, 0);
  if (flag_ == Scene::NodeFlag::Contact) {
    // The rigid contacts of the last solver step (Bullet refills m_rcontacts
    // in every step's collision detection).
    for (int i = 0; i < body.m_rcontacts.size(); ++i)
      flags[nodeIndex(body, body.m_rcontacts[i].m_node)] = 1;
    frame.pointArrays.push_back({"Contact", 1, gather(flags, nodes, 1)});
  } else {
    for (size_t i = 0; i < n; ++i) flags[i] = body.m_nodes[static_cast<int>(i)].m_im == 0 ? 1 : 0;
    frame.pointArrays.push_back({"Pinned", 1, gather(flags, nodes, 1)});
  }

  std::vector<float> areaRatio(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f)
    areaRatio[f] = static_cast<float>(
      triangleArea(body.m_nodes[static_cast<int>(faces_[f][0])].m_x,
                   body.m_nodes[static_cast<int>(faces_[f][1])].m_x,
                   body.m_nodes[static_cast<int>(faces_[f][2])].m_x) / restArea_[f]);
  frame.cellArrays.push_back({"AreaRatio", 1, std::move(areaRatio)});
  return frame;
}

void SoftBodyFields::copyAcceleration(FrameData& first) const {
  DataArray* a = findArray(first.pointArrays, kAcceleration);
  if (!a) throw std::runtime_error("copyAcceleration: the frame has no Acceleration");
  a->values = gather(acceleration_, firstPointNode_, 3);
}

std::string SoftBodyFields::nonFinite(const FrameData& frame) {
  if (!allFinite(frame.xyz)) return "points";
  for (const auto* arrays : {&frame.pointArrays, &frame.cellArrays})
    for (const DataArray& a : *arrays)
      if (!std::visit([](const auto& v) { return allFinite(v); }, a.values)) return a.name;
  return "";
}

} // namespace awc_sim
