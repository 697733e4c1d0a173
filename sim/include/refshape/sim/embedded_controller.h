// EmbeddedController: the robot's FIXED joint-level position controller (the "embedded low-level
// position controller" of the paper). Reaction strategies change its reference or its mode, never
// its gains or structure.
//
// Per control tick (period dt), with q, qd measured, q_ref, qd_ref, qdd_ref the reference, e = q_ref - q,
// e' = qd_ref - qd, and G(q), ID(q, qd, a) = H(q) a + c(q, qd) + G(q) from the controller's OWN model
// (RobotModel, never the plant's), one of two laws (ControllerConfig::type):
//
//   kPdGravity      (pd_gravity)       tau_c = Kp e + Kd e' + G(q) + tau_extra
//                   Kp [N m/rad], Kd [N m s/rad]; qdd_ref unused.
//   kComputedTorque (computed_torque)  tau_c = ID(q, qd, qdd_ref + Kp e + Kd e') + tau_extra
//                                            = H(q) (qdd_ref + Kp e + Kd e') + c(q, qd) + G(q) + tau_extra
//                   Kp [1/s^2], Kd [1/s]: with an exact model (and no contact, no clamp) every joint's
//                   error obeys e'' + Kd e' + Kp e = 0, decoupled.
//                   Torque-limited by direction: if a joint would exceed its limit, H acc is scaled by
//                   the largest s in [0, 1] that keeps all joints within their limits (the commanded
//                   joint acceleration keeps its direction; a per-joint clamp would turn it and steer
//                   the fingertip sideways). Two RNE results per tick (one shared pass on a chain).
//   kGravityCompensation mode (either law):  tau_c = G(q) + tau_extra   (the `float` / `reflex` strategies)
//   tau_i = clamp(tau_c_i, -tau_max_i, +tau_max_i)           (URDF effort limits, per joint)
//
// Kp, Kd are diagonal (per joint). tau_extra [N m] is an optional torque added on top (zero unless a
// torque-level strategy such as `reflex` sets it). qdd_ref [rad/s^2] is the caller's (the tick loop
// differences qd_ref, tick_loop.h); the overloads without it use qdd_ref = 0.
//
// Stability check (ValidateControllerConfig): the torque is held over one period, so each joint,
// seen alone, is the sampled loop
//   v+ = v + dt (-Kp e - Kd v) / m_i,  e+ = e + dt v+     (semi-implicit Euler),
// with m_i = H_ii at q_home for pd_gravity (diagonal joint-space inertia of the model) and m_i = 1 for
// computed_torque (the law divides the plant's inertia out), stable iff 0 < a < 2 and 0 < b < 4 - 2 a
// with a = dt Kd / m_i, b = dt^2 Kp / m_i. We require a <= max_damping_number (0.5 by default,
// docs/simulator.md) and b <= 4 - 2 a - margin with the same relative margin. This ignores coupling,
// model error and contact, so it is a necessary screen, not a proof (a model whose masses are s times
// the plant's scales the computed-torque loop's a and b by s).
//
// Real-time contract: Compute() allocates nothing and throws nothing. A non-finite input (q, qd,
// tau_extra, and q_ref, qd_ref, qdd_ref in kPosition mode; the reference is unused in
// kGravityCompensation) or a wrong vector size gives status kNonFiniteInput and tau = 0; the tick loop
// must stop the run with that reason (a real controller would brake). Construction validates and may
// throw.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "refshape/io/range.h"

#include "refshape/sim/robot_model.h"

namespace refshape::sim {

enum class ControlMode { kPosition, kGravityCompensation };
enum class ControllerStatus { kOk, kNonFiniteInput };
// The law (above), by its id; the scenario's names for them and how each makes its gains:
// controller_registry.h, whose descriptors name their law by this id.
enum class ControllerType { kPdGravity, kComputedTorque };

class EmbeddedController;

// One law as a function table: what it commands in position mode, and what its stability check
// needs (the inertia a joint's error loop sees). EmbeddedController::Law(type) gives the law of an
// id; the controller looks it up once, at construction, so a tick calls the law without deciding
// which one it is. Adding a law: its id above, its position command (a static member of
// EmbeddedController), its row in embedded_controller.cc's table, and the descriptor naming it.
struct ControllerLaw {
  ControllerType type;
  const char* name;  // as the scenario names it (controller.type)
  // The inertia m_i of joint i's error loop, from H_ii at q_home [kg m^2]: H_ii, or 1 for a law
  // that divides the inertia out.
  double (*loop_inertia)(double h_ii);
  // The stability message's account of m_i: "/H_ii" and " (H_ii = ... kg m^2 at q_home)", or "" and
  // " (computed_torque: the error loop has unit inertia)".
  bool unit_loop_inertia;
  // tau_c_ of one position-mode tick (the inputs already checked: sizes and finiteness).
  void (*position)(EmbeddedController& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                   const Eigen::Ref<const Eigen::VectorXd>& qd_ref, const Eigen::Ref<const Eigen::VectorXd>& qdd_ref,
                   const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept;
};

// The one default law, of the scenario's `controller.type` and of a ControllerConfig alike
// (docs/models.md: the evidence for computed torque on the LWR4+).
inline constexpr ControllerType kDefaultControllerType = ControllerType::kComputedTorque;

struct ControllerConfig {
  ControllerType type = kDefaultControllerType;
  // Per dof, finite, > 0. pd_gravity: [N m/rad] and [N m s/rad]; computed_torque: the error
  // dynamics' [1/s^2] and [1/s] (Kp = w^2, Kd = 2 zeta w for a natural frequency w [rad/s]).
  Eigen::VectorXd kp;
  Eigen::VectorXd kd;
  Eigen::VectorXd q_home;  // posture of the stability check [rad]; empty = all zeros
  double dt = 1e-3;        // control period [s], > 0
  double max_damping_number = 0.5;  // bound on dt Kd_i / m_i (see above) [-], in (0, 2)
};

// Empty when valid; otherwise one sentence naming the field (with its index and joint name), the
// value and what is allowed, e.g. "kd[3] (joint 'a4') = 900: dt*Kd/H_ii = 1.7 exceeds 0.5 ...".
std::string ValidateControllerConfig(const ControllerConfig& config, const RobotModel& model);

class EmbeddedController {
 public:
  // Throws std::invalid_argument if ValidateControllerConfig is not empty. Keeps a reference to
  // `model`, which must outlive the controller.
  EmbeddedController(const RobotModel& model, const ControllerConfig& config);

  // A mode switch (not a change of gains); effective from the next Compute().
  void SetMode(ControlMode mode) noexcept { mode_ = mode; }
  ControlMode mode() const noexcept { return mode_; }

  // One tick. All vectors have num_dofs() entries. Returns the status; the torque is in tau().
  ControllerStatus Compute(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                           const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                           const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept;
  // Same with tau_extra = 0.
  ControllerStatus Compute(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                           const Eigen::Ref<const Eigen::VectorXd>& qd_ref) noexcept;
  // With the reference acceleration qdd_ref [rad/s^2] (used by computed_torque only).
  ControllerStatus Compute(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                           const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                           const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                           const Eigen::Ref<const Eigen::VectorXd>& qdd_ref,
                           const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept;

  const Eigen::VectorXd& tau() const noexcept { return tau_; }            // commanded [N m]
  const Eigen::VectorXd& tau_unclamped() const noexcept { return tau_c_; }  // before the clamp (after computed_torque's scaling)
  // G(q) of the last tick whose law used it alone (pd_gravity, and gravity compensation in either
  // law); computed_torque in position mode evaluates c + G together (bias()) and leaves it as it was.
  const Eigen::VectorXd& gravity() const noexcept { return g_; }
  // computed_torque: c(q, qd) + G(q) of this tick [N m]. Evaluated here (one RNE pass) unless the
  // tick was torque-limited: the scaling needs it, an unlimited command does not.
  const Eigen::VectorXd& bias() const noexcept;
  int num_saturated() const noexcept { return num_saturated_; }           // joints at the limit
  // computed_torque: the factor s in [0, 1] on H(q) acc of this tick (1 = not torque-limited).
  double acceleration_scale() const noexcept { return acc_scale_; }
  ControllerStatus status() const noexcept { return status_; }
  const ControllerConfig& config() const noexcept { return config_; }
  const Eigen::VectorXd& effort_limits() const noexcept { return tau_max_; }
  int num_dofs() const noexcept { return static_cast<int>(tau_.size()); }

  // Every law, in ControllerType order; the law of an id (nullptr / std::invalid_argument for an id
  // without one).
  static std::span<const ControllerLaw> Laws() noexcept;
  static const ControllerLaw* FindLaw(ControllerType type) noexcept;
  static const ControllerLaw& Law(ControllerType type);
  const ControllerLaw& law() const noexcept { return *law_; }

 private:
  static void PdGravityPosition(EmbeddedController& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                                const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                                const Eigen::Ref<const Eigen::VectorXd>& qdd_ref,
                                const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept;
  static void ComputedTorquePosition(EmbeddedController& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                                     const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                                     const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                                     const Eigen::Ref<const Eigen::VectorXd>& qdd_ref,
                                     const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept;

  const RobotModel& model_;
  ControllerConfig config_;
  const ControllerLaw* law_;
  Eigen::VectorXd tau_max_;
  ControlMode mode_ = ControlMode::kPosition;
  ControllerStatus status_ = ControllerStatus::kOk;
  Eigen::VectorXd zeros_, g_, acc_, tau_c_, tau_;  // acc_: computed_torque's commanded qdd [rad/s^2]
  Eigen::VectorXd q_last_, qd_last_;  // computed_torque's state of this tick, for bias()
  mutable Eigen::VectorXd bias_;
  mutable bool bias_known_ = true;
  double acc_scale_ = 1.0;
  int num_saturated_ = 0;
};

}  // namespace refshape::sim
