#include "SoftBodyFields.h"

#include <BulletSoftBody/btSoftBody.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace awc_sim {

namespace {

double triangleArea(const btSoftBody& body, const std::array<int64_t, 3>& t) {
  const btVector3& a = body.m_nodes[static_cast<int>(t[0])].m_x;
  const btVector3& b = body.m_nodes[static_cast<int>(t[1])].m_x;
  const btVector3& c = body.m_nodes[static_cast<int>(t[2])].m_x;
  const double u[3] = {double(b.x()) - a.x(), double(b.y()) - a.y(), double(b.z()) - a.z()};
  const double v[3] = {double(c.x()) - a.x(), double(c.y()) - a.y(), double(c.z()) - a.z()};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

int nodeIndex(const btSoftBody& body, const btSoftBody::Node* n) {
  const std::ptrdiff_t i = n - &body.m_nodes[0];
  if (i < 0 || i >= body.m_nodes.size()) throw std::runtime_error("a link or contact names no node of the body");
  return static_cast<int>(i);
}

template <class T> bool allFinite(const std::vector<T>& v) {
  for (const T& x : v)
    if (!std::isfinite(static_cast<double>(x))) return false;
  return true;
}

} // namespace

SoftBodyFields::SoftBodyFields(const btSoftBody& body,
                               std::vector<std::array<int64_t, 3>> triangles,
                               Scene::NodeFlag flag, double dt)
  : triangles_(std::move(triangles)), flag_(flag), dt_(dt), pressure_(body.m_cfg.kPR != 0) {
  const int numNodes = body.m_nodes.size();
  restArea_.resize(triangles_.size());
  for (size_t f = 0; f < triangles_.size(); ++f) {
    restArea_[f] = triangleArea(body, triangles_[f]);
    if (!(restArea_[f] > 0))
      throw std::runtime_error("triangle " + std::to_string(f) + " has no area at frame 0");
  }
  linkCount_.assign(static_cast<size_t>(numNodes), 0);
  for (int i = 0; i < body.m_links.size(); ++i)
    for (int k = 0; k < 2; ++k) ++linkCount_[nodeIndex(body, body.m_links[i].m_n[k])];
  for (int i = 0; i < numNodes; ++i)
    if (linkCount_[i] == 0)
      throw std::runtime_error("node " + std::to_string(i) + " has no link (no Stretch)");
  lastVelocity_.assign(3 * static_cast<size_t>(numNodes), 0.0f);
}

FrameData SoftBodyFields::capture(const btSoftBody& body) {
  const int numNodes = body.m_nodes.size();
  const size_t n = static_cast<size_t>(numNodes);
  FrameData frame;
  frame.xyz.resize(3 * n);
  std::vector<float> velocity(3 * n), acceleration(3 * n, 0.0f);
  for (int i = 0; i < numNodes; ++i) {
    const btSoftBody::Node& node = body.m_nodes[i];
    for (int c = 0; c < 3; ++c) {
      frame.xyz[3 * i + c] = static_cast<float>(node.m_x[c]);
      velocity[3 * i + c] = static_cast<float>(node.m_v[c]);
    }
  }
  if (!first_) {
    for (size_t j = 0; j < 3 * n; ++j)
      acceleration[j] = static_cast<float>(
        (static_cast<double>(velocity[j]) - static_cast<double>(lastVelocity_[j])) / dt_);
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
  std::vector<float> stretch(n);
  for (size_t i = 0; i < n; ++i) stretch[i] = static_cast<float>(stretchSum[i] / linkCount_[i]);

  frame.pointArrays.push_back({"Velocity", 3, std::move(velocity)});
  frame.pointArrays.push_back({kAcceleration, 3, std::move(acceleration)});
  frame.pointArrays.push_back({"Stretch", 1, std::move(stretch)});
  if (pressure_) {
    // Bullet's pressure model (btSoftBody::applyForces): every node gets
    // the force normal * node area * kPR / |volume|, the volume that of the
    // closed surface now; the expression is Bullet's own, in btScalar.
    const btScalar p = 1 / btFabs(body.getVolume()) * body.m_cfg.kPR;
    frame.pointArrays.push_back({"Pressure", 1, std::vector<float>(n, static_cast<float>(p))});
  }
  std::vector<uint8_t> flags(n, 0);
  if (flag_ == Scene::NodeFlag::Contact) {
    // The rigid contacts of the last solver step (Bullet refills m_rcontacts
    // in every step's collision detection).
    for (int i = 0; i < body.m_rcontacts.size(); ++i)
      flags[nodeIndex(body, body.m_rcontacts[i].m_node)] = 1;
    frame.pointArrays.push_back({"Contact", 1, std::move(flags)});
  } else {
    for (int i = 0; i < numNodes; ++i) flags[i] = body.m_nodes[i].m_im == 0 ? 1 : 0;
    frame.pointArrays.push_back({"Pinned", 1, std::move(flags)});
  }

  std::vector<float> areaRatio(triangles_.size());
  for (size_t f = 0; f < triangles_.size(); ++f)
    areaRatio[f] = static_cast<float>(triangleArea(body, triangles_[f]) / restArea_[f]);
  frame.cellArrays.push_back({"AreaRatio", 1, std::move(areaRatio)});
  return frame;
}

std::string SoftBodyFields::nonFinite(const FrameData& frame) {
  if (!allFinite(frame.xyz)) return "points";
  for (const auto* arrays : {&frame.pointArrays, &frame.cellArrays})
    for (const DataArray& a : *arrays)
      if (!std::visit([](const auto& v) { return allFinite(v); }, a.values)) return a.name;
  return "";
}

} // namespace awc_sim
