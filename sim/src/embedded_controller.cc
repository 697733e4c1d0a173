#include "refshape/sim/embedded_controller.h"

#include "refshape/io/number_text.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>

namespace refshape::sim {
namespace {

std::string Field(const char* name, int i, const RobotModel& model) {
  return std::string(name) + "[" + std::to_string(i) + "] (joint '" + model.dof_name(i) + "')";
}

std::string UnknownLawText(ControllerType type) {
  std::string allowed;
  for (const ControllerLaw& law : EmbeddedController::Laws()) allowed += (allowed.empty() ? "" : ", ") + std::string(law.name);
  return "type = " + std::to_string(static_cast<int>(type)) + " names no law; allowed: " + allowed;
}

}  // namespace

std::string ValidateControllerConfig(const ControllerConfig& c, const RobotModel& model) {
  const int n = model.num_dofs();
  if (!std::isfinite(c.dt) || c.dt <= 0.0) {
    return "dt = " + io::ShortNumberText(c.dt) + " is out of range: must be a finite number > 0 (s)";
  }
  if (!std::isfinite(c.max_damping_number) || c.max_damping_number <= 0.0 ||
      c.max_damping_number >= 2.0) {
    return "max_damping_number = " + io::ShortNumberText(c.max_damping_number) +
           " is out of range: must be in (0, 2)";
  }
  if (c.kp.size() != n) {
    return "kp has " + std::to_string(c.kp.size()) + " entries; the model has " +
           std::to_string(n) + " joints";
  }
  if (c.kd.size() != n) {
    return "kd has " + std::to_string(c.kd.size()) + " entries; the model has " +
           std::to_string(n) + " joints";
  }
  if (c.q_home.size() != 0 && c.q_home.size() != n) {
    return "q_home has " + std::to_string(c.q_home.size()) + " entries; the model has " +
           std::to_string(n) + " joints (or leave it empty for zeros)";
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(c.kp(i)) || c.kp(i) <= 0.0) {
      return Field("kp", i, model) + " = " + io::ShortNumberText(c.kp(i)) +
             " is out of range: must be a finite number > 0 (N m/rad)";
    }
    if (!std::isfinite(c.kd(i)) || c.kd(i) <= 0.0) {
      return Field("kd", i, model) + " = " + io::ShortNumberText(c.kd(i)) +
             " is out of range: must be a finite number > 0 (N m s/rad)";
    }
  }
  const Eigen::VectorXd q_home = c.q_home.size() == n ? c.q_home : Eigen::VectorXd::Zero(n);
  if (!q_home.allFinite()) return "q_home is not finite";
  const ControllerLaw* found = EmbeddedController::FindLaw(c.type);
  if (!found) return UnknownLawText(c.type);
  const ControllerLaw& law = *found;
  const Eigen::MatrixXd H = model.MassMatrix(q_home);
  const double margin = 1.0 - c.max_damping_number / 2.0;  // relative, same as a's margin to 2
  for (int i = 0; i < n; ++i) {
    const double h = H(i, i);
    if (!(h > 0.0)) {
      return "joint '" + model.dof_name(i) + "' has joint-space inertia H_ii = " + io::ShortNumberText(h) +
             " at q_home: the model has no mass beyond it, so no gain is stable";
    }
    // A law that divides the inertia out (computed_torque): each joint's error loop has unit inertia.
    const double m = law.loop_inertia(h);
    const std::string per = law.unit_loop_inertia ? "" : "/H_ii";
    const std::string where = law.unit_loop_inertia
                                  ? " (" + std::string(law.name) + ": the error loop has unit inertia)"
                                  : " (H_ii = " + io::ShortNumberText(h) + " kg m^2 at q_home)";
    const double a = c.dt * c.kd(i) / m;
    const double b = c.dt * c.dt * c.kp(i) / m;
    if (a > c.max_damping_number) {
      return Field("kd", i, model) + " = " + io::ShortNumberText(c.kd(i)) + ": dt*Kd" + per + " = " +
             io::ShortNumberText(a) + " exceeds max_damping_number " + io::ShortNumberText(c.max_damping_number) +
             where + "; allowed: kd <= " + io::ShortNumberText(c.max_damping_number * m / c.dt);
    }
    const double b_max = (4.0 - 2.0 * a) * margin;
    if (b > b_max) {
      return Field("kp", i, model) + " = " + io::ShortNumberText(c.kp(i)) + ": dt^2*Kp" + per + " = " +
             io::ShortNumberText(b) + " exceeds " + io::ShortNumberText(b_max) + where + "; allowed: kp <= " +
             io::ShortNumberText(b_max * m / (c.dt * c.dt));
    }
  }
  return {};
}

namespace {
double JointLoopInertia(double h_ii) { return h_ii; }
double UnitLoopInertia(double) { return 1.0; }
}  // namespace

// The laws, one row each, in ControllerType order.
std::span<const ControllerLaw> EmbeddedController::Laws() noexcept {
  static const ControllerLaw kLaws[] = {
      {ControllerType::kPdGravity, "pd_gravity", &JointLoopInertia, false, &EmbeddedController::PdGravityPosition},
      {ControllerType::kComputedTorque, "computed_torque", &UnitLoopInertia, true,
       &EmbeddedController::ComputedTorquePosition},
  };
  return kLaws;
}

const ControllerLaw* EmbeddedController::FindLaw(ControllerType type) noexcept {
  const auto i = static_cast<std::size_t>(type);
  return i < Laws().size() && Laws()[i].type == type ? &Laws()[i] : nullptr;
}

const ControllerLaw& EmbeddedController::Law(ControllerType type) {
  if (const ControllerLaw* law = FindLaw(type)) return *law;
  throw std::invalid_argument("EmbeddedController: " + UnknownLawText(type));
}

EmbeddedController::EmbeddedController(const RobotModel& model, const ControllerConfig& config)
    : model_(model), config_(config), law_(&Law(config.type)) {
  const std::string error = ValidateControllerConfig(config, model);
  if (!error.empty()) throw std::invalid_argument("EmbeddedController: " + error);
  const int n = model.num_dofs();
  tau_max_ = model.effort_limits();
  zeros_ = Eigen::VectorXd::Zero(n);
  g_ = Eigen::VectorXd::Zero(n);
  acc_ = Eigen::VectorXd::Zero(n);
  bias_ = Eigen::VectorXd::Zero(n);
  q_last_ = Eigen::VectorXd::Zero(n);
  qd_last_ = Eigen::VectorXd::Zero(n);
  tau_c_ = Eigen::VectorXd::Zero(n);
  tau_ = Eigen::VectorXd::Zero(n);
}

ControllerStatus EmbeddedController::Compute(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd,
                                             const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd_ref) noexcept {
  return Compute(q, qd, q_ref, qd_ref, zeros_, zeros_);
}

ControllerStatus EmbeddedController::Compute(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd,
                                             const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                                             const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept {
  return Compute(q, qd, q_ref, qd_ref, zeros_, tau_extra);
}

ControllerStatus EmbeddedController::Compute(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd,
                                             const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                                             const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                                             const Eigen::Ref<const Eigen::VectorXd>& qdd_ref,
                                             const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept {
  const int n = num_dofs();
  if (q.size() != n || qd.size() != n || q_ref.size() != n || qd_ref.size() != n ||
      qdd_ref.size() != n || tau_extra.size() != n || !q.allFinite() || !qd.allFinite() ||
      !tau_extra.allFinite() ||
      (mode_ == ControlMode::kPosition &&
       (!q_ref.allFinite() || !qd_ref.allFinite() || !qdd_ref.allFinite()))) {
    tau_.setZero();
    tau_c_.setZero();
    num_saturated_ = 0;
    return status_ = ControllerStatus::kNonFiniteInput;
  }
  acc_scale_ = 1.0;
  if (mode_ == ControlMode::kPosition) {
    law_->position(*this, q, qd, q_ref, qd_ref, qdd_ref, tau_extra);
  } else {
    model_.Gravity(q, g_);
    tau_c_ = g_ + tau_extra;
  }
  num_saturated_ = 0;
  for (int i = 0; i < n; ++i) {
    const double limit = tau_max_(i);
    double t = tau_c_(i);
    if (t > limit) {
      t = limit;
      ++num_saturated_;
    } else if (t < -limit) {
      t = -limit;
      ++num_saturated_;
    }
    tau_(i) = t;
  }
  return status_ = ControllerStatus::kOk;
}

// pd_gravity: tau_c = Kp e + Kd e' + G(q) + tau_extra.
void EmbeddedController::PdGravityPosition(EmbeddedController& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                                           const Eigen::Ref<const Eigen::VectorXd>& qd,
                                           const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                                           const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                                           const Eigen::Ref<const Eigen::VectorXd>&,
                                           const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept {
  c.model_.Gravity(q, c.g_);
  c.tau_c_ = c.config_.kp.cwiseProduct(q_ref - q) + c.config_.kd.cwiseProduct(qd_ref - qd) + c.g_ + tau_extra;
}

// computed_torque: tau_c = ID(q, qd, qdd_ref + Kp e + Kd e') + tau_extra, torque-limited by direction.
// Its law has G inside c + G (bias_): G alone is not evaluated for it (gravity()).
void EmbeddedController::ComputedTorquePosition(EmbeddedController& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                                                const Eigen::Ref<const Eigen::VectorXd>& qd,
                                                const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                                                const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                                                const Eigen::Ref<const Eigen::VectorXd>& qdd_ref,
                                                const Eigen::Ref<const Eigen::VectorXd>& tau_extra) noexcept {
  const int n = c.num_dofs();
  c.acc_ = qdd_ref + c.config_.kp.cwiseProduct(q_ref - q) + c.config_.kd.cwiseProduct(qd_ref - qd);
  // tau_c_ = H acc + c + G. Within every limit (the common case) that is the command, and c + G
  // alone is not needed: bias() evaluates it on demand from the stored state.
  c.model_.InverseDynamics(q, qd, c.acc_, c.tau_c_);
  c.q_last_ = q;
  c.qd_last_ = qd;
  c.bias_known_ = false;
  bool within = true;
  for (int i = 0; i < n; ++i) within = within && std::abs(c.tau_c_(i) + tau_extra(i)) <= c.tau_max_(i);
  if (within) {
    c.tau_c_ += tau_extra;
    return;
  }
  // tau_c_ again and bias_ = c + G, in one RNE pass on a chain.
  c.model_.InverseDynamicsAndBias(q, qd, c.acc_, c.tau_c_, c.bias_);
  c.bias_known_ = true;
  // Torque-limited: scale H acc by the largest s in [0, 1] that keeps every joint within its
  // limit, so that the commanded acceleration keeps its direction in joint space (a per-joint
  // clamp would turn it, i.e. steer the fingertip sideways). A joint whose c + G + tau_extra
  // alone is beyond its limit sets no bound: the clamp below acts on it.
  double scale = 1.0;
  for (int i = 0; i < n; ++i) {
    const double base = c.bias_(i) + tau_extra(i), inertial = c.tau_c_(i) - c.bias_(i), limit = c.tau_max_(i);
    if (std::abs(base + inertial) <= limit || std::abs(base) > limit) continue;
    scale = std::min(scale, ((inertial > 0.0 ? limit : -limit) - base) / inertial);  // in [0, 1)
  }
  c.acc_scale_ = scale;
  c.tau_c_ = c.bias_ + scale * (c.tau_c_ - c.bias_) + tau_extra;
}

const Eigen::VectorXd& EmbeddedController::bias() const noexcept {
  if (!bias_known_) {
    model_.InverseDynamics(q_last_, qd_last_, zeros_, bias_);
    bias_known_ = true;
  }
  return bias_;
}

}  // namespace refshape::sim
