#include "plant_conformance_rig.h"

#include <stdexcept>

#include "refshape/sim/plant.h"
#include "refshape/sim/urdf_loader.h"

namespace refshape::sim::conformance {

std::vector<std::string> Engines() { return {"bullet", "mujoco"}; }

bool EngineAvailable(const std::string& engine) { return engine == "bullet"; }

Scenario LoadOnEngine(const std::filesystem::path& file, const std::string& engine,
                      std::vector<Override> extra) {
  if (engine != "bullet") extra.insert(extra.begin(), ParseOverride("physics.engine=" + engine));
  return LoadScenario(file, extra);
}

EngineRig MakeRig(const std::string& engine, const Scenario& scenario, const Eigen::VectorXd& q0,
                  const Eigen::VectorXd& qd0) {
  if (!EngineAvailable(engine)) throw std::invalid_argument("no plant for engine " + engine);
  EngineRig rig;
  rig.profile = LoadRobotProfile(scenario.robot);
  rig.description = LoadRobotDescription(rig.profile.urdf);
  FreezeJoints(rig.description, rig.profile.frozen_joints);
  const SensorSpec& ff = rig.profile.sensors.at(0);
  rig.sensor_link = rig.description.LinkIndex(ff.link);
  rig.sensor_radius = ff.radius;

  PhysicsConfig physics = scenario.physics;
  physics.lump_rigid_links = scenario.hand.rigid == RigidParts::kLumped;
  for (const SensorSpec& spec : rig.profile.sensors) physics.contact_links.push_back(spec.link);
  auto plant = std::make_unique<Plant>(rig.description, rig.profile.X_WB, physics);
  for (const SensorSpec& spec : rig.profile.sensors)
    plant->SetLinkContactMaterial(rig.description.LinkIndex(spec.link), scenario.sensor.dome(spec.radius));
  switch (scenario.obstacle.type) {
    case ObstacleType::kBox: rig.obstacle = plant->AddStaticBox(scenario.obstacle.box); break;
    case ObstacleType::kForearm: rig.obstacle = plant->AddForearmProxy(scenario.obstacle.forearm); break;
    case ObstacleType::kNone: break;
  }
  plant->SetState(q0, qd0);
  rig.plant = std::move(plant);

  const RobotDescription lumped = LumpFixedLinks(rig.description, {rig.profile.controlled_link, ff.link});
  RobotModelOptions options;
  options.X_WB = rig.profile.X_WB;
  options.gravity_W = Eigen::Vector3d(0, 0, -scenario.physics.gravity);
  rig.model = std::make_unique<RobotModel>(lumped, options);
  rig.model_sensor_link = lumped.LinkIndex(ff.link);
  return rig;
}

EngineRig MakeBareRig(const std::string& engine, const BareWorld& world) {
  if (!EngineAvailable(engine)) throw std::invalid_argument("no plant for engine " + engine);
  EngineRig rig;
  auto plant = std::make_unique<Plant>(world.description, world.X_WB, world.physics);
  for (const auto& [link, material] : world.link_materials) plant->SetLinkContactMaterial(link, material);
  for (const BareBox& b : world.boxes) plant->AddStaticBox(b.X_WO, b.size, b.material);
  plant->SetState(Eigen::VectorXd::Zero(plant->num_dofs()), Eigen::VectorXd::Zero(plant->num_dofs()));
  rig.plant = std::move(plant);
  return rig;
}

}  // namespace refshape::sim::conformance
