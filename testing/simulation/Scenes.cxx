#include "Scenes.h"

#include "Tearing.h"

#include <btBulletDynamicsCommon.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace awc_sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Friction of the static colliders; Bullet's soft-rigid contacts use the
// product of this and the soft body's kDF.
constexpr double kRigidFriction = 0.8;

} // namespace

std::string jsonNumber(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::string jsonVector(double x, double y, double z) {
  return "[" + jsonNumber(x) + ", " + jsonNumber(y) + ", " + jsonNumber(z) + "]";
}

const std::vector<SceneDefaults>& sceneDefaults() {
  static const std::vector<SceneDefaults> scenes = {
    {"cloth", "a 2 m x 2 m cloth dropped over a rigid sphere (r = 0.5 m) onto the ground",
     "N x N cloth nodes", 128, 4, 100, 1.0 / 60.0, 3, 6},
    {"flag", "a 1.5 m x 1 m flag pinned at its two pole-side corners, in gusty wind",
     "N nodes along the flag, round(2N/3) up the pole", 64, 6, 180, 1.0 / 60.0, 8, 6},
    {"ball", "a pressurized soft ball (r = 0.4 m) dropped onto the ground, bouncing",
     "N surface nodes (Bullet's CreateEllipsoid)", 1024, 20, 150, 1.0 / 60.0, 4, 6},
    {"tear", "a 1 m x 1 m cloth hung from a rod, its two slit legs pulled apart: it tears",
     "N x N cloth nodes before the tear", 48, 8, 100, 1.0 / 60.0, 4, 8},
  };
  return scenes;
}

const SceneDefaults* findScene(const std::string& name) {
  for (const auto& s : sceneDefaults())
    if (name == s.name) return &s;
  return nullptr;
}

// --- Scene ---------------------------------------------------------------------

Scene::Scene() {
  config_ = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btSoftRigidDynamicsWorld>(
    dispatcher_.get(), broadphase_.get(), solver_.get(), config_.get());
  world_->setGravity(btVector3(0, 0, btScalar(-kGravity)));

  btSoftBodyWorldInfo& info = world_->getWorldInfo();
  info.m_broadphase = broadphase_.get();
  info.m_dispatcher = dispatcher_.get();
  info.m_gravity = btVector3(0, 0, btScalar(-kGravity));
  info.air_density = btScalar(1.2); // kg/m^3
  info.water_density = 0;
  info.water_offset = 0;
  info.water_normal = btVector3(0, 0, 0);
  info.m_sparsesdf.Initialize();
  // The rigid colliders are seen through a sparse signed-distance field,
  // interpolated trilinearly: over Bullet's default 0.25 m voxels that
  // misplaces a 0.5 m sphere's surface by a centimetre or more.
  info.m_sparsesdf.setDefaultVoxelsz(btScalar(0.05));
  info.m_sparsesdf.Reset();
}

Scene::~Scene() {
  if (soft_) {
    world_->removeSoftBody(soft_);
    delete soft_;
  }
  for (auto& body : rigidBodies_) world_->removeRigidBody(body.get());
  rigidBodies_.clear();
  motionStates_.clear();
  shapes_.clear();
  world_.reset();
}

void Scene::addStatic(btCollisionShape* shape, double cx, double cy, double cz, double friction) {
  shapes_.emplace_back(shape);
  btTransform t;
  t.setIdentity();
  t.setOrigin(btVector3(btScalar(cx), btScalar(cy), btScalar(cz)));
  motionStates_.push_back(std::make_unique<btDefaultMotionState>(t));
  btRigidBody::btRigidBodyConstructionInfo ci(0, motionStates_.back().get(), shape);
  ci.m_friction = btScalar(friction);
  rigidBodies_.push_back(std::make_unique<btRigidBody>(ci));
  world_->addRigidBody(rigidBodies_.back().get());
}

void Scene::addStaticBox(double hx, double hy, double hz, double cx, double cy, double cz,
                         double friction) {
  addStatic(new btBoxShape(btVector3(btScalar(hx), btScalar(hy), btScalar(hz))), cx, cy, cz,
            friction);
}

void Scene::addStaticSphere(double radius, double cx, double cy, double cz, double friction) {
  addStatic(new btSphereShape(btScalar(radius)), cx, cy, cz, friction);
}

void Scene::setSoftBody(btSoftBody* body) {
  soft_ = body;
  world_->addSoftBody(soft_);
}

void Scene::step(double t, double h) {
  if (beforeStep) beforeStep(t);
  // maxSubSteps = 0: exactly one internal step of h seconds, no interpolation
  // and no time accumulator, so the step count never depends on rounding.
  world_->stepSimulation(btScalar(h), 0, btScalar(h));
}

// --- the scenes ------------------------------------------------------------------

namespace {

// Bending springs of a CreatePatch grid: links from each node to the nodes
// two rows and two columns away, in their own, softer material.  (Bullet's
// generateBendingConstraints(2) does the same for any mesh but builds a dense
// node-by-node adjacency matrix: 1 GiB and seconds for a 128 x 128 cloth.)
void addGridBendingLinks(btSoftBody* body, int nx, int ny, double stiffness) {
  btSoftBody::Material* bend = body->appendMaterial();
  bend->m_kLST = btScalar(stiffness);
  bend->m_kAST = btScalar(stiffness);
  bend->m_flags -= btSoftBody::fMaterial::DebugDraw;
  auto id = [nx](int ix, int iy) { return iy * nx + ix; };
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      if (ix + 2 < nx) body->appendLink(id(ix, iy), id(ix + 2, iy), bend);
      if (iy + 2 < ny) body->appendLink(id(ix, iy), id(ix, iy + 2), bend);
    }
  }
}

} // namespace

void addCommonParams(Scene& s, const SceneOptions& o) {
  s.params.emplace_back("gravity", jsonVector(0, 0, -kGravity));
  s.params.emplace_back("air_density", jsonNumber(1.2));
  s.params.emplace_back("dt", jsonNumber(o.dt));
  s.params.emplace_back("substeps", std::to_string(o.substeps));
  s.params.emplace_back("solver_step", jsonNumber(o.dt / o.substeps));
  s.params.emplace_back("position_iterations", std::to_string(o.iterations));
}

namespace {

// Cloth patch, 2 m x 2 m, N x N nodes, held horizontally 0.25 m above a
// static sphere (radius 0.5 m, resting on the ground) and slightly off its
// centre so that it slides and folds asymmetrically, then let go.
std::unique_ptr<Scene> buildCloth(const SceneOptions& o) {
  auto s = std::make_unique<Scene>();
  const double half = 1.0, height = 1.25;
  const double sphereR = 0.5, sphereC[3] = {0.0, 0.0, 0.5};
  const double offset[2] = {0.12, 0.07};
  const double mass = 0.6; // kg: 150 g/m^2
  const double friction = 0.4;

  s->addStaticBox(10, 10, 0.5, 0, 0, -0.5, kRigidFriction); // ground, top at z = 0
  s->addStaticSphere(sphereR, sphereC[0], sphereC[1], sphereC[2], kRigidFriction);

  const int n = o.resolution;
  btSoftBodyWorldInfo& info = s->world()->getWorldInfo();
  auto corner = [&](double x, double y) {
    return btVector3(btScalar(offset[0] + x), btScalar(offset[1] + y), btScalar(height));
  };
  btSoftBody* cloth = btSoftBodyHelpers::CreatePatch(
    info, corner(-half, -half), corner(half, -half), corner(-half, half), corner(half, half),
    n, n, 0 /* nothing pinned */, true /* shear diagonals */);
  btSoftBody::Material* mat = cloth->m_materials[0];
  mat->m_kLST = btScalar(0.9);
  mat->m_kAST = btScalar(0.9);
  addGridBendingLinks(cloth, n, n, 0.25);

  cloth->m_cfg.piterations = o.iterations;
  cloth->m_cfg.kDF = btScalar(friction);
  cloth->m_cfg.kDP = btScalar(0.005);
  cloth->m_cfg.kCHR = btScalar(1.0);
  cloth->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  cloth->getCollisionShape()->setMargin(btScalar(0.01));
  cloth->setTotalMass(btScalar(mass), true);
  s->setSoftBody(cloth);

  s->params.emplace_back("size", "[2.0, 2.0]");
  s->params.emplace_back("nodes", "[" + std::to_string(n) + ", " + std::to_string(n) + "]");
  s->params.emplace_back("initial_height", jsonNumber(height));
  s->params.emplace_back("initial_center", jsonVector(offset[0], offset[1], height));
  s->params.emplace_back("mass", jsonNumber(mass));
  s->params.emplace_back("stretch_stiffness", jsonNumber(0.9));
  s->params.emplace_back("bending_stiffness", jsonNumber(0.25));
  s->params.emplace_back("damping", jsonNumber(0.005));
  s->params.emplace_back("friction", jsonNumber(friction));
  s->params.emplace_back("rigid_friction", jsonNumber(kRigidFriction));
  s->params.emplace_back("collision_margin", jsonNumber(0.01));
  s->params.emplace_back("sphere_center", jsonVector(sphereC[0], sphereC[1], sphereC[2]));
  s->params.emplace_back("sphere_radius", jsonNumber(sphereR));
  s->params.emplace_back("ground_z", jsonNumber(0));
  addCommonParams(*s, o);
  return s;
}

// Flag, 1.5 m along x and 1 m up, its pole edge at x = 0 from z = 2 m to
// 3 m; only its two pole-side corners are pinned (the nodes within 3 cm of
// them).  It starts flat in the x-z plane; the wind blows along +x with
// deterministic gusts (speed, a slow swing of direction about z, a little
// up and down).  No ground: the flag never gets near it.
std::unique_ptr<Scene> buildFlag(const SceneOptions& o) {
  auto s = std::make_unique<Scene>();
  const double length = 1.5, heightSpan = 1.0, bottom = 2.0;
  const double mass = 0.25; // kg
  const double windSpeed = 6.0; // m/s, mean
  const double kLift = 0.2, kDrag = 0.6;

  const int nx = o.resolution;
  const int nz = std::max(3, static_cast<int>(std::lround(o.resolution * heightSpan / length)));
  btSoftBodyWorldInfo& info = s->world()->getWorldInfo();
  btSoftBody* flag = btSoftBodyHelpers::CreatePatch(
    info,
    btVector3(0, 0, btScalar(bottom)),                        // corner00: pole, bottom
    btVector3(btScalar(length), 0, btScalar(bottom)),         // corner10
    btVector3(0, 0, btScalar(bottom + heightSpan)),           // corner01: pole, top
    btVector3(btScalar(length), 0, btScalar(bottom + heightSpan)),
    nx, nz, 0 /* pins: below, after the masses */, true /* shear diagonals */);
  btSoftBody::Material* mat = flag->m_materials[0];
  mat->m_kLST = btScalar(0.9);
  mat->m_kAST = btScalar(0.9);
  addGridBendingLinks(flag, nx, nz, 0.1);

  flag->m_cfg.piterations = o.iterations;
  flag->m_cfg.aeromodel = btSoftBody::eAeroModel::V_TwoSidedLiftDrag;
  flag->m_cfg.kLF = btScalar(kLift);
  flag->m_cfg.kDG = btScalar(kDrag);
  flag->m_cfg.kDP = btScalar(0.002);
  flag->setTotalMass(btScalar(mass), true);
  // Pinned (mass 0, after setTotalMass, which gives every node a mass): the
  // nodes within 3 cm of the two pole-side corners, like a grommet.  A single
  // pinned node would carry the whole load on its few links, which Bullet's
  // position solver then stretches to several times their length; at coarse
  // resolutions the corner node is the only one that close.
  const double grommet = 0.03;
  std::vector<int> pinned;
  for (int iz = 0; iz < nz; ++iz) {
    for (int ix = 0; ix < nx; ++ix) {
      const double x = length * ix / (nx - 1), zb = heightSpan * iz / (nz - 1);
      const double zt = heightSpan - zb;
      if (std::hypot(x, zb) <= grommet + 1e-9 || std::hypot(x, zt) <= grommet + 1e-9) {
        flag->setMass(iz * nx + ix, 0);
        pinned.push_back(iz * nx + ix);
      }
    }
  }
  s->setSoftBody(flag);
  s->nodeFlag = Scene::NodeFlag::Pinned;

  s->beforeStep = [flag, windSpeed](double t) {
    const double speed = windSpeed * (1.0 + 0.25 * std::sin(2 * kPi * 0.35 * t)
                                          + 0.10 * std::sin(2 * kPi * 1.7 * t + 0.5));
    const double yaw = (12.0 * kPi / 180.0) * std::sin(2 * kPi * 0.21 * t + 0.3)
                     + (4.0 * kPi / 180.0);
    const double up = 0.05 * std::sin(2 * kPi * 0.9 * t);
    flag->setWindVelocity(btVector3(btScalar(speed * std::cos(yaw)),
                                    btScalar(speed * std::sin(yaw)),
                                    btScalar(speed * up)));
  };

  s->params.emplace_back("size", "[" + jsonNumber(length) + ", " + jsonNumber(heightSpan) + "]");
  s->params.emplace_back("nodes", "[" + std::to_string(nx) + ", " + std::to_string(nz) + "]");
  s->params.emplace_back("pole_x", jsonNumber(0));
  s->params.emplace_back("pole_z", "[" + jsonNumber(bottom) + ", " + jsonNumber(bottom + heightSpan) + "]");
  std::string pinnedList;
  for (int id : pinned) pinnedList += (pinnedList.empty() ? "" : ", ") + std::to_string(id);
  s->params.emplace_back("pinned_radius", jsonNumber(grommet));
  s->params.emplace_back("pinned_nodes", "[" + pinnedList + "]");
  s->params.emplace_back("mass", jsonNumber(mass));
  s->params.emplace_back("stretch_stiffness", jsonNumber(0.9));
  s->params.emplace_back("bending_stiffness", jsonNumber(0.1));
  s->params.emplace_back("damping", jsonNumber(0.002));
  s->params.emplace_back("aero_model", "\"V_TwoSidedLiftDrag\"");
  s->params.emplace_back("lift_coefficient", jsonNumber(kLift));
  s->params.emplace_back("drag_coefficient", jsonNumber(kDrag));
  s->params.emplace_back("wind",
    "\"speed = " + jsonNumber(windSpeed) + " * (1 + 0.25 sin(2 pi 0.35 t) + 0.10 sin(2 pi 1.7 t + 0.5)) m/s; "
    "yaw = 12 deg * sin(2 pi 0.21 t + 0.3) + 4 deg about z from +x; vertical = 0.05 * speed * sin(2 pi 0.9 t)\"");
  addCommonParams(*s, o);
  return s;
}

// Soft ball: Bullet's CreateEllipsoid (convex hull of N Hammersley points on
// a sphere of radius 0.4 m), inflated by the pressure model (before t = 0,
// see below), dropped from a centre height of 1.3 m with a small sideways
// velocity onto the ground.
std::unique_ptr<Scene> buildBall(const SceneOptions& o) {
  auto s = std::make_unique<Scene>();
  const double radius = 0.4, centerZ = 1.3;
  const double v0[3] = {0.6, 0.25, 0.0};
  const double mass = 1.0;
  const double kPressure = 60.0, kStretch = 0.9;
  const double kDamping = 0.001, kInflateSeconds = 1.0;
  const double friction = 0.6;

  s->addStaticBox(10, 10, 0.5, 0, 0, -0.5, kRigidFriction); // ground, top at z = 0

  btSoftBodyWorldInfo& info = s->world()->getWorldInfo();
  // CreateEllipsoid makes res + 3 points.
  btSoftBody* ball = btSoftBodyHelpers::CreateEllipsoid(
    info, btVector3(0, 0, btScalar(centerZ)),
    btVector3(btScalar(radius), btScalar(radius), btScalar(radius)), o.resolution - 3);
  btSoftBody::Material* mat = ball->m_materials[0];
  mat->m_kLST = btScalar(kStretch);
  mat->m_kAST = btScalar(kStretch);
  ball->m_cfg.piterations = o.iterations;
  ball->m_cfg.kPR = btScalar(kPressure);
  ball->m_cfg.kDF = btScalar(friction);
  ball->m_cfg.kDP = btScalar(kDamping);
  ball->m_cfg.kCHR = btScalar(1.0);
  ball->m_cfg.collisions = btSoftBody::fCollision::SDF_RS;
  ball->getCollisionShape()->setMargin(btScalar(0.01));
  ball->setTotalMass(btScalar(mass), true);
  s->setSoftBody(ball);
  // The hull as created: the links' rest lengths (m_rl) are its edges.
  const btScalar restVolume = ball->getVolume();

  // Inflation before t = 0: the pressure stretches the links until they hold
  // it, so frame 0 is the inflated ball at rest, not a ball blowing up.
  // Weightless and heavily damped for a fixed span, in the scene's own steps.
  const double h = o.dt / o.substeps;
  const int inflateSteps = static_cast<int>(std::lround(kInflateSeconds / h));
  const btVector3 g = info.m_gravity;
  info.m_gravity = btVector3(0, 0, 0);
  ball->m_cfg.kDP = btScalar(0.05);
  for (int i = 0; i < inflateSteps; ++i) s->step(0, h);
  ball->m_cfg.kDP = btScalar(kDamping);
  info.m_gravity = g;
  ball->setVelocity(btVector3(btScalar(v0[0]), btScalar(v0[1]), btScalar(v0[2])));
  const btScalar inflatedVolume = ball->getVolume();

  s->params.emplace_back("radius", jsonNumber(radius));
  s->params.emplace_back("initial_center", jsonVector(0, 0, centerZ));
  s->params.emplace_back("initial_velocity", jsonVector(v0[0], v0[1], v0[2]));
  s->params.emplace_back("surface_nodes_requested", std::to_string(o.resolution));
  s->params.emplace_back("mass", jsonNumber(mass));
  s->params.emplace_back("pressure_coefficient", jsonNumber(kPressure));
  s->params.emplace_back("stretch_stiffness", jsonNumber(kStretch));
  s->params.emplace_back("damping", jsonNumber(kDamping));
  s->params.emplace_back("inflation_before_t0",
    "\"" + jsonNumber(kInflateSeconds) + " s weightless, damping 0.05, same solver steps\"");
  s->params.emplace_back("volume_uninflated", jsonNumber(4.0 / 3.0 * kPi * radius * radius * radius));
  s->params.emplace_back("volume_rest", jsonNumber(std::fabs(restVolume)));
  s->params.emplace_back("volume_at_t0", jsonNumber(std::fabs(inflatedVolume)));
  s->params.emplace_back("friction", jsonNumber(friction));
  s->params.emplace_back("rigid_friction", jsonNumber(kRigidFriction));
  s->params.emplace_back("collision_margin", jsonNumber(0.01));
  s->params.emplace_back("ground_z", jsonNumber(0));
  addCommonParams(*s, o);
  return s;
}

} // namespace

std::unique_ptr<Scene> buildScene(const std::string& name, const SceneOptions& options) {
  if (name == "cloth") return buildCloth(options);
  if (name == "flag") return buildFlag(options);
  if (name == "ball") return buildBall(options);
  if (name == "tear") return buildTear(options);
  throw std::runtime_error("unknown scene '" + name + "'");
}

} // namespace awc_sim
