// DifferentialIk: tracking a straight quintic line on a 3-DoF and a redundant 7-DoF arm, joint
// position and velocity limits, the null-space posture pull (no drift over repeated cycles), damping
// at a singularity, non-finite input.
#include "refshape/sim/differential_ik.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <limits>

#include "model_test_robots.h"
#include "refshape/sim/trajectory.h"

namespace refshape::sim {
namespace {

using testing::MakeLwrLikeArm;
using testing::MakeSpatialArm3;

constexpr double kDt = 1e-3;

struct TrackResult {
  double max_error = 0.0;        // max_k |p(q_ref_k) - p_des(t_k)| [m]
  bool within_limits = true;
  Eigen::VectorXd q_end;
};

// Runs `cycles` forward-and-back passes along the line start -> end at peak speed v.
TrackResult Track(const RobotModel& model, DifferentialIk& ik, const Eigen::Vector3d& start,
                  const Eigen::Vector3d& end, double v, bool velocity_feedforward, int cycles = 1) {
  TrackResult r;
  const int link = ik.config().link_index;
  const Eigen::Vector3d p_LP = ik.config().p_LP;
  for (int c = 0; c < 2 * cycles; ++c) {
    const QuinticTrajectory traj = c % 2 == 0 ? QuinticTrajectory::FromPeakSpeed(start, end, v)
                                              : QuinticTrajectory::FromPeakSpeed(end, start, v);
    const int ticks = static_cast<int>(std::ceil(traj.duration() / kDt)) + 50;
    for (int k = 1; k <= ticks; ++k) {
      const TrajectorySample s = traj.Evaluate(k * kDt);
      const IkStatus status = velocity_feedforward ? ik.Step(s.position, s.velocity) : ik.Step(s.position);
      EXPECT_EQ(status, IkStatus::kOk);
      const Eigen::VectorXd& q = ik.q_ref();
      r.max_error = std::max(r.max_error, (model.PointPosition(q, link, p_LP) - s.position).norm());
      for (int i = 0; i < q.size(); ++i) {
        if (q(i) < model.lower_limits()(i) || q(i) > model.upper_limits()(i) ||
            std::abs(ik.qd_ref()(i)) > model.velocity_limits()(i) * (1 + 1e-12)) {
          r.within_limits = false;
        }
      }
    }
  }
  r.q_end = ik.q_ref();
  return r;
}

TEST(DifferentialIk, Tracks3DofLine) {
  const RobotModel model(MakeSpatialArm3());
  DifferentialIkConfig c;
  c.link_index = 3;
  c.p_LP = Eigen::Vector3d(0, 0, 0.35);
  c.q_home = Eigen::Vector3d(0.2, 0.4, 1.0);
  for (bool ff : {false, true}) {
    DifferentialIk ik(model, c);
    const Eigen::Vector3d start = model.PointPosition(c.q_home, 3, c.p_LP);
    // Inward and sideways (an outward line would run into the stretched-arm singularity).
    const Eigen::Vector3d end = start + 0.2 * Eigen::Vector3d(-0.6, -0.5, -0.3).normalized();
    const TrackResult r = Track(model, ik, start, end, 0.1, ff);
    EXPECT_LT(r.max_error, 1e-5) << "feedforward " << ff;
    EXPECT_TRUE(r.within_limits);
    EXPECT_GT(ik.sigma_min(), c.epsilon);  // far from singular: no damping, exact pseudo-inverse
    EXPECT_EQ(ik.lambda(), 0.0);
    // Back at the start: a non-redundant arm returns to its posture.
    EXPECT_LT((r.q_end - c.q_home).cwiseAbs().maxCoeff(), 1e-6);
    std::printf("3-DoF line, %s feedforward: max error %.3g m\n", ff ? "velocity" : "path", r.max_error);
  }
}

DifferentialIkConfig LwrIkConfig() {
  DifferentialIkConfig c;
  c.link_index = 8;  // the tool link
  c.p_LP = Eigen::Vector3d(0, 0, 0.05);
  c.q_home.resize(7);
  c.q_home << 0.3, 0.6, -0.2, -1.3, 0.2, 0.9, 0.1;
  return c;
}

TEST(DifferentialIk, Tracks7DofLineAndKeepsThePosture) {
  const RobotModel model(MakeLwrLikeArm());
  // Three cycles there and back, then 5 s at rest at the start point: the posture must come home.
  auto run = [&](bool ff, double k_null, double* max_error) {
    DifferentialIkConfig c = LwrIkConfig();
    c.k_null = k_null;
    DifferentialIk ik(model, c);
    const Eigen::Vector3d start = model.PointPosition(c.q_home, 8, c.p_LP);
    const Eigen::Vector3d end = start + Eigen::Vector3d(0, -0.2, 0);
    const TrackResult r = Track(model, ik, start, end, 0.1, ff, /*cycles=*/3);
    EXPECT_TRUE(r.within_limits);
    *max_error = r.max_error;
    for (int k = 0; k < 5000; ++k) ik.Step(start);
    EXPECT_LT((model.PointPosition(ik.q_ref(), 8, c.p_LP) - start).norm(), 1e-9);
    return (ik.q_ref() - c.q_home).cwiseAbs().maxCoeff();
  };
  for (bool ff : {false, true}) {
    double max_error = 0.0;
    const double drift = run(ff, 1.0, &max_error);
    EXPECT_LT(max_error, 1e-5) << "feedforward " << ff;
    EXPECT_LT(drift, 1e-5) << "feedforward " << ff;
    std::printf("7-DoF line x3, %s feedforward: max error %.3g m, posture drift after rest %.3g rad\n",
                ff ? "velocity" : "path", max_error, drift);
  }
  // Without the pull, the self-motion is not restored (the pseudo-inverse alone drifts a little
  // each cycle and nothing brings it back).
  double max_error = 0.0;
  const double drift_without = run(false, 0.0, &max_error);
  std::printf("7-DoF line x3 without null-space pull: posture drift %.3g rad\n", drift_without);
  EXPECT_LT(max_error, 1e-5);
  EXPECT_GT(drift_without, 1e-6);
}

TEST(DifferentialIk, NullSpacePullRestoresAPerturbedPosture) {
  const RobotModel model(MakeLwrLikeArm());
  const DifferentialIkConfig c = LwrIkConfig();
  DifferentialIk ik(model, c);
  // Start in another posture along the self-motion of the home posture (a null vector of J there),
  // and hold the home point: the posture must flow back home while the point stays put.
  const Eigen::Matrix<double, 3, Eigen::Dynamic> J = model.PointJacobian(c.q_home, 8, c.p_LP);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::VectorXd null_dir = svd.matrixV().col(6);
  ASSERT_LT((J * null_dir).norm(), 1e-12);
  const Eigen::VectorXd q0 = c.q_home + 0.3 * null_dir;
  const Eigen::Vector3d p_hold = model.PointPosition(c.q_home, 8, c.p_LP);
  ik.Reset(q0, p_hold);
  ik.Step(p_hold);  // one Gauss-Newton step removes the second-order offset of q0's point
  double max_error = 0.0;
  for (int k = 1; k < 6000; ++k) {  // 6 s at k_null = 1/s
    ik.Step(p_hold);
    max_error = std::max(max_error, (model.PointPosition(ik.q_ref(), 8, c.p_LP) - p_hold).norm());
  }
  EXPECT_LT(max_error, 1e-5);  // the point stays put while the posture moves
  const double before = (q0 - c.q_home).norm();
  const double after = (ik.q_ref() - c.q_home).norm();
  EXPECT_LT(after, 0.1 * before) << before << " -> " << after;  // pulled toward home
}

TEST(DifferentialIk, RespectsJointPositionLimits) {
  RobotDescription d = MakeSpatialArm3();
  d.joints[2].lower = 0.5;  // the elbow may not straighten below 0.5 rad
  d.joints[2].upper = 2.5;
  const RobotModel model(d);
  DifferentialIkConfig c;
  c.link_index = 3;
  c.p_LP = Eigen::Vector3d(0, 0, 0.35);
  c.q_home = Eigen::Vector3d(0.0, 0.3, 1.0);
  DifferentialIk ik(model, c);
  const Eigen::Vector3d start = model.PointPosition(c.q_home, 3, c.p_LP);
  // Pull the point straight out beyond what the elbow limit allows.
  const Eigen::Vector3d dir = (start - Eigen::Vector3d(0, 0, 0.3)).normalized();
  bool limited = false;
  for (int k = 1; k <= 4000; ++k) {
    ik.Step(start + dir * std::min(0.3, 1e-4 * k));
    limited = limited || ik.position_limited();
    EXPECT_GE(ik.q_ref()(2), 0.5);
    EXPECT_LE(ik.q_ref()(2), 2.5);
  }
  EXPECT_TRUE(limited);
  EXPECT_NEAR(ik.q_ref()(2), 0.5, 1e-12);  // it ends pressed against the limit
  EXPECT_TRUE(ik.q_ref().allFinite());
}

TEST(DifferentialIk, RespectsJointVelocityLimitsAndRecovers) {
  const RobotModel model(MakeSpatialArm3());  // 2 rad/s limits
  DifferentialIkConfig c;
  c.link_index = 3;
  c.p_LP = Eigen::Vector3d(0, 0, 0.35);
  c.q_home = Eigen::Vector3d(0.2, 0.4, 1.0);
  DifferentialIk ik(model, c);
  const Eigen::Vector3d target = model.PointPosition(c.q_home, 3, c.p_LP) + Eigen::Vector3d(0.05, 0.05, -0.05);
  ik.Step(target);  // a 8.7 cm jump in one tick
  EXPECT_TRUE(ik.velocity_limited());
  EXPECT_LE(ik.qd_ref().cwiseAbs().maxCoeff(), 2.0 * (1 + 1e-12));
  EXPECT_NEAR(ik.qd_ref().cwiseAbs().maxCoeff(), 2.0, 1e-9);  // scaled, so one joint is at its limit
  for (int k = 0; k < 500; ++k) {
    ik.Step(target);
    EXPECT_LE(ik.qd_ref().cwiseAbs().maxCoeff(), 2.0 * (1 + 1e-12));
  }
  EXPECT_FALSE(ik.velocity_limited());
  EXPECT_LT((model.PointPosition(ik.q_ref(), 3, c.p_LP) - target).norm(), 1e-9);
}

TEST(DifferentialIk, DampedAtASingularity) {
  const RobotModel model(MakeSpatialArm3());
  DifferentialIkConfig c;
  c.link_index = 3;
  c.p_LP = Eigen::Vector3d(0, 0, 0.35);
  c.q_home = Eigen::Vector3d(0.0, 0.0, 0.0);  // arm straight up: rank 1 at the tip
  DifferentialIk ik(model, c);
  const Eigen::Vector3d p0 = model.PointPosition(c.q_home, 3, c.p_LP);
  ik.Step(p0 + Eigen::Vector3d(1e-3, 0, 0));
  EXPECT_LT(ik.sigma_min(), 1e-12);
  EXPECT_NEAR(ik.lambda(), c.lambda_max, 1e-12);
  EXPECT_TRUE(ik.q_ref().allFinite());
  // |J^+| <= 1 / (2 lambda): a 1 mm request moves the joints at most 1e-3 / (2 * 0.02) rad.
  EXPECT_LE(ik.q_ref().norm(), 1e-3 / (2 * c.lambda_max) + 1e-12);
}

// Damping applies exactly when sigma_min(J) < epsilon: the step tests J J^T - epsilon^2 I for
// positive definiteness instead of computing eigenvalues, and sigma_min() evaluates them on demand.
// Around one posture, epsilon just above and just below J's smallest singular value (from an SVD).
TEST(DifferentialIk, DampingStartsExactlyBelowEpsilonAndSigmaMinIsTheSmallestSingularValue) {
  const RobotModel model(MakeLwrLikeArm());
  DifferentialIkConfig c = LwrIkConfig();
  const Eigen::Matrix<double, 3, Eigen::Dynamic> J = model.PointJacobian(c.q_home, c.link_index, c.p_LP);
  const double sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
  ASSERT_GT(sigma, 0.05);
  for (double factor : {1.0 + 1e-6, 1.0 - 1e-6, 0.5, 2.0}) {
    c.epsilon = factor * sigma;
    DifferentialIk ik(model, c);
    const Eigen::Vector3d p0 = model.PointPosition(c.q_home, c.link_index, c.p_LP);
    ASSERT_EQ(ik.Step(p0 + Eigen::Vector3d(1e-4, -2e-4, 1e-4)), IkStatus::kOk);
    EXPECT_NEAR(ik.sigma_min(), sigma, 1e-12) << factor;  // of J at the step's start (q_home)
    if (factor > 1.0) {
      const double r = sigma / c.epsilon;
      EXPECT_NEAR(ik.lambda(), c.lambda_max * std::sqrt(1.0 - r * r), 1e-9) << factor;
      EXPECT_GT(ik.lambda(), 0.0) << factor;
    } else {
      EXPECT_EQ(ik.lambda(), 0.0) << factor;
    }
  }
}

TEST(DifferentialIk, NonFiniteInputLeavesTheReference) {
  const RobotModel model(MakeSpatialArm3());
  DifferentialIkConfig c;
  c.link_index = 3;
  c.q_home = Eigen::Vector3d(0.2, 0.4, 1.0);
  DifferentialIk ik(model, c);
  const Eigen::VectorXd before = ik.q_ref();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ik.Step(Eigen::Vector3d(nan, 0, 0)), IkStatus::kNonFiniteInput);
  EXPECT_EQ(ik.Step(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0, nan, 0)), IkStatus::kNonFiniteInput);
  EXPECT_EQ(ik.q_ref(), before);
}

TEST(DifferentialIk, ValidationNamesTheField) {
  const RobotModel model(MakeSpatialArm3());
  DifferentialIkConfig c;
  c.link_index = 3;
  c.k_ik = 2000;  // k_ik * dt = 2 > 1
  EXPECT_NE(ValidateDifferentialIkConfig(c, model).find("k_ik = 2000"), std::string::npos);
  c.k_ik = 500;
  c.link_index = 9;
  EXPECT_NE(ValidateDifferentialIkConfig(c, model).find("link_index = 9"), std::string::npos);
  c.link_index = 3;
  c.q_home = Eigen::VectorXd::Zero(5);
  EXPECT_NE(ValidateDifferentialIkConfig(c, model).find("q_home has 5 entries"), std::string::npos);
  EXPECT_THROW(DifferentialIk(model, c), std::invalid_argument);
}

}  // namespace
}  // namespace refshape::sim
