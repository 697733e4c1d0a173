// RobotModel: the embedded controller's OWN model of the robot (kinematics, gravity, joint-space
// inertia), built from a RobotDescription with Orocos KDL tree solvers; on a chain (the arm with its
// rigid hand lumped) the per-tick FK, Jacobian and Newton-Euler are the model's own fixed-size passes,
// tested equal to KDL's tree solvers to 1e-12 relative (tests/sim/robot_model_test.cc). It never reads the physics
// engine: the plant and this model agree only because both are built from the same description, and
// a scenario can make them disagree on purpose (ModelMismatch below).
//
// Frames and coordinates (SI units):
//   W  world frame; gravity g_W (default (0, 0, -9.81) m/s^2).
//   B  the description's root link frame, placed in W at X_WB (the robot's base pose).
//   L  a link frame (coincides with its parent joint's frame, see robot_description.h).
//   q  the generalised coordinates: one per movable (non-fixed) joint, in the order of
//      RobotDescription::MovableJoints() [rad or m]. Fixed joints are rigid (KDL Joint::None)
//      segments, so fixed branches (e.g. frozen fingers) still contribute mass to gravity/inertia.
//      Freeze the finger joints (urdf_loader.h FreezeJoints) before building the arm's model.
//   For a revolute joint with joint-frame axis a, the child link pose is X_PL(q) = X_PJ * Rot(a, q);
//   for a prismatic one X_PL(q) = X_PJ * Trans(a q).
//
// What is computed:
//   LinkPose        X_WL(q) = X_WB * X_BL(q)                                  (forward kinematics)
//   PointPosition   p_WP(q) = X_WL(q) * p_LP
//   PointJacobian   J_WP(q) = d p_WP / d q  (3 x n), translational Jacobian of a point fixed in L:
//                   J_WP = R_WB (Jv_BL - [R_BL p_LP]x Jw_BL), from KDL's Jacobian of the link origin
//   Gravity         G(q) = dU/dq with U(q) = -sum_i m_i g_W . p_WCi(q) the potential energy, i.e. the
//                   generalised torque that holds the robot still: tau = G(q) gives qdd = 0 at qd = 0.
//                   Computed by recursive Newton-Euler (TreeIdSolver_RNE) with qd = qdd = 0.
//   MassMatrix      H(q), tau = H(q) qdd + c(q, qd) + G(q); column j = RNE(q, qd = 0, qdd = e_j) with
//                   zero gravity (KDL 1.5 has no tree inertia solver). O(n) RNE calls: setup use.
//
// The root link is welded to the world at X_WB, so its own inertial never enters G or H.
//
// Real-time contract: LinkPose, PointPosition (fixed-size results) and the output-argument calls
// below allocate nothing and throw nothing (measured in tests/sim/model_alloc_test.cc, which counts
// every malloc: KDL's tree solvers look segments up in std::map by name, and the model names its
// segments "L<index>" so that KDL's by-value std::string argument stays in the small-string buffer). They keep scratch space inside the model, so one RobotModel must
// not be used from two threads at once (each run owns its own). The value-returning convenience
// overloads (VectorXd / 3 x n results) allocate their result. Preconditions (q.size() ==
// num_dofs(), 0 <= link_index < num_links()) are checked with assert only in per-tick calls.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "refshape/sim/robot_description.h"

namespace refshape::sim {

// A point mass (plus optional rotational inertia) rigidly attached to a link: a payload the real
// robot carries but the model may or may not know about.
struct PayloadMass {
  std::string link;                                // link name in the description
  double mass = 0.0;                               // [kg], >= 0
  Eigen::Vector3d p_LC = Eigen::Vector3d::Zero();  // its centre of mass in the link frame [m]
  Eigen::Matrix3d I_C = Eigen::Matrix3d::Zero();   // about its COM, link-frame axes [kg m^2]
};

// Model mismatch knobs (defaults: the model equals the description).
struct ModelMismatch {
  double mass_scale = 1.0;             // every link's mass and rotational inertia times this [-], > 0
  std::vector<PayloadMass> payloads;   // extra masses the model includes
};

struct RobotModelOptions {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // base (root link) pose in W
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -9.81);  // [m/s^2]
  ModelMismatch mismatch;
};

class RobotModel {
 public:
  // Builds the KDL tree. Throws std::invalid_argument (one sentence naming the link/joint/field and
  // the value) if the description is malformed (ordering of robot_description.h violated, zero
  // axis, negative mass, non-finite number), if a movable joint is a mimic joint (freeze it first:
  // KDL has no coupled joints), or if the options are invalid (non-finite, mass_scale <= 0,
  // unknown payload link, negative payload mass).
  explicit RobotModel(const RobotDescription& description,
                      const RobotModelOptions& options = RobotModelOptions{});
  ~RobotModel();
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  int num_dofs() const;
  int num_links() const;
  const RobotDescription& description() const;  // the (possibly frozen) description it was built from
  const RobotModelOptions& options() const;
  // Description joint index of generalised coordinate i (RobotDescription::MovableJoints()[i]).
  int dof_joint(int i) const;
  const std::string& dof_name(int i) const;
  // Per-dof limits from the description. Continuous joints: -inf / +inf. A limit given as 0 in the
  // URDF ("none") is reported as +inf for velocity and effort.
  const Eigen::VectorXd& lower_limits() const;     // [rad or m]
  const Eigen::VectorXd& upper_limits() const;     // [rad or m]
  const Eigen::VectorXd& velocity_limits() const;  // [rad/s or m/s], > 0
  const Eigen::VectorXd& effort_limits() const;    // [N m or N], > 0

  // Setup-time changes (they rebuild the gravity solver; may allocate).
  void SetBasePose(const Eigen::Isometry3d& X_WB);
  void SetGravity(const Eigen::Vector3d& gravity_W);

  // --- per-tick calls (no allocation, no exceptions) ---
  Eigen::Isometry3d LinkPose(const Eigen::Ref<const Eigen::VectorXd>& q, int link_index) const;
  Eigen::Vector3d PointPosition(const Eigen::Ref<const Eigen::VectorXd>& q, int link_index,
                                const Eigen::Vector3d& p_LP) const;
  // J (3 x num_dofs) is resized by the caller beforehand.
  void PointJacobian(const Eigen::Ref<const Eigen::VectorXd>& q, int link_index,
                     const Eigen::Vector3d& p_LP,
                     Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_WP) const;
  // Position and Jacobian together (one FK pass fewer than the two calls).
  void PointPositionAndJacobian(const Eigen::Ref<const Eigen::VectorXd>& q, int link_index,
                                const Eigen::Vector3d& p_LP, Eigen::Vector3d* p_WP,
                                Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_WP) const;
  // tau_g (num_dofs) is sized by the caller.
  void Gravity(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> tau_g) const;
  // H (num_dofs x num_dofs) is sized by the caller. n RNE passes.
  void MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> H) const;
  // tau = H(q) qdd + c(q, qd) + G(q), the full inverse dynamics (one RNE pass, no external wrench).
  void InverseDynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd,
                       const Eigen::Ref<const Eigen::VectorXd>& qdd,
                       Eigen::Ref<Eigen::VectorXd> tau) const;
  // tau = InverseDynamics(q, qd, qdd) and bias = InverseDynamics(q, qd, 0) = c(q, qd) + G(q), equal
  // bit for bit to the two calls; on a chain (the lumped arm) in one pass that shares everything
  // that does not depend on qdd (computed_torque's two RNE passes per tick).
  void InverseDynamicsAndBias(const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::Ref<const Eigen::VectorXd>& qdd,
                              Eigen::Ref<Eigen::VectorXd> tau, Eigen::Ref<Eigen::VectorXd> bias) const;

  // --- convenience overloads (allocate their result) ---
  Eigen::Matrix<double, 3, Eigen::Dynamic> PointJacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                                         int link_index,
                                                         const Eigen::Vector3d& p_LP) const;
  Eigen::VectorXd Gravity(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  Eigen::MatrixXd MassMatrix(const Eigen::Ref<const Eigen::VectorXd>& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace refshape::sim
