// MujocoPlant: the World (world.h) on MuJoCo 2.2 (Debian's libmujoco-dev), beside Bullet's Plant
// (plant.h), behind the same PlantPort. No MuJoCo type appears here (pimpl).
//
// The model is generated in memory as MJCF text from the World (MujocoModelXml, no hand-written
// per-robot file): one body per description link, in the description's order and named after it
// (links are mapped by name: a body's frame is its link's URDF frame), its inertial as the
// description's (mass, COM pose and full inertia tensor); hinge / slide joints on the movable joints
// with their limits; fixed joints are welded child bodies (no dof, so the rigid hand costs no
// lumping decision of its own); <mimic> followers are joint equality constraints
// q_f = offset + multiplier q_l at MuJoCo's stiffest impedance (0.9999, time constant 2 h: at rest a
// finger gear is ~2e4 N m/rad; MuJoCo's default made it 0.03 N m/rad, 300 times softer than the
// servo driving it). mjData is sized from the world (contacts, rows and stack bounded by the pairs'
// collider types); a step needing more fails StateFinite instead of dropping a contact. Geometry: box, sphere and cylinder as the URDF's (a mesh collision
// is refused, naming the link). Robot geoms never collide with each other (Bullet's plant: no
// self-collision); every robot geom pairs with every obstacle geom.
//
// Dynamics: semi-implicit Euler at h = dt / physics.mujoco.substeps, Newton solver, no joint damping
// (URDF <dynamics> not applied, as on Bullet). Joint torques are held over the substeps; the finger
// servos (JointServo) are explicit per substep, tau = clamp(K (target - q) - D q', +-effort), as on
// Bullet.
//
// Contact (physics.mujoco.*): each robot/obstacle pair's SI material (contact.h: stiffness in series,
// damping in series, friction multiplied) is MuJoCo's soft constraint of constant impedance d
// (solimp d0 = d_width = d) with the direct reference solref = (-k (1 - d) A0, -c (1 - d) A0), A0 the
// pair's diagonal approximation (the two bodies' body_invweight0, translation). MuJoCo's row force is
// f = (a_ref - a0) / (A + R) with a_ref = -B r' - K d r, K = -solref0 / d^2, B = -solref1 / d and
// R = (1 - d) / d A0, so f = k r + c r' - (A f + a0) / R: the SI spring-damper to A / R (0.3 % at
// d = 0.001 on the wood set-up). The elliptic cone with impratio makes the friction rows impratio
// times stiffer: a fingertip that sticks stays stuck (a pyramidal cone loses the friction at
// d -> 0); their reference is dead-beat, a_ref = -v_t / h (stop the slip within the step; the
// solref's damping on them, B h = 2.2 here, made the stuck fingertip chatter). A dead-beat row of
// regularisation R_t = R / impratio leaves the slip v_t+ = -h R_t f_t each step, so the stick lags by
// steps of h: at impratio 1000 (R_t ~ A) that cost 3.2 % of the wood impact's peak at 1 ms, at 1e4
// 0.57 % (the discrete law: tests/sim/plant_conformance_test.cc MujocoSoftContactPeak).
// A pair the step cannot integrate as that explicit spring-damper, (h^2 k + 2 h c) A0 > 1 or a rigid
// side (the robot's default link material), is MuJoCo's near-rigid constraint instead: solref
// (2 h, 1), impedance 0.99 (a 12 g phalanx on a 1e9 N/m plate was w h ~ 40 as a spring: NaN). The forearm's tissue (soft_tissue.h) is the same law as on Bullet: per contact and substep
// the overlap MuJoCo reports is split between the tissue and the dome (SplitInSeries, the viscoelastic
// state per indenter), and that force is the normal row's target (a_ref = F R), so the normal force is
// the law's to A / R; its friction is MuJoCo's Coulomb cone (Bullet's plant uses a tangential
// spring capped at Coulomb's limit).
//
// Readings (ContactReading, PlantPort's contract): the force of the environment on the body, world
// frame, mean over the Step (MuJoCo's contact forces of every substep times h over dt); point, normal
// and penetration of the last substep. A lumped world (World::lump_rigid_links) reports a non-contact
// link's contact as its whole rigid group's, as Bullet's plant does. Poses (LinkPose, ObstaclePose)
// are of the state after the Step, the state q() and qd() report (mj_step2 leaves MuJoCo's poses at
// the last substep's start: the plant recomputes them).
//
// MuJoCo's messages: a MuJoCo warning (e.g. a diverged state, mjWARN_BADQACC) is one line on stderr,
// "refshape: MuJoCo warning: ...", and a MuJoCo error one line on stderr and a std::runtime_error;
// MuJoCo never writes its log file (MUJOCO_LOG.TXT) into the working folder.
//
// Phases: setup (constructor, Add*, SetLinkContactMaterial, SetState: the model is compiled at
// SetState) may throw; the tick calls do not throw and do not allocate (MuJoCo's mjData is allocated
// once). Deterministic: the same world and torques give bit-identical trajectories.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "refshape/sim/plant_config.h"
#include "refshape/sim/world.h"

namespace refshape::sim {

class MujocoPlant final : public EnginePlant {
 public:
  // The world's robot only; the factory then adds the materials, the obstacles and the state.
  // Throws std::invalid_argument for what MuJoCo cannot build (a mesh collision, a chained mimic).
  MujocoPlant(const World& world, const PhysicsConfig& physics);
  ~MujocoPlant() override;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  // EnginePlant (setup).
  void SetLinkContactMaterial(int link_index, const ContactMaterial& material) override;
  int AddBox(const BoxConfig& config) override;
  int AddForearm(const ForearmConfig& config) override;
  void SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) override;
  int num_dofs() const override;

  // PlantPort (per tick).
  const Eigen::VectorXd& q() const override;
  const Eigen::VectorXd& qd() const override;
  Eigen::Isometry3d LinkPose(int link_index) const override;
  const ContactReading& LinkContact(int link_index) const override;
  Eigen::Isometry3d ObstaclePose(int obstacle) const override;
  Eigen::Vector3d ObstacleVelocity(int obstacle) const override;
  const ContactReading& ObstacleContact(int obstacle) const override;
  bool SetJointTorques(const Eigen::VectorXd& tau) override;
  void Step() override;
  bool StateFinite() const override;

  double time() const;
  // MuJoCo's constraint-solver work since SetState, per MuJoCo step (substep): how many steps, how
  // many had a contact (mjData.ncon > 0), and the solver iterations (mjData.solver_iter) summed over
  // all steps and over the contact steps. Counted after each mj_step2; no allocation.
  struct SolverStats {
    long steps = 0, contact_steps = 0;
    long iterations = 0, contact_iterations = 0;
  };
  const SolverStats& solver_stats() const;
  // The MJCF text of the compiled model (after SetState).
  const std::string& model_xml() const;
  // The compiled model's mass [kg] and inertia about the COM in the link frame [kg m^2] of a
  // description link's body (for the checks against the description).
  double LinkMass(int link_index) const;
  Eigen::Matrix3d LinkInertia(int link_index) const;
  Eigen::Vector3d LinkCom(int link_index) const;  // COM in the link frame [m]
  int num_bodies() const;  // MuJoCo bodies, the world body included
  // The pair of a description link's geoms with an obstacle (after SetState): its rows' diagonal
  // approximation A0 [1/kg] (the two bodies' body_invweight0, translation: the mapping's scale and
  // R = (1 - d)/d A0), and whether the pair is MuJoCo's near-rigid constraint (too stiff for the
  // step, above). NaN and false for no such pair.
  double PairInvWeight(int link_index, int obstacle) const;
  bool PairIsRigid(int link_index, int obstacle) const;
  // MuJoCo's joint-space dynamics at (q, qd) in the plant's q entries (a scratch state; the
  // simulation's is untouched): the mass matrix (mj_fullM after mj_forward, armature included) and
  // the bias qfrc_bias = C(q, qd) qd + G(q), for the checks against the controller's model.
  void JointSpaceDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::MatrixXd* M,
                          Eigen::VectorXd* bias) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace refshape::sim
