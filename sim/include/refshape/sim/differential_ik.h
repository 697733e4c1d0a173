// DifferentialIk: Cartesian position reference of the controlled point P -> joint reference q_ref,
// one step per control tick, on the controller's own RobotModel.
//
// Continuous law (closed-loop inverse kinematics, position only, SI units):
//   qd = J^+ (pd_des + K_ik (p_des - p(q_ref))) + (I - J^+ J) K_null (q_home - q_ref)
//   J = d p_WP / d q at q_ref (3 x n) [m/rad],  J^+ = J^T (J J^T + lambda^2 I_3)^-1  (damped LS)
//   K_ik [1/s] closes the loop on the reference's own position error; K_null [1/s] pulls the
//   redundant posture toward q_home without disturbing P (to first order, exactly when lambda = 0).
//
// Discrete step k (dt = period, explicit Euler from t_{k-1}, where q_ref_{k-1} is, to t_k):
//   e_{k-1} = p_des_{k-1} - p(q_ref_{k-1})                       [m], p_des_{k-1} stored from the
//                                                                 previous step (or from Reset)
//   dp_k    = ff_k + K_ik dt e_{k-1}                             [m]
//             ff_k = p_des_k - p_des_{k-1}   (Step(p_des): the path increment, exact for any path,
//                                             needs no velocity: the shaper gives only sd)
//             ff_k = dt pd_des_k            (Step(p_des, pd_des): velocity feedforward)
//   dq_k    = J^+ dp_k + dt K_null (z - J^+ J z),  z = q_home - q_ref_{k-1}     [rad]
//   dq_k   *= min(1, min_i dt v_max_i / |dq_k,i|)   (uniform scaling keeps the Cartesian direction)
//   q_ref_k = clamp(q_ref_{k-1} + dq_k, q_lower, q_upper)
// With K_ik dt = 1 (the default) the step is a Gauss-Newton step onto p_des_k: the residual is
// second order in |dq| (about 1e-8 m per tick at 0.1 m/s), and it never accumulates. 0 < K_ik dt <= 1.
// It integrates the REFERENCE, never the measured q: the position controller's tracking error stays
// the controller's own, as behind a real robot's position interface.
//
// Damping (adaptive, Nakamura & Hanafusa / Chiaverini): sigma_min = smallest singular value of J,
//   lambda^2 = 0                                          if sigma_min >= epsilon
//   lambda^2 = lambda_max^2 (1 - (sigma_min / epsilon)^2)  otherwise
// so the solution is the exact pseudo-inverse away from singularities and bounded near them
// (|J^+| <= 1 / (2 lambda)); epsilon, lambda_max in m (units of J's singular values at 1 rad).
//
// Real-time contract: Step() allocates nothing and throws nothing; a non-finite p_des/pd_des leaves
// q_ref unchanged and returns kNonFiniteInput. Construction validates (std::invalid_argument).
// Keeps a reference to the model, which must outlive it.
#pragma once

#include <Eigen/Core>
#include <string>

#include "refshape/sim/robot_model.h"

namespace refshape::sim {

struct DifferentialIkConfig {
  int link_index = -1;                             // link carrying the controlled point
  Eigen::Vector3d p_LP = Eigen::Vector3d::Zero();  // controlled point in that link's frame [m]
  Eigen::VectorXd q_home;                          // null-space target [rad]; empty = zeros
  double dt = 1e-3;                 // [s], > 0
  double k_ik = 1000.0;             // [1/s], 0 < k_ik dt <= 1
  double k_null = 1.0;              // [1/s], 0 <= k_null dt <= 1
  double epsilon = 0.02;            // singular value below which damping starts [m], > 0
  double lambda_max = 0.02;         // maximum damping [m], > 0
  double velocity_scale = 1.0;      // fraction of the URDF velocity limits used, in (0, 1]
};

// Empty when valid; otherwise one sentence naming the field, the value and what is allowed.
std::string ValidateDifferentialIkConfig(const DifferentialIkConfig& config, const RobotModel& model);

enum class IkStatus { kOk, kNonFiniteInput };

class DifferentialIk {
 public:
  DifferentialIk(const RobotModel& model, const DifferentialIkConfig& config);

  // Sets q_ref (clamped to the joint limits) and takes p(q_ref) as the previous desired position.
  // Setup or planner hand-over; allocates nothing once constructed (sizes must match).
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& q_ref);
  // As above, but with an explicit previous desired position p_des_{k-1} [m].
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& q_ref, const Eigen::Vector3d& p_des_prev);

  // One tick: desired position of P at this tick (path-increment feedforward) ...
  IkStatus Step(const Eigen::Vector3d& p_des) noexcept;
  // ... or with its desired velocity (velocity feedforward) [m, m/s].
  IkStatus Step(const Eigen::Vector3d& p_des, const Eigen::Vector3d& pd_des) noexcept;

  const Eigen::VectorXd& q_ref() const noexcept { return q_ref_; }  // [rad]
  // Joint-reference velocity of the last step, dq_k / dt after limiting [rad/s].
  const Eigen::VectorXd& qd_ref() const noexcept { return qd_ref_; }
  // p(q_ref) and e = p_des - p(q_ref) at the START of the last step (q_ref_{k-1}) [m].
  const Eigen::Vector3d& p_ref_prev() const noexcept { return p_ref_prev_; }
  const Eigen::Vector3d& error_prev() const noexcept { return error_prev_; }
  // Of J at q_ref_{k-1} [m]. Evaluated here, not per step, when the step did not need it (sigma_min
  // >= epsilon: no damping, decided by a positive-definiteness test of J J^T - epsilon^2 I).
  double sigma_min() const noexcept;
  double lambda() const noexcept { return lambda_; }        // damping used [m]
  bool velocity_limited() const noexcept { return velocity_limited_; }
  bool position_limited() const noexcept { return position_limited_; }
  const DifferentialIkConfig& config() const noexcept { return config_; }

 private:
  IkStatus StepWithFeedforward(const Eigen::Vector3d& p_des, const Eigen::Vector3d& ff) noexcept;

  const RobotModel& model_;
  DifferentialIkConfig config_;
  Eigen::VectorXd q_home_, lower_, upper_, dq_max_;
  Eigen::VectorXd q_ref_, qd_ref_, dq_, z_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_;
  Eigen::Matrix3d JJt_ = Eigen::Matrix3d::Zero();  // J J^T of the last step [m^2]
  Eigen::Vector3d p_des_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_ref_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d error_prev_ = Eigen::Vector3d::Zero();
  mutable double sigma_min_ = 0.0;
  mutable bool sigma_min_known_ = true;  // false: sigma_min() evaluates it from JJt_
  double lambda_ = 0.0;
  bool velocity_limited_ = false, position_limited_ = false;
};

}  // namespace refshape::sim
