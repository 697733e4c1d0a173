// The conformance suite's set-up (plant_conformance_test.cc, cross_engine_test.cc): a scenario on a
// named engine, and the world of a scenario built on that engine with a chosen start state, beside
// the controller's own model of the robot (the reference the checks compute their laws from).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "refshape/sim/contact.h"
#include "refshape/sim/plant_config.h"
#include "refshape/sim/plant_port.h"
#include "refshape/sim/robot_description.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/scenario.h"

namespace refshape::sim::conformance {

// Every engine `physics.engine` names, the default first.
std::vector<std::string> Engines();
// Whether this build has that engine's plant.
bool EngineAvailable(const std::string& engine);
// The scenario `file` with `extra` overrides, run on `engine`.
Scenario LoadOnEngine(const std::filesystem::path& file, const std::string& engine,
                      std::vector<Override> extra = {});

// Why `engine` is known to fail `check` today (the measured defect), or null.
const char* KnownDefect(const std::string& engine, const std::string& check);

struct EngineRig {
  RobotProfile profile;
  RobotDescription description;  // the profile's URDF, the hand frozen
  std::unique_ptr<PlantPort> plant;
  std::unique_ptr<RobotModel> model;  // the controller's model: the rigid hand lumped, gravity as the scenario's
  int sensor_link = -1;               // the first sensor (ff) in the plant's link indices
  int model_sensor_link = -1;         // ... and in the model's
  double sensor_radius = 0.0;         // [m]
  int obstacle = -1;                  // -1: none
};

// The scenario's world (robot, sensor domes, obstacle, gravity, step) on `engine`, starting at (q0, qd0)
// in the arm's joints. The hand is rigid (the scenario's hand.fingers is not applied).
EngineRig MakeRig(const std::string& engine, const Scenario& scenario, const Eigen::VectorXd& q0,
                  const Eigen::VectorXd& qd0);

// On the MuJoCo plant (else NaN / false): the pair of a link with an obstacle, its rows' diagonal
// approximation A0 [1/kg] (MujocoPlant::PairInvWeight) and whether it is MuJoCo's near-rigid
// constraint (MujocoPlant::PairIsRigid).
double MujocoPairInvWeight(const EngineRig& rig, int link, int obstacle);
bool MujocoPairIsRigid(const EngineRig& rig, int link, int obstacle);

// A world given piece by piece (a robot description of its own, static boxes), for the checks that
// need something no scenario describes.
struct BareBox {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  ContactMaterial material{};
};
struct BareWorld {
  RobotDescription description;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  PhysicsConfig physics{};
  std::vector<std::pair<int, ContactMaterial>> link_materials;  // description link, material
  std::vector<BareBox> boxes;
};
// Its plant on `engine`, at rest at q = 0 (`plant` only; the rest of the rig stays empty).
EngineRig MakeBareRig(const std::string& engine, const BareWorld& world);

}  // namespace refshape::sim::conformance
