#include "refshape/sim/embedded_controller.h"

#include "refshape/io/number_text.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace refshape::sim {
namespace {

std::string Field(const char* name, int i, const RobotModel& model) {
  return std::string(name) + "[" + std::to_string(i) + "] (joint '" + model.dof_name(i) + "')";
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
  const bool computed_torque = c.type == ControllerType::kComputedTorque;
  const Eigen::MatrixXd H = model.MassMatrix(q_home);
  const double margin = 1.0 - c.max_damping_number / 2.0;  // relative, same as a's margin to 2
  for (int i = 0; i < n; ++i) {
    const double h = H(i, i);
    if (!(h > 0.0)) {
      return "joint '" + model.dof_name(i) + "' has joint-space inertia H_ii = " + io::ShortNumberText(h) +
             " at q_home: the model has no mass beyond it, so no gain is stable";
    }
    // computed_torque divides the inertia out: each joint's error loop has unit inertia.
    const double m = computed_torque ? 1.0 : h;
    const std::string per = computed_torque ? "" : "/H_ii";
    const std::string where = computed_torque ? " (computed_torque: the error loop has unit inertia)"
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

EmbeddedController::EmbeddedController(const RobotModel& model, const ControllerConfig& config)
    : model_(model), config_(config) {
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
  const bool computed_torque = mode_ == ControlMode::kPosition && config_.type == ControllerType::kComputedTorque;
  // computed_torque's law has G inside c + G (bias_): G alone is not evaluated for it (gravity()).
  if (!computed_torque) model_.Gravity(q, g_);
  if (computed_torque) {
    acc_ = qdd_ref + config_.kp.cwiseProduct(q_ref - q) + config_.kd.cwiseProduct(qd_ref - qd);
    // tau_c_ = H acc + c + G. Within every limit (the common case) that is the command, and c + G
    // alone is not needed: bias() evaluates it on demand from the stored state.
    model_.InverseDynamics(q, qd, acc_, tau_c_);
    q_last_ = q;
    qd_last_ = qd;
    bias_known_ = false;
    bool within = true;
    for (int i = 0; i < n; ++i) within = within && std::abs(tau_c_(i) + tau_extra(i)) <= tau_max_(i);
    if (within) {
      tau_c_ += tau_extra;
    } else {
      // tau_c_ again and bias_ = c + G, in one RNE pass on a chain.
      model_.InverseDynamicsAndBias(q, qd, acc_, tau_c_, bias_);
      bias_known_ = true;
      // Torque-limited: scale H acc by the largest s in [0, 1] that keeps every joint within its
      // limit, so that the commanded acceleration keeps its direction in joint space (a per-joint
      // clamp would turn it, i.e. steer the fingertip sideways). A joint whose c + G + tau_extra
      // alone is beyond its limit sets no bound: the clamp below acts on it.
      double scale = 1.0;
      for (int i = 0; i < n; ++i) {
        const double base = bias_(i) + tau_extra(i), inertial = tau_c_(i) - bias_(i), limit = tau_max_(i);
        if (std::abs(base + inertial) <= limit || std::abs(base) > limit) continue;
        scale = std::min(scale, ((inertial > 0.0 ? limit : -limit) - base) / inertial);  // in [0, 1)
      }
      acc_scale_ = scale;
      tau_c_ = bias_ + scale * (tau_c_ - bias_) + tau_extra;
    }
  } else if (mode_ == ControlMode::kPosition) {
    tau_c_ = config_.kp.cwiseProduct(q_ref - q) + config_.kd.cwiseProduct(qd_ref - qd) + g_ +
             tau_extra;
  } else {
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

const Eigen::VectorXd& EmbeddedController::bias() const noexcept {
  if (!bias_known_) {
    model_.InverseDynamics(q_last_, qd_last_, zeros_, bias_);
    bias_known_ = true;
  }
  return bias_;
}

}  // namespace refshape::sim
