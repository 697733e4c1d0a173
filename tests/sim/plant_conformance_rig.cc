#include "plant_conformance_rig.h"

#include <cmath>
#include <stdexcept>

#include "refshape/sim/plant_factory.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/urdf_loader.h"
#include "refshape/sim/world.h"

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
  if (engine != "mujoco") return nullptr;
  if (check == "impact")
    return "known defect: the free-arm impact peaks at 32.22 N, -3.2 % of the analytic 33.29 N at 1 ms "
           "(-0.53 % at 0.1 ms): 0.2 % outside the 3 % bound; MuJoCo's discrete contact law at 1 ms is not "
           "yet derived (an explicit spring-damper under semi-implicit Euler loses only 0.02 %)";
  if (check == "finger_servos")
    return "known defect: NaN in qacc at ffj2 at the second 0.25 ms substep; the cause measured is not the "
           "servo but the frictionless plate's contact with ff_distal's cylinder (0.85 mm deep at the start, "
           "the default rigid link material: MuJoCo's K = 2.8e16 on an explicit reference) beside the dome's";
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
