// RunRecord: everything a run recorded, tick by tick (in memory; written by run_writer.h).
// Sized for the whole run at set-up, so recording allocates (and page-faults) nothing in the tick loop.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

namespace refshape::run_folder {

struct TickSample {
  double t = 0.0;                               // [s]
  Eigen::Vector3d sn = Eigen::Vector3d::Zero();  // nominal reference [m]
  Eigen::Vector3d sd = Eigen::Vector3d::Zero();  // reference sent to the controller (shaped) [m]
  Eigen::Vector3d s = Eigen::Vector3d::Zero();   // actual controlled point, from the plant [m]
  Eigen::Vector3d f_meas = Eigen::Vector3d::Zero();  // measured force, sum of the sensors [N]
  Eigen::Vector3d f_true = Eigen::Vector3d::Zero();  // true force on the sensor links [N]
  Eigen::Vector3d f_obstacle = Eigen::Vector3d::Zero();  // true force of the obstacle on the robot [N]
  Eigen::Vector3d contact_normal = Eigen::Vector3d::Zero();  // into the robot, 0 without contact
  double penetration = 0.0;   // deepest robot-obstacle penetration [m]
  // That overlap split between the bodies (ContactReading): the forearm's tissue indentation and
  // the sensor dome's compression [m] (metrics only; not in timeseries.csv).
  double tissue_depth = 0.0;
  double dome_compression = 0.0;
  bool contact = false;       // any robot-obstacle contact
  bool detected = false;      // the strategy has detected a contact (latched)
  // The obstacle body's origin and linear velocity [m], [m/s], world frame; NaN without an obstacle.
  Eigen::Vector3d obstacle_position = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d obstacle_velocity = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // Its orientation as a rotation vector (R = exp([r]x), angle <= pi) [rad] and its angular velocity
  // [rad/s], world frame; NaN without an obstacle.
  Eigen::Vector3d obstacle_rotation = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d obstacle_angular_velocity = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // The shaper's law state after this tick's step (shaper/reference_shaper.h, eqs. 3-5): the latch
  // variable z [-], the switch If(z) [-] and the compliant reference x [m], per world axis; NaN for a
  // strategy without them (every strategy but `shaper`).
  Eigen::Vector3d shaper_z = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d shaper_if = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d shaper_x = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct RunRecord {
  std::vector<std::string> joint_names;  // the controller's joints (columns of q, q_ref, tau)
  std::vector<TickSample> ticks;
  std::vector<double> q, q_ref, tau;     // ticks.size() x joint_names.size(), row-major
  double dt = 1e-3;
  void Resize(std::size_t n_ticks) {
    ticks.resize(n_ticks);
    q.resize(n_ticks * joint_names.size());
    q_ref.resize(n_ticks * joint_names.size());
    tau.resize(n_ticks * joint_names.size());
  }
};

// Poses of every rendered body at a fixed rate, for `refshape render` (render/README.md format).
struct PoseRecord {
  std::vector<std::string> bodies;
  std::vector<double> data;  // per frame: t, then 7 doubles (p, quat wxyz) per body
  std::size_t frames() const { return bodies.empty() ? 0 : data.size() / (1 + 7 * bodies.size()); }
};

}  // namespace refshape::run_folder
