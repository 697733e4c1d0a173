#include "plant_conformance_rig.h"

#include <cmath>
#include <stdexcept>

#include "refshape/sim/plant_factory.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/urdf_loader.h"
#include "refshape/sim/world.h"
#ifdef REFSHAPE_HAVE_MUJOCO
#include "refshape/sim/mujoco_plant.h"
#endif

namespace refshape::sim::conformance {

std::vector<std::string> Engines() {
  std::vector<std::string> names;
  for (const EngineKind& k : EngineKinds()) names.emplace_back(k.name);
  return names;
}

bool EngineAvailable(const std::string& engine) {
  for (const EngineKind& k : EngineKinds())
    if (k.name == engine) return k.available;
  return false;
}

const char* KnownDefect(const std::string& engine, const std::string& check) {
  // None today: every engine meets every check.
  (void)engine, (void)check;
  return nullptr;
}

Scenario LoadOnEngine(const std::filesystem::path& file, const std::string& engine,
                      std::vector<Override> extra) {
  extra.insert(extra.begin(), ParseOverride("physics.engine=" + engine));
  return LoadScenario(file, extra);
}

EngineRig MakeRig(const std::string& engine, const Scenario& scenario, const Eigen::VectorXd& q0,
                  const Eigen::VectorXd& qd0) {
  if (!EngineAvailable(engine)) throw std::invalid_argument("no plant for engine " + engine);
  Scenario s = scenario;
  s.hand.fingers = FingerMode::kFrozen;
  World world = Simulation(s).world();  // the scenario's world, as the simulation builds it
  world.q0 = q0;
  world.qd0 = qd0;
  PhysicsConfig physics = s.physics;
  for (const EngineKind& k : EngineKinds())
    if (k.name == engine) physics.engine = k.engine;
  EngineRig rig;
  rig.profile = LoadRobotProfile(s.robot);
  rig.description = world.robot;
  const SensorSpec& ff = rig.profile.sensors.at(0);
  rig.sensor_link = rig.description.LinkIndex(ff.link);
  rig.sensor_radius = ff.radius;
  rig.obstacle = s.obstacle.type == ObstacleType::kNone ? -1 : 0;
  rig.plant = MakePlant(world, physics);

  const RobotDescription lumped = LumpFixedLinks(rig.description, {rig.profile.controlled_link, ff.link});
  RobotModelOptions options;
  options.X_WB = rig.profile.X_WB;
  options.gravity_W = Eigen::Vector3d(0, 0, -s.physics.gravity);
  rig.model = std::make_unique<RobotModel>(lumped, options);
  rig.model_sensor_link = lumped.LinkIndex(ff.link);
  return rig;
}

double MujocoPairInvWeight(const EngineRig& rig, int link, int obstacle) {
#ifdef REFSHAPE_HAVE_MUJOCO
  if (const auto* p = dynamic_cast<const MujocoPlant*>(rig.plant.get())) return p->PairInvWeight(link, obstacle);
#endif
  (void)rig, (void)link, (void)obstacle;
  return std::nan("");
}

bool MujocoPairIsRigid(const EngineRig& rig, int link, int obstacle) {
#ifdef REFSHAPE_HAVE_MUJOCO
  if (const auto* p = dynamic_cast<const MujocoPlant*>(rig.plant.get())) return p->PairIsRigid(link, obstacle);
#endif
  (void)rig, (void)link, (void)obstacle;
  return false;
}

EngineRig MakeBareRig(const std::string& engine, const BareWorld& bare) {
  if (!EngineAvailable(engine)) throw std::invalid_argument("no plant for engine " + engine);
  World world;
  world.robot = bare.description;
  world.X_WB = bare.X_WB;
  world.lump_rigid_links = bare.physics.lump_rigid_links;
  world.contact_links = bare.physics.separate_links;
  for (const std::string& l : bare.physics.contact_links) world.contact_links.push_back(l);
  for (const auto& [link, material] : bare.link_materials)
    world.link_materials.push_back({bare.description.links[static_cast<std::size_t>(link)].name, material});
  world.joint_servos = bare.physics.joint_servos;
  for (const BareBox& b : bare.boxes) {
    ObstacleConfig o;
    o.type = ObstacleType::kBox;
    o.box.center = b.X_WO.translation();
    o.box.rpy = b.X_WO.rotation().eulerAngles(2, 1, 0).reverse();  // R = Rz(y) Ry(p) Rx(r)
    o.box.size = b.size;
    o.box.stiffness = b.material.stiffness;
    o.box.damping = b.material.damping;
    o.box.friction = b.material.friction;
    world.obstacles.push_back(o);
  }
  PhysicsConfig physics = bare.physics;
  physics.separate_links.clear();  // the world's contact links say it (World::contact_links)
  physics.contact_links.clear();
  for (const EngineKind& k : EngineKinds())
    if (k.name == engine) physics.engine = k.engine;
  EngineRig rig;
  rig.plant = MakePlant(world, physics);
  return rig;
}

}  // namespace refshape::sim::conformance
