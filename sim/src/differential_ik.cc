#include "refshape/sim/differential_ik.h"

#include "refshape/io/number_text.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace refshape::sim {
namespace {

std::string OutOfRange(const char* name, double v, const char* allowed) {
  return std::string(name) + " = " + io::ShortNumberText(v) + " is out of range: must be " + allowed;
}

}  // namespace

std::string ValidateDifferentialIkConfig(const DifferentialIkConfig& c, const RobotModel& model) {
  const int n = model.num_dofs();
  if (c.link_index < 0 || c.link_index >= model.num_links()) {
    return "link_index = " + std::to_string(c.link_index) + " is out of range: must name a link (0.." +
           std::to_string(model.num_links() - 1) + ")";
  }
  if (!c.p_LP.allFinite()) return "p_LP is not finite";
  if (c.q_home.size() != 0 && c.q_home.size() != n) {
    return "q_home has " + std::to_string(c.q_home.size()) + " entries; the model has " +
           std::to_string(n) + " joints (or leave it empty for zeros)";
  }
  if (!c.q_home.allFinite()) return "q_home is not finite";
  if (!std::isfinite(c.dt) || c.dt <= 0.0) return OutOfRange("dt", c.dt, "a finite number > 0 (s)");
  if (!std::isfinite(c.k_ik) || c.k_ik <= 0.0 || c.k_ik * c.dt > 1.0 + 1e-12) {
    return OutOfRange("k_ik", c.k_ik, "> 0 with k_ik*dt <= 1 (1/s)");
  }
  if (!std::isfinite(c.k_null) || c.k_null < 0.0 || c.k_null * c.dt > 1.0 + 1e-12) {
    return OutOfRange("k_null", c.k_null, ">= 0 with k_null*dt <= 1 (1/s)");
  }
  if (!std::isfinite(c.epsilon) || c.epsilon <= 0.0) {
    return OutOfRange("epsilon", c.epsilon, "a finite number > 0 (m)");
  }
  if (!std::isfinite(c.lambda_max) || c.lambda_max <= 0.0) {
    return OutOfRange("lambda_max", c.lambda_max, "a finite number > 0 (m)");
  }
  if (!std::isfinite(c.velocity_scale) || c.velocity_scale <= 0.0 || c.velocity_scale > 1.0) {
    return OutOfRange("velocity_scale", c.velocity_scale, "in (0, 1]");
  }
  return {};
}

DifferentialIk::DifferentialIk(const RobotModel& model, const DifferentialIkConfig& config)
    : model_(model), config_(config) {
  const std::string error = ValidateDifferentialIkConfig(config, model);
  if (!error.empty()) throw std::invalid_argument("DifferentialIk: " + error);
  const int n = model.num_dofs();
  q_home_ = config.q_home.size() == n ? config.q_home : Eigen::VectorXd::Zero(n);
  lower_ = model.lower_limits();
  upper_ = model.upper_limits();
  dq_max_ = model.velocity_limits() * (config.velocity_scale * config.dt);  // inf stays inf
  q_ref_ = Eigen::VectorXd::Zero(n);
  qd_ref_ = Eigen::VectorXd::Zero(n);
  dq_ = Eigen::VectorXd::Zero(n);
  z_ = Eigen::VectorXd::Zero(n);
  J_.setZero(3, n);
  Reset(q_home_.cwiseMax(lower_).cwiseMin(upper_));
}

void DifferentialIk::Reset(const Eigen::Ref<const Eigen::VectorXd>& q_ref) {
  if (q_ref.size() != q_ref_.size() || !q_ref.allFinite()) {
    throw std::invalid_argument("DifferentialIk::Reset: q_ref must be finite with " +
                                std::to_string(q_ref_.size()) + " entries");
  }
  q_ref_ = q_ref.cwiseMax(lower_).cwiseMin(upper_);
  Reset(q_ref_, model_.PointPosition(q_ref_, config_.link_index, config_.p_LP));
}

void DifferentialIk::Reset(const Eigen::Ref<const Eigen::VectorXd>& q_ref,
                           const Eigen::Vector3d& p_des_prev) {
  if (q_ref.size() != q_ref_.size() || !q_ref.allFinite() || !p_des_prev.allFinite()) {
    throw std::invalid_argument("DifferentialIk::Reset: q_ref (" + std::to_string(q_ref_.size()) +
                                " entries) and p_des_prev must be finite");
  }
  q_ref_ = q_ref.cwiseMax(lower_).cwiseMin(upper_);
  qd_ref_.setZero();
  p_des_prev_ = p_des_prev;
  p_ref_prev_ = model_.PointPosition(q_ref_, config_.link_index, config_.p_LP);
  error_prev_ = p_des_prev_ - p_ref_prev_;
  velocity_limited_ = position_limited_ = false;
}

IkStatus DifferentialIk::Step(const Eigen::Vector3d& p_des) noexcept {
  if (!p_des.allFinite()) return IkStatus::kNonFiniteInput;
  return StepWithFeedforward(p_des, p_des - p_des_prev_);
}

IkStatus DifferentialIk::Step(const Eigen::Vector3d& p_des, const Eigen::Vector3d& pd_des) noexcept {
  if (!p_des.allFinite() || !pd_des.allFinite()) return IkStatus::kNonFiniteInput;
  return StepWithFeedforward(p_des, config_.dt * pd_des);
}

IkStatus DifferentialIk::StepWithFeedforward(const Eigen::Vector3d& p_des,
                                             const Eigen::Vector3d& ff) noexcept {
  const double dt = config_.dt;
  model_.PointPositionAndJacobian(q_ref_, config_.link_index, config_.p_LP, &p_ref_prev_, J_);
  error_prev_ = p_des_prev_ - p_ref_prev_;
  const Eigen::Vector3d dp = ff + (config_.k_ik * dt) * error_prev_;

  // Damped least squares with adaptive damping, J^+ = J^T A^-1 with A = J J^T + lambda^2 I, in
  // fixed-size 3 x 3 algebra and loops over J's columns (no allocation, no dynamic-size product).
  const Eigen::Index n = J_.cols();
  Eigen::Matrix3d JJt = Eigen::Matrix3d::Zero();
  for (Eigen::Index c = 0; c < n; ++c) JJt.noalias() += J_.col(c) * J_.col(c).transpose();
  JJt_ = JJt;
  // sigma_min >= epsilon (no damping) exactly when J J^T - epsilon^2 I is positive semi-definite; its
  // leading principal minors decide that without the eigenvalues (the common, well-conditioned case).
  const double eps2 = config_.epsilon * config_.epsilon;
  const Eigen::Matrix3d M = JJt - eps2 * Eigen::Matrix3d::Identity();
  const double minor2 = M(0, 0) * M(1, 1) - M(0, 1) * M(0, 1);
  const bool undamped = M(0, 0) > 0.0 && minor2 > 0.0 && M.determinant() > 0.0;
  double lambda2 = 0.0;
  if (undamped) {
    sigma_min_known_ = false;
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(JJt, Eigen::EigenvaluesOnly);
    sigma_min_ = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
    sigma_min_known_ = true;
    if (sigma_min_ < config_.epsilon) {
      const double r = sigma_min_ / config_.epsilon;
      lambda2 = config_.lambda_max * config_.lambda_max * (1.0 - r * r);
    }
  }
  lambda_ = std::sqrt(lambda2);
  Eigen::Matrix3d A = JJt;
  A.diagonal().array() += lambda2;
  // A is symmetric positive definite here (sigma_min >= epsilon > 0, or lambda > 0 below it): its
  // inverse by cofactors.
  const Eigen::Matrix3d A_inv = A.inverse();

  const Eigen::Vector3d y = A_inv * dp;
  for (Eigen::Index c = 0; c < n; ++c) dq_(c) = J_.col(c).dot(y);  // J^+ dp
  if (config_.k_null > 0.0) {
    z_ = q_home_ - q_ref_;
    Eigen::Vector3d Jz = Eigen::Vector3d::Zero();
    for (Eigen::Index c = 0; c < n; ++c) Jz += J_.col(c) * z_(c);
    const Eigen::Vector3d w = A_inv * Jz;
    const double k = config_.k_null * dt;
    for (Eigen::Index c = 0; c < n; ++c) dq_(c) += k * (z_(c) - J_.col(c).dot(w));  // (I - J^+ J) z
  }

  double scale = 1.0;
  for (Eigen::Index i = 0; i < dq_.size(); ++i) {
    const double a = std::abs(dq_(i));
    if (a * scale > dq_max_(i)) scale = dq_max_(i) / a;
  }
  velocity_limited_ = scale < 1.0;
  if (velocity_limited_) dq_ *= scale;

  position_limited_ = false;
  for (Eigen::Index i = 0; i < dq_.size(); ++i) {
    double q = q_ref_(i) + dq_(i);
    if (q > upper_(i)) {
      q = upper_(i);
      position_limited_ = true;
    } else if (q < lower_(i)) {
      q = lower_(i);
      position_limited_ = true;
    }
    qd_ref_(i) = (q - q_ref_(i)) / dt;
    q_ref_(i) = q;
  }
  p_des_prev_ = p_des;
  return IkStatus::kOk;
}

double DifferentialIk::sigma_min() const noexcept {
  if (!sigma_min_known_) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(JJt_, Eigen::EigenvaluesOnly);
    sigma_min_ = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
    sigma_min_known_ = true;
  }
  return sigma_min_;
}

}  // namespace refshape::sim
