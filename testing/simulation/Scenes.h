// The scenes of awc_simulate, each a Bullet soft-rigid world holding one
// soft body whose nodes and faces become the output mesh (in the tear
// scene a mesh that changes as the cloth tears).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

class btBroadphaseInterface;
class btCollisionDispatcher;
class btCollisionShape;
class btDefaultMotionState;
class btRigidBody;
class btSequentialImpulseConstraintSolver;
class btSoftBody;
class btSoftBodyRigidBodyCollisionConfiguration;
class btSoftRigidDynamicsWorld;

namespace awc_sim {

class Tearing;

// What the command line sets; a value < 0 means "the scene's default".
struct SceneOptions {
  int resolution = -1;
  int frames = -1;
  double dt = -1;     // seconds between frames
  int substeps = -1;  // solver steps per frame
  int iterations = -1; // position-solver iterations per solver step
};

// Per-scene defaults, for --help and for filling SceneOptions.
struct SceneDefaults {
  const char* name;
  const char* summary;
  const char* resolutionMeaning;
  int resolution;
  int minResolution;
  int frames;
  double dt;
  int substeps;
  int iterations;
};

const std::vector<SceneDefaults>& sceneDefaults();
const SceneDefaults* findScene(const std::string& name);

// A built scene: the Bullet world, its rigid colliders and the soft body.
// Owns everything and takes it apart in the order Bullet needs.
class Scene {
public:
  Scene();
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  // One solver step of h seconds; t is the simulation time at its start.
  void step(double t, double h);

  btSoftBody* body() const { return soft_; }

  // Scene parameters for the .json side file, as (key, JSON value) pairs.
  std::vector<std::pair<std::string, std::string>> params;
  // Called before every solver step with the time at its start (wind gusts).
  std::function<void(double)> beforeStep;
  // The integer point array written with every frame: which nodes touch a
  // rigid collider (Bullet's rigid contacts; scenes with colliders), or
  // which are pinned (inverse mass 0; the flag, which touches nothing).
  enum class NodeFlag { Contact, Pinned };
  NodeFlag nodeFlag = NodeFlag::Contact;
  // The tear scene's tearing (it cuts the body's links before each solver
  // step, in beforeStep); nullptr where the mesh never changes.
  std::unique_ptr<Tearing> tearing;

  // --- used by the scene builders ---
  btSoftRigidDynamicsWorld* world() const { return world_.get(); }
  void addStaticBox(double hx, double hy, double hz, double cx, double cy, double cz, double friction);
  void addStaticSphere(double radius, double cx, double cy, double cz, double friction);
  void setSoftBody(btSoftBody* body); // takes ownership, adds it to the world

private:
  void addStatic(btCollisionShape* shape, double cx, double cy, double cz, double friction);

  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btSoftRigidDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btDefaultMotionState>> motionStates_;
  std::vector<std::unique_ptr<btRigidBody>> rigidBodies_;
  btSoftBody* soft_ = nullptr;
};

// Builds the named scene with the options' values (all filled in).
std::unique_ptr<Scene> buildScene(const std::string& name, const SceneOptions& options);

// --- for the scene builders (Scenes.cxx, TearScene.cxx) ---
std::unique_ptr<Scene> buildTear(const SceneOptions& options);
// A number or a vector (x, y, z) as JSON, 9 significant digits.
std::string jsonNumber(double v);
std::string jsonVector(double x, double y, double z);
// The parameters every scene has: gravity, air density, the time steps.
void addCommonParams(Scene& scene, const SceneOptions& options);
constexpr double kGravity = 9.81; // m/s^2, along -z (z is up)

} // namespace awc_sim
