// EmbeddedController: the PD + gravity law, its sign, the torque clamp, the gravity-compensation
// mode, non-finite inputs, config validation, and a closed loop on the model's own dynamics; the
// computed-torque law against its expected error dynamics (e'' + Kd e' + Kp e = 0), its torque
// limiting by direction and its stability check.
#include "refshape/sim/controller_registry.h"
#include "refshape/sim/embedded_controller.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <numbers>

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
  c.type = ControllerType::kPdGravity;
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

// ---- computed_torque

constexpr double kW = 2.0 * std::numbers::pi * 10.0;  // error-loop natural frequency [rad/s]
constexpr double kZeta = 0.7;

ControllerConfig ComputedTorqueConfig() {
  ControllerConfig c = LwrConfig();
  c.type = ControllerType::kComputedTorque;
  c.kp = Eigen::VectorXd::Constant(7, kW * kW);
  c.kd = Eigen::VectorXd::Constant(7, 2 * kZeta * kW);
  return c;
}

// The plant is the model itself, stepped as Bullet steps a multibody (semi-implicit Euler, one step
// per tick, torque held): qd+ = qd + dt H(q)^-1 (tau - c(q, qd) - G(q)), q+ = q + dt qd+.
class ModelPlant {
 public:
  explicit ModelPlant(const RobotModel& model) : model_(model), H_(7, 7), bias_(7) {}
  void Step(Eigen::VectorXd& q, Eigen::VectorXd& qd, const Eigen::VectorXd& tau, double dt) {
    model_.MassMatrix(q, H_);
    model_.InverseDynamics(q, qd, Eigen::VectorXd::Zero(7), bias_);
    qd += dt * H_.llt().solve(tau - bias_);
    q += dt * qd;
  }

 private:
  const RobotModel& model_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd bias_;
};

TEST_F(ControllerTest, ComputedTorqueIsTheInverseDynamicsOfTheCommandedAcceleration) {
  EmbeddedController ctrl(model_, ComputedTorqueConfig());
  const Eigen::VectorXd qd = Vec7(0.1, -0.2, 0.05, 0.3, -0.1, 0.2, 0.4);
  const Eigen::VectorXd q_ref = q_ + Vec7(1e-3, -2e-3, 0, 1e-3, 0, -1e-3, 2e-3);
  const Eigen::VectorXd qd_ref = qd + Vec7(0.01, 0, -0.02, 0, 0.01, 0, 0);
  const Eigen::VectorXd qdd_ref = Vec7(0.5, -0.3, 0.2, 0.1, -0.4, 0.6, -0.2);
  ASSERT_EQ(ctrl.Compute(q_, qd, q_ref, qd_ref, qdd_ref, zero_), ControllerStatus::kOk);
  const Eigen::VectorXd acc =
      qdd_ref + kW * kW * (q_ref - q_) + 2 * kZeta * kW * (qd_ref - qd);
  Eigen::VectorXd expected(7);
  model_.InverseDynamics(q_, qd, acc, expected);  // H acc + c + G
  EXPECT_LT((ctrl.tau() - expected).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(ctrl.acceleration_scale(), 1.0);
  EXPECT_EQ(ctrl.num_saturated(), 0);
  // Within the limits c + G is not needed for the command; bias() evaluates it for this tick's state.
  Eigen::VectorXd bias(7);
  model_.InverseDynamics(q_, qd, zero_, bias);
  EXPECT_EQ(ctrl.bias(), bias);
  // tau_extra is added to H acc + c + G.
  const Eigen::VectorXd extra = Vec7(1.0, -2.0, 0.5, 0.0, 0.3, -0.1, 0.05);
  ASSERT_EQ(ctrl.Compute(q_, qd, q_ref, qd_ref, qdd_ref, extra), ControllerStatus::kOk);
  EXPECT_LT((ctrl.tau() - expected - extra).cwiseAbs().maxCoeff(), 1e-12);
  // At the reference and at rest with no reference acceleration it holds the arm: tau = G(q).
  ctrl.Compute(q_, zero_, q_, zero_, zero_, zero_);
  EXPECT_LT((ctrl.tau() - model_.Gravity(q_)).cwiseAbs().maxCoeff(), 1e-9);
  // The five-argument form is the same law with qdd_ref = 0.
  ctrl.Compute(q_, qd, q_ref, qd_ref, zero_);
  model_.InverseDynamics(q_, qd, acc - qdd_ref, expected);
  EXPECT_LT((ctrl.tau() - expected).cwiseAbs().maxCoeff(), 1e-9);
  // Gravity-compensation mode ignores the law: tau = G(q) + tau_extra.
  ctrl.SetMode(ControlMode::kGravityCompensation);
  ctrl.Compute(q_, qd, q_ref, qd_ref, qdd_ref, zero_);
  EXPECT_EQ(ctrl.tau(), model_.Gravity(q_));
}

// A step of the reference (at rest, qd_ref = qdd_ref = 0): every joint's error is the underdamped
// second-order response e0 exp(-zeta w t) (cos wd t + zeta w / wd sin wd t), wd = w sqrt(1 - zeta^2),
// whatever the arm's coupled, posture-dependent inertia; and the tick-exact sampled loop
// (e, v) <- (e + dt v+, v+), v+ = v - dt (Kp e + Kd v) to round-off. PD + gravity with gains of the
// same stiffness on the heavy joints is visibly not that response (coupled, inertia-dependent).
TEST_F(ControllerTest, ComputedTorqueStepErrorIsTheAnalyticSecondOrderResponse) {
  const double dt = 1e-3;
  EmbeddedController ctrl(model_, ComputedTorqueConfig());
  ModelPlant plant(model_);
  const Eigen::VectorXd e0 = Vec7(0.005, -0.004, 0.003, 0.005, -0.003, 0.004, 0.005);  // [rad]: within the torque limits
  const Eigen::VectorXd q_ref = q_ + e0;
  Eigen::VectorXd q = q_, qd = zero_;
  Eigen::VectorXd e_d = e0, v_d = zero_;  // the sampled loop, per joint (error velocity: -qd)
  const double wd = kW * std::sqrt(1 - kZeta * kZeta);
  double worst_continuous = 0, worst_discrete = 0;
  for (int k = 0; k <= 400; ++k) {
    const double t = k * dt;
    const Eigen::VectorXd e = q_ref - q;
    const Eigen::VectorXd analytic =
        e0 * (std::exp(-kZeta * kW * t) * (std::cos(wd * t) + kZeta * kW / wd * std::sin(wd * t)));
    worst_continuous = std::max(worst_continuous, ((e - analytic).array() / e0.array()).abs().maxCoeff());
    worst_discrete = std::max(worst_discrete, (e - e_d).cwiseAbs().maxCoeff());
    ASSERT_EQ(ctrl.Compute(q, qd, q_ref, zero_, zero_, zero_), ControllerStatus::kOk);
    ASSERT_EQ(ctrl.num_saturated(), 0);
    ASSERT_EQ(ctrl.acceleration_scale(), 1.0) << k;
    plant.Step(q, qd, ctrl.tau(), dt);
    const Eigen::VectorXd v_next = v_d - dt * (kW * kW * e_d + 2 * kZeta * kW * v_d);
    e_d += dt * v_next;
    v_d = v_next;
  }
  EXPECT_LT(worst_discrete, 1e-9);       // the law is exact on an exact model
  EXPECT_LT(worst_continuous, 0.05);     // O(w dt) = 0.06 sampling error of the 1 kHz loop, relative
  EXPECT_GT(worst_continuous, 1e-4);     // (the comparison is not vacuous: sampling shows)
  // After 400 ms (25 time constants 1/(zeta w)) the error is gone.
  EXPECT_LT((q_ref - q).cwiseAbs().maxCoeff(), 1e-6);
}

// A moving reference q_ref(t) = q0 + A sin(W t) with its exact qd_ref, qdd_ref, started on it:
// the error stays at the sampling level (the reference's velocity and acceleration are fed forward);
// without qdd_ref (0) the error is the analytic steady state of e'' + Kd e' + Kp e = qdd_ref.
TEST_F(ControllerTest, ComputedTorqueTracksAMovingReferenceWithFeedforward) {
  const double dt = 1e-3, W = 2 * std::numbers::pi * 1.0;  // 1 Hz [rad/s]
  const Eigen::VectorXd A = Vec7(0.2, 0.15, 0.2, 0.2, 0.3, 0.3, 0.4);  // [rad]
  auto run = [&](bool feedforward) {
    EmbeddedController ctrl(model_, ComputedTorqueConfig());
    ModelPlant plant(model_);
    Eigen::VectorXd q = q_, qd = A * W;  // on the reference at t = 0
    double worst = 0;
    for (int k = 0; k < 3000; ++k) {
      const double t = k * dt;
      const Eigen::VectorXd q_ref = q_ + A * std::sin(W * t);
      const Eigen::VectorXd qd_ref = A * (W * std::cos(W * t));
      const Eigen::VectorXd qdd_ref = A * (-W * W * std::sin(W * t));
      if (t > 2.0) worst = std::max(worst, (q_ref - q).cwiseAbs().maxCoeff());
      EXPECT_EQ(ctrl.Compute(q, qd, q_ref, qd_ref, feedforward ? qdd_ref : zero_, zero_), ControllerStatus::kOk);
      plant.Step(q, qd, ctrl.tau(), dt);
    }
    return worst;
  };
  const double with = run(true), without = run(false);
  // Without the acceleration: |e| = |A| W^2 / |Kp - W^2 + i Kd W| (the steady state of the filter).
  const double gain = W * W / std::hypot(kW * kW - W * W, 2 * kZeta * kW * W);
  EXPECT_NEAR(without, A.maxCoeff() * gain, 0.05 * A.maxCoeff() * gain);
  // With it, only the loop's sampling remains: the semi-implicit step lags the reference by about
  // half a tick, |e| ~ |A| W dt / 2 = 1.3e-3 rad at most, far below the 2.1e-2 rad without.
  EXPECT_LT(with, 0.1 * without);
  EXPECT_LT(with, A.maxCoeff() * W * dt);
}

// Beyond a torque limit the inertial part H acc is scaled, not clipped per joint: the commanded
// joint acceleration keeps its direction, and the joint that limits it sits exactly at its limit.
TEST_F(ControllerTest, ComputedTorqueLimitScalesTheAccelerationAndKeepsItsDirection) {
  EmbeddedController ctrl(model_, ComputedTorqueConfig());
  const Eigen::VectorXd qd = Vec7(0.1, 0.2, -0.1, 0.3, 0.2, -0.3, 0.5);
  const Eigen::VectorXd q_ref = q_ + Vec7(0.5, -0.4, 0.3, 0.5, -0.3, 0.4, 0.5);  // far off: saturates
  ASSERT_EQ(ctrl.Compute(q_, qd, q_ref, qd, zero_, zero_), ControllerStatus::kOk);
  const double s = ctrl.acceleration_scale();
  EXPECT_GT(s, 0.0);
  EXPECT_LT(s, 1.0);
  // tau - (c + G) = s H acc: the realised acceleration is s acc, parallel to acc.
  Eigen::VectorXd bias(7), full(7);
  model_.InverseDynamics(q_, qd, zero_, bias);
  const Eigen::VectorXd acc = kW * kW * (q_ref - q_);
  model_.InverseDynamics(q_, qd, acc, full);
  EXPECT_LT((ctrl.tau() - bias - s * (full - bias)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(ctrl.bias(), bias);  // the limited tick computed c + G itself (the same pass, bit for bit)
  EXPECT_EQ(ctrl.tau(), ctrl.tau_unclamped());  // nothing left for the clamp
  const Eigen::VectorXd limit = model_.effort_limits();
  EXPECT_NEAR((ctrl.tau().cwiseAbs() - limit).maxCoeff(), 0.0, 1e-9);  // one joint at its limit
  for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(ctrl.tau()(i)), limit(i) + 1e-9) << i;
  // Back within the limits: scale 1 again.
  ctrl.Compute(q_, zero_, q_, zero_, zero_, zero_);
  EXPECT_EQ(ctrl.acceleration_scale(), 1.0);
}

TEST_F(ControllerTest, ComputedTorqueNonFiniteReferenceAccelerationIsFlagged) {
  EmbeddedController ctrl(model_, ComputedTorqueConfig());
  const Eigen::VectorXd nan = Eigen::VectorXd::Constant(7, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(ctrl.Compute(q_, zero_, q_, zero_, nan, zero_), ControllerStatus::kNonFiniteInput);
  EXPECT_EQ(ctrl.tau(), zero_);
  ctrl.SetMode(ControlMode::kGravityCompensation);  // the reference is unused there
  EXPECT_EQ(ctrl.Compute(q_, zero_, nan, nan, nan, zero_), ControllerStatus::kOk);
  EXPECT_EQ(ControllerRegistry::Global().Find("computed_torque")->law, ControllerType::kComputedTorque);
  EXPECT_EQ(ControllerRegistry::Global().Find("pd_gravity")->law, ControllerType::kPdGravity);
}

// The computed-torque loop has unit inertia per joint: the bounds are dt Kd <= 0.5 and
// dt^2 Kp <= (4 - 2 dt Kd) 0.75, the same on every joint whatever its inertia.
TEST_F(ControllerTest, ComputedTorqueStabilityCheckUsesUnitInertia) {
  ControllerConfig c = ComputedTorqueConfig();
  EXPECT_EQ(ValidateControllerConfig(c, model_), "");
  c.kd(6) = 600;  // dt Kd = 0.6 > 0.5 (for pd_gravity the light wrist would refuse far less)
  std::string msg = ValidateControllerConfig(c, model_);
  EXPECT_NE(msg.find("kd[6] (joint 'a7') = 600: dt*Kd = 0.6 exceeds max_damping_number 0.5 (computed_torque"),
            std::string::npos) << msg;
  EXPECT_NE(msg.find("allowed: kd <= 500"), std::string::npos) << msg;
  c = ComputedTorqueConfig();
  c.kd(0) = 500;  // a = 0.5 exactly: allowed
  EXPECT_EQ(ValidateControllerConfig(c, model_), "");
  c.kp(0) = 2.3e6;  // b = 2.3 > (4 - 1) * 0.75 = 2.25
  msg = ValidateControllerConfig(c, model_);
  EXPECT_NE(msg.find("kp[0] (joint 'a1') = 2.3e+06: dt^2*Kp = 2.3 exceeds 2.25"), std::string::npos) << msg;
  c.kp(0) = 2.2e6;
  EXPECT_EQ(ValidateControllerConfig(c, model_), "");
  // The same Kd of 50 that computed_torque accepts everywhere is refused by pd_gravity on the wrist.
  c = ComputedTorqueConfig();
  c.kd = Eigen::VectorXd::Constant(7, 50);
  EXPECT_EQ(ValidateControllerConfig(c, model_), "");
  c.type = ControllerType::kPdGravity;
  EXPECT_NE(ValidateControllerConfig(c, model_).find("dt*Kd/H_ii"), std::string::npos);
  EXPECT_THROW(EmbeddedController(model_, c), std::invalid_argument);
}

// The law comes from one table: every descriptor of the registry names a law that has a row, each
// row sits at its id, and an id without a row is refused by the check (a message naming the laws)
// and by the constructor, whether called from C++ or from the Python module.
TEST_F(ControllerTest, EveryControllerKindNamesALawOfTheTable) {
  const ControllerRegistry& r = ControllerRegistry::Global();
  for (std::size_t i = 0; i < r.size(); ++i) {
    const ControllerKind& kind = r.kind(static_cast<ControllerKindId>(i));
    const ControllerLaw* law = EmbeddedController::FindLaw(kind.law);
    ASSERT_NE(law, nullptr) << kind.name;
    EXPECT_EQ(law->type, kind.law) << kind.name;
    EXPECT_NE(law->position, nullptr) << kind.name;
  }
  for (std::size_t i = 0; i < EmbeddedController::Laws().size(); ++i)
    EXPECT_EQ(static_cast<std::size_t>(EmbeddedController::Laws()[i].type), i);
  EXPECT_EQ(EmbeddedController(model_, LwrConfig()).law().type, ControllerType::kPdGravity);
  EXPECT_EQ(EmbeddedController(model_, ComputedTorqueConfig()).law().type, ControllerType::kComputedTorque);
  ControllerConfig c = LwrConfig();
  c.type = static_cast<ControllerType>(7);
  EXPECT_EQ(ValidateControllerConfig(c, model_), "type = 7 names no law; allowed: pd_gravity, computed_torque");
  EXPECT_THROW(EmbeddedController(model_, c), std::invalid_argument);
}

}  // namespace
}  // namespace refshape::sim
