// EmbeddedController: the PD + gravity law, its sign, the torque clamp, the gravity-compensation
// mode, non-finite inputs, config validation, and a closed loop on the model's own dynamics.
#include "refshape/sim/embedded_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "model_test_robots.h"

namespace refshape::sim {
namespace {

using testing::MakeLwrLikeArm;

Eigen::VectorXd Vec7(double a, double b, double c, double d, double e, double f, double g) {
  Eigen::VectorXd v(7);
  v << a, b, c, d, e, f, g;
  return v;
}

ControllerConfig LwrConfig() {
  ControllerConfig c;
  c.kp = Vec7(800, 800, 500, 500, 200, 50, 20);
  c.kd = Vec7(40, 40, 20, 20, 5, 1, 0.4);
  c.q_home = Vec7(0, 0.6, 0, -1.2, 0, 0.8, 0);  // a bent posture (H_11 ~ 1.5, H_77 ~ 1.1e-3 kg m^2)
  c.dt = 1e-3;
  return c;
}

class ControllerTest : public ::testing::Test {
 protected:
  RobotModel model_{MakeLwrLikeArm()};
  Eigen::VectorXd q_ = Vec7(0.1, 0.6, -0.2, -1.1, 0.3, 0.7, 0.2);
  Eigen::VectorXd zero_ = Eigen::VectorXd::Zero(7);
};

TEST_F(ControllerTest, PositionModeIsPdPlusGravity) {
  EmbeddedController ctrl(model_, LwrConfig());
  const Eigen::VectorXd G = model_.Gravity(q_);
  // At the reference and at rest the torque is exactly G(q).
  ASSERT_EQ(ctrl.Compute(q_, zero_, q_, zero_), ControllerStatus::kOk);
  EXPECT_EQ(ctrl.tau(), G);
  // Reference ahead on joint 2 (+0.01 rad) -> +Kp * 0.01 on that joint only.
  const Eigen::VectorXd q_ref = q_ + 0.01 * Eigen::VectorXd::Unit(7, 1);
  ctrl.Compute(q_, zero_, q_ref, zero_);
  const Eigen::VectorXd d = ctrl.tau() - G;
  EXPECT_NEAR(d(1), 800 * 0.01, 1e-9);
  EXPECT_NEAR(d.norm(), std::abs(d(1)), 1e-9);
  // Moving faster than the reference velocity on joint 4 -> a braking (negative) torque -Kd * qd.
  Eigen::VectorXd qd = zero_;
  qd(3) = 0.2;
  ctrl.Compute(q_, qd, q_, zero_);
  EXPECT_NEAR(ctrl.tau()(3) - G(3), -20 * 0.2, 1e-12);
  // tau_extra adds on top.
  const Eigen::VectorXd extra = Vec7(1, -1, 0.5, 0, 0, 0.2, -0.1);
  ctrl.Compute(q_, zero_, q_, zero_, extra);
  EXPECT_LT((ctrl.tau() - G - extra).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(ControllerTest, TorqueIsClampedToTheEffortLimits) {
  EmbeddedController ctrl(model_, LwrConfig());
  const Eigen::VectorXd q_ref = q_ + Vec7(1, -1, 1, -1, 1, -1, 1);  // huge errors
  ctrl.Compute(q_, zero_, q_ref, zero_);
  const Eigen::VectorXd limit = Vec7(176, 176, 100, 100, 100, 38, 38);
  for (int i = 0; i < 7; ++i) {
    EXPECT_LE(std::abs(ctrl.tau()(i)), limit(i));
    if (std::abs(ctrl.tau_unclamped()(i)) > limit(i)) {
      EXPECT_EQ(std::abs(ctrl.tau()(i)), limit(i)) << i;
    }
  }
  EXPECT_EQ(ctrl.tau()(0), 176.0);   // 800 * 1 + G > 176
  EXPECT_EQ(ctrl.tau()(1), -176.0);
  EXPECT_GE(ctrl.num_saturated(), 5);
}

TEST_F(ControllerTest, GravityCompensationModeIgnoresTheReference) {
  EmbeddedController ctrl(model_, LwrConfig());
  ctrl.SetMode(ControlMode::kGravityCompensation);
  const Eigen::VectorXd nan = Eigen::VectorXd::Constant(7, std::numeric_limits<double>::quiet_NaN());
  Eigen::VectorXd qd = Vec7(0.3, -0.2, 0.1, 0.4, -0.5, 0.6, 1.0);
  // Reference is irrelevant in this mode (even a NaN one), tau = G(q) exactly.
  ASSERT_EQ(ctrl.Compute(q_, qd, nan, nan), ControllerStatus::kOk);
  EXPECT_EQ(ctrl.tau(), model_.Gravity(q_));
  const Eigen::VectorXd extra = Vec7(2, 0, 0, -3, 0, 0, 0.5);
  ctrl.Compute(q_, qd, q_, zero_, extra);
  EXPECT_LT((ctrl.tau() - model_.Gravity(q_) - extra).cwiseAbs().maxCoeff(), 1e-12);
  // Back to position mode: the gains are untouched.
  ctrl.SetMode(ControlMode::kPosition);
  const Eigen::VectorXd q_ref = q_ + 0.02 * Eigen::VectorXd::Unit(7, 4);
  ctrl.Compute(q_, zero_, q_ref, zero_);
  EXPECT_NEAR(ctrl.tau()(4) - model_.Gravity(q_)(4), 200 * 0.02, 1e-12);
}

TEST_F(ControllerTest, NonFiniteInputIsFlagged) {
  EmbeddedController ctrl(model_, LwrConfig());
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd bad = q_ + inf * Eigen::VectorXd::Unit(7, 2);
  EXPECT_EQ(ctrl.Compute(bad, zero_, q_, zero_), ControllerStatus::kNonFiniteInput);
  EXPECT_EQ(ctrl.status(), ControllerStatus::kNonFiniteInput);
  EXPECT_EQ(ctrl.tau(), zero_);
  bad = std::numeric_limits<double>::quiet_NaN() * Eigen::VectorXd::Unit(7, 5);
  EXPECT_EQ(ctrl.Compute(q_, bad, q_, zero_), ControllerStatus::kNonFiniteInput);
  EXPECT_EQ(ctrl.Compute(q_, zero_, q_, bad), ControllerStatus::kNonFiniteInput);
  EXPECT_EQ(ctrl.Compute(q_, zero_, q_, zero_, bad), ControllerStatus::kNonFiniteInput);
  EXPECT_EQ(ctrl.Compute(q_, zero_, q_, zero_), ControllerStatus::kOk);
}

TEST_F(ControllerTest, ValidationNamesTheFieldAndTheBound) {
  ControllerConfig c = LwrConfig();
  c.kp(2) = -5;
  EXPECT_NE(ValidateControllerConfig(c, model_).find("kp[2] (joint 'a3') = -5"), std::string::npos);
  c = LwrConfig();
  c.kd(6) = 50;  // dt*Kd/H_77 >> 0.5 for a ~1e-3 kg m^2 wrist
  const std::string msg = ValidateControllerConfig(c, model_);
  EXPECT_NE(msg.find("kd[6] (joint 'a7') = 50: dt*Kd/H_ii"), std::string::npos) << msg;
  EXPECT_NE(msg.find("allowed: kd <="), std::string::npos) << msg;
  c = LwrConfig();
  c.kp(6) = 1e5;
  EXPECT_NE(ValidateControllerConfig(c, model_).find("kp[6]"), std::string::npos);
  c = LwrConfig();
  c.kd.resize(6);
  EXPECT_NE(ValidateControllerConfig(c, model_).find("kd has 6 entries"), std::string::npos);
  EXPECT_THROW(EmbeddedController(model_, c), std::invalid_argument);
  EXPECT_EQ(ValidateControllerConfig(LwrConfig(), model_), "");
}

// The loop on a plant that is the model itself (H qdd + c + G = tau, 5 substeps per tick): PD with
// exact gravity compensation converges to the reference with no steady-state error.
TEST_F(ControllerTest, ClosedLoopOnTheModelConvergesWithoutOffset) {
  EmbeddedController ctrl(model_, LwrConfig());
  Eigen::VectorXd q = q_, qd = zero_, bias(7), H_inv_rhs(7);
  const Eigen::VectorXd q_ref = q_ + Vec7(0.05, -0.04, 0.03, 0.05, -0.06, 0.08, 0.1);
  Eigen::MatrixXd H(7, 7);
  const int substeps = 5;
  const double h = 1e-3 / substeps;
  for (int tick = 0; tick < 3000; ++tick) {
    ASSERT_EQ(ctrl.Compute(q, qd, q_ref, zero_), ControllerStatus::kOk);
    for (int s = 0; s < substeps; ++s) {
      model_.MassMatrix(q, H);
      model_.InverseDynamics(q, qd, zero_, bias);  // c(q, qd) + G(q)
      const Eigen::VectorXd qdd = H.llt().solve(ctrl.tau() - bias);
      qd += h * qdd;  // semi-implicit Euler
      q += h * qd;
    }
  }
  EXPECT_LT((q - q_ref).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(qd.cwiseAbs().maxCoeff(), 1e-5);
}

}  // namespace
}  // namespace refshape::sim
