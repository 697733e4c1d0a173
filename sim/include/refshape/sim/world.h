// World: what a plant simulates, in engine-neutral terms (no engine's settings or types). The
// simulation (simulation.cc) builds it from the scenario and the robot profile; a benchmark or a test
// builds one in code. An engine turns it into a plant through the factory (plant_factory.h):
//   - the robot: its description (the URDF as loaded, the compliant fingers movable), its base pose,
//     and whether its rigid parts are lumped (decided here, once, for every engine: plant_config.h
//     PhysicsConfig::lump_rigid_links; an engine that keeps welded bodies apart at no cost may ignore
//     it, its poses and readings are per description link either way);
//   - contact materials in SI units (contact.h): every robot link's, and the sensor links' own;
//   - the finger servos (plant_config.h JointServo): joints the plant holds under its own loop;
//   - the obstacles with their motion (obstacle_kind.h: one descriptor per kind);
//   - the start state.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "refshape/sim/contact.h"
#include "refshape/sim/plant_config.h"
#include "refshape/sim/plant_port.h"
#include "refshape/sim/robot_description.h"

namespace refshape::sim {

struct LinkMaterial {
  std::string link;           // a link of World::robot
  ContactMaterial material;   // its own (a sensor dome's)
};

struct World {
  RobotDescription robot;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // the root link's frame in the world
  bool lump_rigid_links = false;
  // Links whose contact stays their own when lumped (the sensor links), and their materials.
  std::vector<std::string> contact_links;
  std::vector<LinkMaterial> link_materials;
  ContactMaterial link_material{};  // every other robot link: rigid, friction 1
  std::vector<JointServo> joint_servos;
  // The obstacles, in order; each kind that builds a body gets the next obstacle id (0, 1, ...).
  std::vector<ObstacleConfig> obstacles;
  // The start state (PlantPort::q order); empty: zero.
  Eigen::VectorXd q0, qd0;
};

// The setup side of a plant, which every engine's plant implements beside the tick loop's PlantPort:
// the calls the factory makes to build a World (they may allocate and throw std::invalid_argument,
// io::InputError).
class EnginePlant : public PlantPort {
 public:
  // The link's own compliant-contact material (a sensor dome's).
  virtual void SetLinkContactMaterial(int link_index, const ContactMaterial& material) = 0;
  // Obstacles; each returns the next obstacle id.
  virtual int AddBox(const BoxConfig& config) = 0;
  virtual int AddForearm(const ForearmConfig& config) = 0;
  // q [rad | m], q' (PlantPort::q order); every pose updated, readings cleared.
  virtual void SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) = 0;
  virtual int num_dofs() const = 0;
};

}  // namespace refshape::sim
