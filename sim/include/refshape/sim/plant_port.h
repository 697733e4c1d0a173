// PlantPort: the narrow view of the world the tick loop (tick_loop.h) needs, and nothing more: what a
// real robot's interface gives (q, q', the sensor links' contact forces), what the recorder needs for
// the record and the rendering (the controlled link's and the obstacle's pose, the obstacle's
// contact), the torque command, one step, and a finite check. Both engines' plants implement it
// (Bullet's Plant, plant.h; MujocoPlant, mujoco_plant.h; built by the factory, plant_factory.h);
// tests drive the same tick loop against a small fake plant (tests/sim/tick_loop_test.cc).
//
// Indices are the plant's: `link_index` a RobotDescription link, `obstacle` an id returned when the
// obstacle was added. SI units, world frame W; a contact reading is the force of the environment ON
// the body, mean over the last Step (contact.h ContactReading: the contract in no engine's terms).
//
// Real-time contract (per tick, on every engine): no call throws or allocates; an out-of-range index
// gives an identity pose or an empty reading, never undefined behaviour. The seam costs a handful of
// virtual calls per tick, against ~50 us of CPU per tick of the wood scenario (measured when the loop
// moved behind this interface: no change in that scenario's run time beyond the shared host's noise).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "refshape/sim/contact.h"

namespace refshape::sim {

class PlantPort {
 public:
  virtual ~PlantPort() = default;

  // The joint state after the last step, RobotDescription::MovableJoints() order [rad | m, rad/s | m/s].
  virtual const Eigen::VectorXd& q() const = 0;
  virtual const Eigen::VectorXd& qd() const = 0;
  // X_WL of a description link (its URDF frame).
  virtual Eigen::Isometry3d LinkPose(int link_index) const = 0;
  // The contact a link felt during the last step (the true force on a sensor link).
  virtual const ContactReading& LinkContact(int link_index) const = 0;
  virtual Eigen::Isometry3d ObstaclePose(int obstacle) const = 0;
  virtual Eigen::Vector3d ObstacleVelocity(int obstacle) const = 0;  // of its origin [m/s], world
  // Its angular velocity [rad/s], world (a static or non-rotating obstacle: zero).
  virtual Eigen::Vector3d ObstacleAngularVelocity(int) const { return Eigen::Vector3d::Zero(); }
  virtual const ContactReading& ObstacleContact(int obstacle) const = 0;

  // The generalised forces for the next Step only [N m | N]; false (nothing applied) for a wrong size
  // or a non-finite value.
  virtual bool SetJointTorques(const Eigen::VectorXd& tau) = 0;
  // Advances the world by one control period.
  virtual void Step() = 0;
  // False once the state is NaN or infinite: the run has diverged.
  virtual bool StateFinite() const = 0;

 protected:
  PlantPort() = default;
  PlantPort(const PlantPort&) = default;
  PlantPort& operator=(const PlantPort&) = default;
  PlantPort(PlantPort&&) = default;
  PlantPort& operator=(PlantPort&&) = default;
};

}  // namespace refshape::sim
