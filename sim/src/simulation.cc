#include "refshape/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <sstream>

#include "refshape/io/number_text.h"
#include "refshape/sim/differential_ik.h"
#include "refshape/sim/embedded_controller.h"
#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/sim/obstacle_kind.h"
#include "refshape/sim/plant_factory.h"
#include "refshape/sim/robot_cache.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/sensor_model.h"
#include "refshape/sim/tick_loop.h"
#include "refshape/sim/strategy_registry.h"
#include "refshape/sim/tick_strategy.h"
#include "refshape/sim/trajectory.h"
#include "refshape/sim/urdf_loader.h"

namespace refshape::sim {
namespace {

std::string Vec(const Eigen::Vector3d& v) {
  return "[" + io::ShortNumberText(v.x()) + ", " + io::ShortNumberText(v.y()) + ", " + io::ShortNumberText(v.z()) + "]";
}

}  // namespace

struct Simulation::Impl {
  Scenario scenario;
  RobotProfile profile;
  RobotDescription description;        // the URDF with the finger joints frozen
  RobotDescription plant_description;  // what the plant simulates: `description`, or with compliant fingers movable
  RobotDescription model_description;  // lumped (see LumpFixedLinks): what the controller's model knows
  int model_controlled_link = -1;
  World world;                        // what the plant simulates (world.h), engine-neutral
  std::unique_ptr<PlantPort> plant;   // the world on the scenario's engine (plant_factory.h)
  std::optional<RobotModel> model;  // the controller's own model
  std::optional<EmbeddedController> controller;
  std::optional<DifferentialIk> ik;
  std::optional<QuinticTrajectory> trajectory;
  std::unique_ptr<TickStrategy> strategy;  // the tick loop's strategy stage (the chosen kind's)
  std::string strategy_name;               // as the run folder records it (OverrideStrategy)
  std::vector<SensorModel> sensors;
  std::vector<int> sensor_links;
  int controlled_link = -1;
  int obstacle = -1;
  Eigen::VectorXd q_start;
  run_folder::Scene scene;
  std::vector<int> scene_links;  // description link of each scene body (-1: the obstacle)
  Facts facts;

  void Setup();
  // The steps of Setup, in its order; each builds one component from its config.
  void LoadRobot(const std::filesystem::path& profile_file);
  void MakeWorld(const PhysicsConfig& physics, const SensorConfig& sensor);
  void MakePlant(const PhysicsConfig& physics);
  std::vector<JointServo> FingerServos(const PhysicsConfig& physics) const;
  void MakeObstacle(const ObstacleConfig& config);
  void MakeControllerModel(const PhysicsConfig& physics, const ControllerScenarioConfig& config);
  void MakeIk(const PhysicsConfig& physics, const ControllerScenarioConfig& config);
  void MakeStartPosture(const TrajectoryConfig& config);
  void MakeController(const PhysicsConfig& physics, const ControllerScenarioConfig& config);
  void MakeNominalTrajectory(const TrajectoryConfig& config);
  void MakeStrategy(const StrategyConfig& config);
  void MakeSensors(const SensorConfig& config, double dt, std::uint64_t seed);
  Eigen::VectorXd HomePosture() const;  // the profile's home, in arm-joint order [rad]
  io::InputError RobotError(const std::exception& e) const;
  Eigen::VectorXd SolveStatic(const Eigen::VectorXd& q0, const Eigen::Vector3d& p, double* error);
  void BuildScene();
};

namespace {

const char* GeometryName(Geometry::Type t) {
  switch (t) {
    case Geometry::Type::kBox:
      return "box";
    case Geometry::Type::kSphere:
      return "sphere";
    case Geometry::Type::kCylinder:
      return "cylinder";
    case Geometry::Type::kMesh:
      return "mesh";
  }
  return "?";
}

// robots/README.md: a sensor's collision sphere of `radius` is centred at its link's origin. A link
// without collision geometry gets that sphere; a link with geometry must already have it (a sphere
// centred at the origin, of that radius): otherwise the profile would declare one dome and the
// simulation touch with another.
void ApplySensorSphere(const RobotProfile& p, std::size_t i, Link* link) {
  const SensorSpec& spec = p.sensors[i];
  const std::string key = "key 'sensors[" + std::to_string(i) + "].radius'";
  const std::string value = io::NumberText(spec.radius);
  const std::string who = "link '" + link->name + "' of " + p.urdf.string();
  const std::string either =
      " centred at its origin, or a link without <collision> (the sphere is then created)";
  if (link->collisions.empty()) {
    Geometry g;
    g.type = Geometry::Type::kSphere;
    g.radius = spec.radius;
    link->collisions.push_back(g);
    return;
  }
  constexpr double kTol = 1e-9;  // [m]: the URDF and the profile give the same number
  bool found = false;
  std::string kinds;
  for (const Geometry& g : link->collisions) {
    kinds += (kinds.empty() ? "" : ", ") + std::string(GeometryName(g.type));
    if (g.type != Geometry::Type::kSphere || g.origin.translation().norm() > kTol) continue;
    found = true;
    if (std::abs(g.radius - spec.radius) > kTol)
      throw io::InputError(
          {p.file.string(), spec.line}, key, value,
          "differs from the collision sphere of " + who + " (radius " +
              io::ShortNumberText(g.radius) + " m)",
          "the URDF's radius " + io::ShortNumberText(g.radius) + " m" +
              ", or a link without <collision> (the profile's sphere is then created)");
  }
  if (!found)
    throw io::InputError({p.file.string(), spec.line}, key, value,
                     "is the radius of a collision sphere that " + who +
                         " does not have: its <collision> is " + kinds +
                         ", with no sphere centred at the link origin",
                     "a sensor link whose collision geometry includes a sphere of radius " + value +
                         " m" + either);
}

}  // namespace

void Simulation::Impl::Setup() {
  const Scenario& s = scenario;
  LoadRobot(s.robot);
  MakeWorld(s.physics, s.sensor);
  MakeObstacle(s.obstacle);
  MakeControllerModel(s.physics, s.controller);
  MakeIk(s.physics, s.controller);
  MakeStartPosture(s.trajectory);
  MakePlant(s.physics);
  MakeController(s.physics, s.controller);
  MakeNominalTrajectory(s.trajectory);
  MakeStrategy(s.strategy);
  MakeSensors(s.sensor, s.physics.dt, s.seed);
  BuildScene();
}

// The profile and its URDF, with the hand frozen; its links named by the profile must exist, and the
// movable joints after freezing must be exactly the profile's arm joints, in order.
void Simulation::Impl::LoadRobot(const std::filesystem::path& profile_file) {
  // A sweep's fork runner preloaded it (robot_cache.h); otherwise loaded here.
  LoadedRobot loaded = LoadRobotCached(profile_file);
  profile = std::move(loaded.profile);
  description = std::move(loaded.description);
  plant_description = description;
  const FreezeSource frozen_source{profile.file.string(), "frozen_joints", profile.frozen_lines};
  FreezeJoints(description, profile.frozen_joints, &frozen_source);
  std::vector<std::string> names;
  for (int j : description.MovableJoints()) names.push_back(description.joints[static_cast<std::size_t>(j)].name);
  if (names != profile.arm_joints) {
    std::string got;
    for (const std::string& n : names) got += (got.empty() ? "" : ", ") + n;
    throw io::InputError({profile.file.string(), 0},
                     "key 'arm_joints' does not match the URDF's movable joints after freezing "
                     "frozen_joints (" + got + "); allowed: exactly those, in that order");
  }
  facts.joint_names = names;
  facts.urdf = profile.urdf;
  facts.num_dofs = static_cast<int>(names.size());
  for (const Link& link : description.links)
    for (const std::vector<Geometry>* geometries : {&link.collisions, &link.visuals})
      for (const Geometry& g : *geometries)
        if (g.type == Geometry::Type::kMesh && !g.mesh_path.empty()) facts.mesh_files.emplace_back(g.mesh_path);
  std::sort(facts.mesh_files.begin(), facts.mesh_files.end());
  facts.mesh_files.erase(std::unique(facts.mesh_files.begin(), facts.mesh_files.end()), facts.mesh_files.end());

  controlled_link = description.LinkIndex(profile.controlled_link);
  if (controlled_link < 0)
    throw io::InputError({profile.file.string(), 0}, "key 'controlled_point.link'", profile.controlled_link,
                     "is not a link of " + profile.urdf.string(), "a link name of the URDF");
  for (const std::string& name : profile.arm_joints) {
    const Joint& j = description.joints[static_cast<std::size_t>(description.JointIndex(name))];
    if (!j.mimic_joint.empty())
      throw io::InputError({profile.file.string(), 0}, "key 'arm_joints'", name,
                       "follows joint '" + j.mimic_joint + "' through <mimic> in " +
                           profile.urdf.string() +
                           " (the embedded controller drives independent joints)",
                       "freeze it in frozen_joints, with its leader");
  }
  for (std::size_t i = 0; i < profile.sensors.size(); ++i) {
    const SensorSpec& spec = profile.sensors[i];
    const int link = description.LinkIndex(spec.link);
    if (link < 0)
      throw io::InputError({profile.file.string(), spec.line},
                       "key 'sensors[" + std::to_string(i) + "].link'", spec.link,
                       "is not a link of " + profile.urdf.string(), "a link name of the URDF");
    ApplySensorSphere(profile, i, &description.links[static_cast<std::size_t>(link)]);
    plant_description.links[static_cast<std::size_t>(link)].collisions =
        description.links[static_cast<std::size_t>(link)].collisions;  // FreezeJoints keeps the link order
    sensor_links.push_back(link);
  }
}

// The plant and the controller's model check their own preconditions with std::invalid_argument.
// What is built from the user's profile and URDF (checked by LoadRobot and by the loader) and still
// fails is bad input: reported with both files, never as an internal error.
io::InputError Simulation::Impl::RobotError(const std::exception& e) const {
  return io::InputError({profile.file.string(), 0},
                        "the robot of " + profile.urdf.string() + " cannot be built: " + e.what());
}

// The world (world.h): the robot with its rigid parts lumped (the frozen hand into the flange, the
// sensor links too: with compliant fingers into their distal phalanges), the sensor links as contact
// links (their shapes keep their own contact reading and the dome's material, per contact point);
// `hand.rigid: per_link` keeps one body per URDF link instead. Each dome's end stop is its height:
// the profile's sphere radius (sensor_links follow profile.sensors).
void Simulation::Impl::MakeWorld(const PhysicsConfig& physics, const SensorConfig& sensor) {
  const bool compliant = scenario.hand.fingers == FingerMode::kCompliant;
  world.robot = compliant ? plant_description : description;
  world.X_WB = profile.X_WB;
  world.lump_rigid_links = scenario.hand.rigid == RigidParts::kLumped;
  for (const SensorSpec& spec : profile.sensors) world.contact_links.push_back(spec.link);
  if (compliant) world.joint_servos = FingerServos(physics);
  for (std::size_t i = 0; i < sensor_links.size(); ++i)
    world.link_materials.push_back({profile.sensors[i].link, sensor.dome(profile.sensors[i].radius)});
}

// The world on the scenario's engine (plant_factory.h). What the plant refuses of the user's profile
// and URDF (checked by LoadRobot and by the loader) is bad input, reported with both files.
void Simulation::Impl::MakePlant(const PhysicsConfig& physics) {
  try {
    plant = sim::MakePlant(world, physics, scenario.file.string());
  } catch (const UnsupportedByEngine& e) {
    throw io::InputError({scenario.file.string(), 0}, "key 'physics.engine'",
                         std::string(io::ChoiceName<Engine>(kEngineNames, physics.engine)), std::string("cannot run this scenario: ") + e.what(),
                         "physics.engine: bullet");
  } catch (const std::invalid_argument& e) {
    throw RobotError(e);
  }
}

// Compliant fingers: each frozen joint that is not a <mimic> follower is held at its profile value by
// the plant's joint loop. That loop is explicit (evaluated every substep h): with the joint's own
// inertia I (the diagonal of the hand's mass matrix, a lower bound of what the joint drives),
// (h^2 K + 2 h D) / I <= 1 keeps it stable (semi-implicit Euler needs < 4; docs/simulator.md).
std::vector<JointServo> Simulation::Impl::FingerServos(const PhysicsConfig& physics) const {
  const HandConfig& hand = scenario.hand;
  const RobotDescription tree = LumpFixedLinks(plant_description, {});
  RobotModelOptions options;
  const RobotModel hand_model(tree, options);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(hand_model.num_dofs());
  const std::vector<int> movable = tree.MovableJoints();
  for (std::size_t k = 0; k < movable.size(); ++k) {
    const std::string& name = tree.joints[static_cast<std::size_t>(movable[k])].name;
    if (auto it = profile.frozen_joints.find(name); it != profile.frozen_joints.end())
      q[static_cast<Eigen::Index>(k)] = it->second;
    else if (auto h = profile.home.find(name); h != profile.home.end())
      q[static_cast<Eigen::Index>(k)] = h->second;
  }
  const Eigen::MatrixXd H = hand_model.MassMatrix(q);
  const double h = physics.dt / physics.substeps();
  std::vector<JointServo> servos;
  for (std::size_t k = 0; k < movable.size(); ++k) {
    const Joint& j = plant_description.joints[static_cast<std::size_t>(plant_description.JointIndex(
        tree.joints[static_cast<std::size_t>(movable[k])].name))];
    const auto it = profile.frozen_joints.find(j.name);
    if (it == profile.frozen_joints.end() || !j.mimic_joint.empty()) continue;
    const double inertia = H(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k));
    const double load = (h * h * hand.finger_stiffness + 2 * h * hand.finger_damping) / inertia;
    if (!(load <= 1.0)) {
      const int needed = static_cast<int>(std::ceil(physics.substeps() * load));  // load falls at least as h
      throw io::InputError(
          {scenario.file.string(), 0}, "hand.fingers", "compliant",
          "is unstable at physics.dt / " + std::string(physics.substeps_key()) + " = " + io::ShortNumberText(h) + " s for joint '" +
              j.name + "' (inertia " + io::ShortNumberText(inertia) + " kg m^2, hand.finger_stiffness " +
              io::ShortNumberText(hand.finger_stiffness) + ", hand.finger_damping " +
              io::ShortNumberText(hand.finger_damping) + ": (h^2 K + 2 h D) / I = " + io::ShortNumberText(load) + ")",
          "(h^2 K + 2 h D) / I <= 1, e.g. " + std::string(physics.substeps_key()) + " >= " + std::to_string(needed) +
              " or a smaller stiffness or damping");
    }
    servos.push_back({j.name, it->second, hand.finger_stiffness, hand.finger_damping});
  }
  return servos;
}

// The scenario's one obstacle (obstacle_kind.h); a kind that builds a body is obstacle 0.
void Simulation::Impl::MakeObstacle(const ObstacleConfig& config) {
  world.obstacles.push_back(config);
  if (ObstacleKindOf(config.type).scene_body(config)) obstacle = 0;
}

// The controller's model: the same robot with the rigid (frozen) hand lumped into the flange link,
// keeping the controlled point's frame: identical dynamics, a third of the tree.
void Simulation::Impl::MakeControllerModel(const PhysicsConfig& physics, const ControllerScenarioConfig& config) {
  model_description = LumpFixedLinks(description, {profile.controlled_link});
  model_controlled_link = model_description.LinkIndex(profile.controlled_link);
  RobotModelOptions options;
  options.X_WB = profile.X_WB;
  options.gravity_W = Eigen::Vector3d(0, 0, -physics.gravity);
  options.mismatch.mass_scale = config.model_mass_scale;
  try {
    model.emplace(model_description, options);
  } catch (const std::invalid_argument& e) {
    throw RobotError(e);
  }
}

Eigen::VectorXd Simulation::Impl::HomePosture() const {
  Eigen::VectorXd q_home(facts.num_dofs);
  for (int i = 0; i < facts.num_dofs; ++i) q_home[i] = profile.home.at(profile.arm_joints[static_cast<std::size_t>(i)]);
  return q_home;
}

void Simulation::Impl::MakeIk(const PhysicsConfig& physics, const ControllerScenarioConfig& config) {
  DifferentialIkConfig ik_config;
  ik_config.link_index = model_controlled_link;
  ik_config.p_LP = profile.controlled_offset;
  ik_config.q_home = HomePosture();
  ik_config.dt = physics.dt;
  ik_config.k_ik = config.ik_gain;  // ValidateDifferentialIkConfig: k_ik * dt <= 1
  if (std::string err = ValidateDifferentialIkConfig(ik_config, *model); !err.empty())
    throw io::InputError({scenario.file.string(), 0}, "controller.ik_gain / physics.dt: differential IK: " + err);
  ik.emplace(*model, ik_config);
}

// The start posture: the IK solution at trajectory.start from home; then the whole straight segment
// must be reachable. The plant starts there, at rest.
void Simulation::Impl::MakeStartPosture(const TrajectoryConfig& config) {
  const std::string file = scenario.file.string();
  const Eigen::VectorXd q_home = HomePosture();
  double error = 0.0;
  q_start = SolveStatic(q_home, config.start, &error);
  facts.start_error = error;
  if (error > 1e-4)
    throw io::InputError({file, 0}, "key 'trajectory.start'", Vec(config.start),
                     "is unreachable for " + profile.file.filename().string() + " (the closest the "
                     "controlled point gets is " + io::ShortNumberText(error) + " m away)",
                     "a point in the robot's workspace, e.g. near its home point " +
                         Vec(model->PointPosition(q_home, model_controlled_link, profile.controlled_offset)));
  Eigen::VectorXd q = q_start;
  for (int k = 1; k <= 20; ++k) {
    const Eigen::Vector3d p = config.start + (config.end - config.start) * (k / 20.0);
    q = SolveStatic(q, p, &error);
    if (error > 1e-4)
      throw io::InputError({file, 0}, "key 'trajectory.end'", Vec(config.end),
                       "is not reachable along a straight line from trajectory.start (stuck " +
                           io::ShortNumberText(error) + " m from " + Vec(p) + ")",
                       "an end point the controlled point can reach in a straight line");
  }
  ik->Reset(q_start);
  world.q0 = q_start;
  world.qd0 = Eigen::VectorXd::Zero(facts.num_dofs);
}

// The embedded joint controller: pd_gravity takes the profile's gains, computed_torque the scenario's
// error dynamics (w = 2 pi bandwidth: Kp = w^2, Kd = 2 zeta w on every joint); either times the scales.
void Simulation::Impl::MakeController(const PhysicsConfig& physics, const ControllerScenarioConfig& config) {
  const int n = facts.num_dofs;
  const ControllerKind& kind = config.kind();
  ControllerGainsInput in;
  in.profile_kp = Eigen::Map<const Eigen::VectorXd>(profile.kp.data(), n);
  in.profile_kd = Eigen::Map<const Eigen::VectorXd>(profile.kd.data(), n);
  in.kp_scale = config.kp_scale;
  in.kd_scale = config.kd_scale;
  ControllerConfig cc;
  cc.type = kind.law;
  std::tie(cc.kp, cc.kd) = kind.gains(config.kind_params(), in);
  cc.q_home = HomePosture();
  cc.dt = physics.dt;
  if (std::string err = ValidateControllerConfig(cc, *model); !err.empty()) {
    throw io::InputError({kind.from_scenario(in) ? scenario.file.string() : profile.file.string(), 0},
                         "controller: " + err + kind.explain(config.kind_params(), in));
  }
  controller.emplace(*model, cc);
}

void Simulation::Impl::MakeNominalTrajectory(const TrajectoryConfig& config) {
  trajectory.emplace(config.Make());
  facts.motion_duration = trajectory->duration();
}

// The chosen kind's stage (strategy_registry.h), with what a strategy may use: the common gate, the
// control period and the controller's model at the controlled point.
void Simulation::Impl::MakeStrategy(const StrategyConfig& config) {
  StrategySetup setup;
  setup.fth = config.shaper().fth;
  setup.dt = scenario.physics.dt;
  setup.model = &*model;
  setup.link_index = model_controlled_link;
  setup.p_LP = profile.controlled_offset;
  strategy = config.MakeStage(setup);
}

void Simulation::Impl::MakeSensors(const SensorConfig& config, double dt, std::uint64_t seed) {
  for (std::size_t i = 0; i < sensor_links.size(); ++i) sensors.emplace_back(config, dt, seed * 1000003ULL + i);
}

Eigen::VectorXd Simulation::Impl::SolveStatic(const Eigen::VectorXd& q0, const Eigen::Vector3d& p,
                                              double* error) {
  // Iterate the differential IK at a standstill target; it converges geometrically when reachable.
  ik->Reset(q0);
  for (int it = 0; it < 2000; ++it) {
    ik->Step(p);
    const Eigen::Vector3d e =
        p - model->PointPosition(ik->q_ref(), model_controlled_link, profile.controlled_offset);
    if (e.norm() < 1e-9) break;
  }
  *error = (p - model->PointPosition(ik->q_ref(), model_controlled_link, profile.controlled_offset)).norm();
  return ik->q_ref();
}

namespace {

// The visuals of a description link, for the scene.
std::vector<run_folder::Visual> LinkVisuals(const Link& link) {
  using T = run_folder::Visual::Type;
  std::vector<run_folder::Visual> out;
  for (const Geometry& g : link.visuals) {
    run_folder::Visual v;
    v.X_BV = g.origin;
    v.rgba = g.rgba;
    switch (g.type) {
      case Geometry::Type::kBox: v.type = T::kBox; v.size = g.size; break;
      case Geometry::Type::kSphere: v.type = T::kSphere; v.radius = g.radius; break;
      case Geometry::Type::kCylinder: v.type = T::kCylinder; v.radius = g.radius; v.length = g.length; break;
      case Geometry::Type::kMesh: v.type = T::kMesh; v.mesh_file = g.mesh_path; v.mesh_scale = g.mesh_scale; break;
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace

void Simulation::Impl::BuildScene() {
  scene.strategy = std::string(scenario.strategy.name());
  for (std::size_t l = 0; l < description.links.size(); ++l) {
    const Link& link = description.links[l];
    if (link.visuals.empty()) continue;
    scene.bodies.push_back({link.name, LinkVisuals(link)});
    scene_links.push_back(static_cast<int>(l));
  }
  if (obstacle >= 0) {
    scene.bodies.push_back(*ObstacleKindOf(scenario.obstacle.type).scene_body(scenario.obstacle));
    scene_links.push_back(-1);
  }
  // The force arrow is drawn at the first sensor's link (the scene has a body for it when it has a
  // visual; otherwise no arrow).
  scene.sensor_body = -1;
  if (!profile.sensors.empty())
    for (std::size_t b = 0; b < scene.bodies.size(); ++b)
      if (scene.bodies[b].name == profile.sensors[0].link) scene.sensor_body = static_cast<int>(b);
}

Simulation::Simulation(const Scenario& scenario) : impl_(std::make_unique<Impl>()) {
  impl_->scenario = scenario;
  impl_->Setup();
  impl_->strategy_name = std::string(scenario.strategy.name());
}

void Simulation::OverrideStrategy(std::unique_ptr<TickStrategy> strategy, std::string name) {
  if (!strategy) throw std::invalid_argument("Simulation::OverrideStrategy: no strategy");
  impl_->strategy = std::move(strategy);
  impl_->strategy_name = std::move(name);
  impl_->scene.strategy = impl_->strategy_name;
}

const std::string& Simulation::strategy_name() const { return impl_->strategy_name; }

Simulation::~Simulation() = default;

const run_folder::Scene& Simulation::scene() const { return impl_->scene; }
const Simulation::Facts& Simulation::facts() const { return impl_->facts; }
const World& Simulation::world() const { return impl_->world; }

SimulationResult Simulation::Run() {
  Impl& m = *impl_;
  const Scenario& s = m.scenario;
  TickLoopParts parts;
  parts.plant = m.plant.get();
  parts.sensors = &m.sensors;
  parts.trajectory = &*m.trajectory;
  parts.strategy = m.strategy.get();
  parts.ik = &*m.ik;
  parts.controller = &*m.controller;
  parts.controlled_link = m.controlled_link;
  parts.controlled_offset = m.profile.controlled_offset;
  parts.sensor_links = m.sensor_links;
  parts.obstacle = m.obstacle;
  parts.joint_names = m.facts.joint_names;
  parts.velocity_limits = m.model->velocity_limits();
  for (int j : m.description.MovableJoints())  // the order of joint_names
    parts.prismatic.push_back(m.description.joints[static_cast<std::size_t>(j)].type == JointType::kPrismatic);
  for (const run_folder::Body& b : m.scene.bodies) parts.pose_bodies.push_back(b.name);
  parts.pose_links = m.scene_links;
  parts.dt = s.physics.dt;
  parts.duration = s.duration;
  // Poses are for rendering: a metrics-only record has none (and takes no time for them).
  parts.pose_rate = s.record.level == RecordLevel::kMetrics ? 0.0 : s.record.pose_rate;
  parts.iso_region = std::string(ObstacleKindOf(s.obstacle.type).iso_region);
  // The ISO/TS 15066 pressure's contact: the smallest sensor dome (the sharpest indenter). The
  // forearm proxy recoils on its mount, so its contact is never clamped (MetricsOptions default).
  for (std::size_t i = 0; i < m.profile.sensors.size(); ++i)
    parts.contact_radius = i == 0 ? m.profile.sensors[i].radius
                                  : std::min(parts.contact_radius, m.profile.sensors[i].radius);
  // The gate every strategy detects with, and the shaper's switching width (the latch metrics).
  parts.detect_threshold = s.strategy.shaper().fth;
  parts.latch_delta = s.strategy.shaper().delta;
  return TickLoop(parts).Run();
}

}  // namespace refshape::sim
