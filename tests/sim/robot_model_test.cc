// RobotModel (KDL) against independent references: a hand-composed forward kinematics, finite
// differences of its own point positions, the gradient of the potential energy, the analytic planar
// formulas and the kinetic-energy form of the joint-space inertia.
#include "refshape/sim/robot_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>

#include "model_test_robots.h"

namespace refshape::sim {
namespace {

using testing::MakeBranchedTree;
using testing::MakeLwrLikeArm;
using testing::MakePlanarArm;
using testing::PlanarArm;
using testing::Pose;
using testing::PotentialEnergy;
using testing::ReferenceLinkPoses;

Eigen::VectorXd RandomQ(int n, std::mt19937_64& rng, double range = 1.2) {
  std::uniform_real_distribution<double> u(-range, range);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q(i) = u(rng);
  return q;
}

// The non-trivial base pose used throughout (rotated about a skew axis, lifted).
Eigen::Isometry3d SkewBase() { return Pose({0.3, -0.2, 0.8}, {0.4, -0.25, 1.1}); }

struct Case {
  const char* name;
  RobotDescription description;
  Eigen::Isometry3d X_WB;
};

std::vector<Case> Cases() {
  return {{"planar3", MakePlanarArm({{0.5, 0.4, 0.3}, {0.2, 0.25, 0.1}, {3.0, 2.0, 1.0}}),
           Eigen::Isometry3d::Identity()},
          {"tree", MakeBranchedTree(), SkewBase()},
          {"lwr", MakeLwrLikeArm(), SkewBase()}};
}

TEST(RobotModel, CountsDofsAndLimits) {
  const RobotModel tree(MakeBranchedTree());
  EXPECT_EQ(tree.num_dofs(), 5);  // j0, j1, j2, j3, j5; j4 and j6 are fixed
  EXPECT_EQ(tree.num_links(), 8);
  EXPECT_EQ(tree.dof_name(4), "j5");
  EXPECT_EQ(tree.dof_joint(4), 5);
  EXPECT_TRUE(std::isinf(tree.lower_limits()(3)));  // continuous j3
  EXPECT_DOUBLE_EQ(tree.upper_limits()(2), 0.2);    // prismatic j2
  const RobotModel lwr(MakeLwrLikeArm());
  EXPECT_EQ(lwr.num_dofs(), 7);
  EXPECT_DOUBLE_EQ(lwr.effort_limits()(0), 176.0);
  EXPECT_DOUBLE_EQ(lwr.velocity_limits()(6), 3.211);
}

TEST(RobotModel, ForwardKinematicsMatchesIndependentComposition) {
  std::mt19937_64 rng(11);
  for (const Case& c : Cases()) {
    RobotModelOptions options;
    options.X_WB = c.X_WB;
    const RobotModel model(c.description, options);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = RandomQ(model.num_dofs(), rng);
      const auto X_ref = ReferenceLinkPoses(c.description, q, c.X_WB);
      for (int l = 0; l < model.num_links(); ++l) {
        const Eigen::Isometry3d X = model.LinkPose(q, l);
        EXPECT_LT((X.matrix() - X_ref[l].matrix()).cwiseAbs().maxCoeff(), 1e-12)
            << c.name << " link " << l;
      }
    }
  }
}

TEST(RobotModel, LwrFlangeHeightAtZero) {
  // docs/models.md: the flange is 1.1785 m above the base at q = 0 (sum of the joint offsets).
  const RobotModel model(MakeLwrLikeArm());
  const Eigen::Vector3d p = model.PointPosition(Eigen::VectorXd::Zero(7), 7, Eigen::Vector3d::Zero());
  EXPECT_NEAR(p.z(), 1.1785, 1e-12);
  EXPECT_NEAR(p.head<2>().norm(), 0.0, 1e-15);
}

TEST(RobotModel, PointJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(12);
  const Eigen::Vector3d p_LP(0.03, -0.07, 0.11);
  for (const Case& c : Cases()) {
    RobotModelOptions options;
    options.X_WB = c.X_WB;
    const RobotModel model(c.description, options);
    const int n = model.num_dofs();
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = RandomQ(n, rng, 0.15);  // keeps the prismatic joint in range
      for (int l = 0; l < model.num_links(); ++l) {
        const Eigen::Matrix<double, 3, Eigen::Dynamic> J = model.PointJacobian(q, l, p_LP);
        Eigen::Vector3d p;
        Eigen::Matrix<double, 3, Eigen::Dynamic> J2(3, n);
        model.PointPositionAndJacobian(q, l, p_LP, &p, J2);
        EXPECT_EQ(J, J2);
        EXPECT_LT((p - model.PointPosition(q, l, p_LP)).norm(), 1e-15);
        const double h = 1e-6;
        for (int k = 0; k < n; ++k) {
          Eigen::VectorXd qp = q, qm = q;
          qp(k) += h;
          qm(k) -= h;
          const Eigen::Vector3d d =
              (model.PointPosition(qp, l, p_LP) - model.PointPosition(qm, l, p_LP)) / (2 * h);
          EXPECT_LT((J.col(k) - d).norm(), 1e-7) << c.name << " link " << l << " dof " << k;
        }
      }
    }
  }
}

TEST(RobotModel, PlanarJacobianMatchesAnalyticFormula) {
  const PlanarArm arm{{0.5, 0.4, 0.3}, {0.2, 0.25, 0.1}, {3.0, 2.0, 1.0}};
  const RobotModel model(MakePlanarArm(arm));
  const Eigen::Vector3d q(0.4, -0.9, 1.3);
  const Eigen::Vector3d p_LP(arm.length[2], 0, 0);  // the tip
  const Eigen::Matrix<double, 3, Eigen::Dynamic> J = model.PointJacobian(q, 3, p_LP);
  double phi[3] = {q(0), q(0) + q(1), q(0) + q(1) + q(2)};
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d expected = Eigen::Vector3d::Zero();
    for (int j = k; j < 3; ++j) expected += arm.length[j] * Eigen::Vector3d(-std::sin(phi[j]), 0, std::cos(phi[j]));
    EXPECT_LT((J.col(k) - expected).norm(), 1e-14) << k;
  }
}

TEST(RobotModel, GravityIsTheGradientOfThePotentialEnergy) {
  std::mt19937_64 rng(13);
  for (const Case& c : Cases()) {
    RobotModelOptions options;
    options.X_WB = c.X_WB;
    options.gravity_W = Eigen::Vector3d(0.3, -0.5, -9.81);  // not along any base axis
    const RobotModel model(c.description, options);
    const int n = model.num_dofs();
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = RandomQ(n, rng, 0.15);
      const Eigen::VectorXd G = model.Gravity(q);
      const double h = 1e-5;
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp(k) += h;
        qm(k) -= h;
        const double dU = (PotentialEnergy(c.description, qp, c.X_WB, options.gravity_W) -
                           PotentialEnergy(c.description, qm, c.X_WB, options.gravity_W)) /
                          (2 * h);
        EXPECT_NEAR(G(k), dU, 1e-6) << c.name << " dof " << k;
      }
    }
  }
}

TEST(RobotModel, GravityMatchesTwoLinkPlanarFormula) {
  // G1 = (m1 c1 + m2 l1) g cos q1 + m2 c2 g cos(q1 + q2),  G2 = m2 c2 g cos(q1 + q2)
  const double l1 = 0.6, c1 = 0.25, c2 = 0.2, m1 = 4.0, m2 = 2.5, g = 9.81;
  const RobotModel model(MakePlanarArm({{l1, 0.5}, {c1, c2}, {m1, m2}}));
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.7, -1.1),
                                  Eigen::Vector2d(-2.0, 2.5), Eigen::Vector2d(1.5707963, 0.3)}) {
    const Eigen::VectorXd G = model.Gravity(q);
    EXPECT_NEAR(G(0), (m1 * c1 + m2 * l1) * g * std::cos(q(0)) + m2 * c2 * g * std::cos(q(0) + q(1)), 1e-12);
    EXPECT_NEAR(G(1), m2 * c2 * g * std::cos(q(0) + q(1)), 1e-12);
  }
}

TEST(RobotModel, FixedBranchCountsInGravity) {
  // Freezing j5 of the tree at q5 = 0.4 must give the same gravity on the remaining joints as the
  // full model at q5 = 0.4: the frozen branch still hangs on joint j0 / j1.
  const RobotDescription full = MakeBranchedTree();
  const RobotDescription frozen = testing::FreezeForTest(full, "j5", 0.4);
  RobotModelOptions tilted;  // so that j0's axis is not vertical and the branch loads it
  tilted.X_WB = SkewBase();
  const RobotModel m_full(full, tilted), m_frozen(frozen, tilted);
  ASSERT_EQ(m_frozen.num_dofs(), 4);
  Eigen::VectorXd q_full(5);
  q_full << 0.3, -0.6, 0.05, 1.2, 0.4;
  const Eigen::VectorXd q_frozen = q_full.head(4);
  const Eigen::VectorXd G_full = m_full.Gravity(q_full);
  const Eigen::VectorXd G_frozen = m_frozen.Gravity(q_frozen);
  EXPECT_LT((G_full.head(4) - G_frozen).cwiseAbs().maxCoeff(), 1e-12);
  for (int l = 0; l < 8; ++l) {
    EXPECT_LT((m_full.LinkPose(q_full, l).matrix() - m_frozen.LinkPose(q_frozen, l).matrix())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-14);
  }
  // And removing the branch's mass changes G(j0) noticeably (it is not negligible in the test).
  RobotDescription light = frozen;
  light.links[5].inertial.mass = light.links[6].inertial.mass = light.links[7].inertial.mass = 0.0;
  EXPECT_GT(std::abs(RobotModel(light, tilted).Gravity(q_frozen)(0) - G_frozen(0)), 0.1);
}

TEST(RobotModel, MassMatrixIsTheKineticEnergyForm) {
  // H = sum_i m_i Jv_i^T Jv_i + Jw_i^T I_Wi Jw_i, with the COM and angular-velocity Jacobians taken
  // by finite differences of the independent FK.
  std::mt19937_64 rng(14);
  for (const Case& c : Cases()) {
    RobotModelOptions options;
    options.X_WB = c.X_WB;
    const RobotModel model(c.description, options);
    const int n = model.num_dofs();
    const Eigen::VectorXd q = RandomQ(n, rng, 0.15);
    const Eigen::MatrixXd H = model.MassMatrix(q);
    Eigen::MatrixXd H_ref = Eigen::MatrixXd::Zero(n, n);
    const double h = 1e-6;
    std::vector<std::vector<Eigen::Isometry3d>> Xp(n), Xm(n);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      Xp[k] = ReferenceLinkPoses(c.description, qp, c.X_WB);
      Xm[k] = ReferenceLinkPoses(c.description, qm, c.X_WB);
    }
    const auto X = ReferenceLinkPoses(c.description, q, c.X_WB);
    for (std::size_t i = 0; i < c.description.links.size(); ++i) {
      const Inertial& in = c.description.links[i].inertial;
      Eigen::MatrixXd Jv(3, n), Jw(3, n);
      for (int k = 0; k < n; ++k) {
        const Eigen::Isometry3d X_LC = in.origin;
        Jv.col(k) = ((Xp[k][i] * X_LC).translation() - (Xm[k][i] * X_LC).translation()) / (2 * h);
        const Eigen::Matrix3d dR = (Xp[k][i].linear() - Xm[k][i].linear()) / (2 * h);
        const Eigen::Matrix3d W = dR * X[i].linear().transpose();  // skew(omega)
        Jw.col(k) = Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0));
      }
      const Eigen::Matrix3d R_WC = X[i].linear() * in.origin.linear();
      const Eigen::Matrix3d I_W = R_WC * in.inertia * R_WC.transpose();
      H_ref += in.mass * Jv.transpose() * Jv + Jw.transpose() * I_W * Jw;
    }
    EXPECT_LT((H - H_ref).cwiseAbs().maxCoeff(), 1e-7) << c.name;
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12) << c.name;
  }
}

TEST(RobotModel, InverseDynamicsAtRestIsGravity) {
  const RobotModel model(MakeLwrLikeArm());
  Eigen::VectorXd q(7), zero = Eigen::VectorXd::Zero(7), qdd(7), tau(7);
  q << 0.1, 0.5, -0.3, -1.2, 0.4, 0.8, -0.2;
  model.InverseDynamics(q, zero, zero, tau);
  EXPECT_LT((tau - model.Gravity(q)).cwiseAbs().maxCoeff(), 1e-14);
  qdd << 1, -2, 0.5, 0.3, -1, 2, 0.7;
  model.InverseDynamics(q, zero, qdd, tau);
  EXPECT_LT((tau - model.Gravity(q) - model.MassMatrix(q) * qdd).cwiseAbs().maxCoeff(), 1e-12);
}

// On a chain (the lumped arm) the model runs its own one-pass Newton-Euler and FK + Jacobian
// (robot_model.cc ChainRne, ChainFrameAndJacobian); on a tree KDL's tree solvers. A massless fixed
// leaf hung on link 3 makes the same arm a tree without changing its dynamics (the leaf's wrench is
// exactly zero), so the two Newton-Euler paths must agree bit for bit; the kinematics to round-off
// (KDL's tree Jacobian composes differently; the chain pass equals KDL's chain solvers, which the
// byte-identical timeseries.csv of the shipped runs against the previous build shows).
// A chain with everything the fixed-size passes distinguish: skew revolute and prismatic axes,
// rotated joint frames, a fixed segment with mass mid-chain, off-diagonal inertias about rotated,
// offset centres of mass, a continuous joint and a massless fixed tool.
RobotDescription MakeMixedChain() {
  using testing::MakeJoint;
  using testing::MakeLink;
  Eigen::Matrix3d inertia;
  inertia << 0.02, 0.003, -0.001, 0.003, 0.015, 0.002, -0.001, 0.002, 0.01;
  RobotDescription d;
  d.name = "mixed_chain";
  d.links.push_back(MakeLink("base", -1, 2.0, Eigen::Vector3d(0, 0, 0.05)));
  d.links.push_back(MakeLink("l1", 0, 1.7, {0.02, -0.01, 0.12}, inertia, {0.1, 0.2, -0.3}));
  d.joints.push_back(MakeJoint("r1", JointType::kRevolute, 0, 1, Pose({0, 0, 0.1}, {0.1, -0.2, 0.3}),
                               Eigen::Vector3d(0.2, -0.3, 0.9)));
  d.links.push_back(MakeLink("l2", 1, 1.1, {-0.03, 0.04, 0.06}, 0.7 * inertia, {-0.4, 0.0, 0.2}));
  d.joints.push_back(MakeJoint("p2", JointType::kPrismatic, 1, 2, Pose({0.05, 0.0, 0.2}, {0.0, 0.5, 0.0}),
                               Eigen::Vector3d(0.6, 0.0, 0.8), -0.3, 0.3));
  d.links.push_back(MakeLink("l3_fixed", 2, 0.6, {0.01, 0.02, 0.03}, 0.4 * inertia));
  d.joints.push_back(MakeJoint("f3", JointType::kFixed, 2, 3, Pose({0.0, 0.1, 0.15}, {0.3, 0.0, -0.6}),
                               Eigen::Vector3d::UnitZ()));
  d.links.push_back(MakeLink("l4", 3, 0.9, {0.0, -0.02, 0.08}, 0.5 * inertia, {0.0, 0.3, 0.0}));
  d.joints.push_back(MakeJoint("r4", JointType::kRevolute, 3, 4, Pose({0.0, 0.0, 0.18}, {-0.2, 0.1, 0.0}),
                               -Eigen::Vector3d::UnitY()));
  d.links.push_back(MakeLink("l5", 4, 0.4, {0.01, 0.0, 0.04}, 0.2 * inertia));
  d.joints.push_back(MakeJoint("c5", JointType::kContinuous, 4, 5, Pose({0.0, 0.03, 0.12}),
                               Eigen::Vector3d(1.0, 1.0, 0.0)));
  d.links.push_back(MakeLink("tool", 5, 0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()));
  d.joints.push_back(MakeJoint("tool_joint", JointType::kFixed, 5, 6, Pose({0.0, 0.0, 0.07}, {0.0, 0.0, 0.4}),
                               Eigen::Vector3d::UnitZ()));
  return d;
}

// The chain plus a massless fixed leaf on its first moving link: a tree, so that RobotModel uses
// KDL's tree solvers (FK, Jacobian, RNE) on the same dynamics. That is the reference.
RobotDescription WithLeaf(const RobotDescription& chain) {
  RobotDescription tree = chain;
  const int leaf = static_cast<int>(tree.links.size());
  tree.links.push_back(testing::MakeLink("leaf", static_cast<int>(tree.joints.size()), 0.0, Eigen::Vector3d::Zero(),
                                         Eigen::Matrix3d::Zero()));
  tree.joints.push_back(testing::MakeJoint("leaf_joint", JointType::kFixed, 1, leaf, Pose({0.02, 0.0, 0.05}),
                                           Eigen::Vector3d::UnitZ()));
  return tree;
}

// Largest |a - b| over the largest |b| (or 1 if all |b| < 1): the tolerance of the comparisons below
// is relative to the size of the quantity, not per entry (an entry near 0 has no relative accuracy).
double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// The fixed-size chain passes (a) against KDL's tree solvers (b) over random states: tau, the bias,
// link poses, point positions and Jacobians on every link, to kRelTol. Returns the largest relative
// differences seen (tau/bias, kinematics) for the caller to print.
constexpr double kRelTol = 1e-12;
std::pair<double, double> ExpectChainEqualsKdl(const RobotDescription& chain, const RobotModelOptions& options,
                                               int trials, unsigned seed) {
  const RobotModel a(chain, options), b(WithLeaf(chain), options);
  const int n = a.num_dofs();
  EXPECT_EQ(b.num_dofs(), n);
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d p_LP(0.01, -0.02, 0.03);
  double worst_dynamics = 0.0, worst_kinematics = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = RandomQ(n, rng, 2.5), qd = RandomQ(n, rng, 3.0), qdd = RandomQ(n, rng, 20.0);
    Eigen::VectorXd ta(n), tb(n), ba(n), bb(n), t2(n);
    a.InverseDynamicsAndBias(q, qd, qdd, ta, ba);
    b.InverseDynamicsAndBias(q, qd, qdd, tb, bb);
    const double e = std::max(RelativeError(ta, tb), RelativeError(ba, bb));
    worst_dynamics = std::max(worst_dynamics, e);
    EXPECT_LT(e, kRelTol) << chain.name << " trial " << trial;
    a.InverseDynamics(q, qd, qdd, t2);
    EXPECT_EQ(t2, ta);  // the pair equals the single call, bit for bit
    a.InverseDynamics(q, qd, Eigen::VectorXd::Zero(n), t2);
    EXPECT_EQ(t2, ba);
    // Not a tautology of the pair: the bias is the velocity product plus gravity, tau adds H qdd.
    EXPECT_LT(RelativeError(ta - ba, a.MassMatrix(q) * qdd), kRelTol) << chain.name << " trial " << trial;
    for (int link = 1; link < a.num_links(); ++link) {
      Eigen::Vector3d pa, pb;
      Eigen::Matrix<double, 3, Eigen::Dynamic> Ja(3, n), Jb(3, n);
      a.PointPositionAndJacobian(q, link, p_LP, &pa, Ja);
      b.PointPositionAndJacobian(q, link, p_LP, &pb, Jb);
      const double k = std::max({RelativeError(pa, pb), RelativeError(Ja, Jb),
                                 RelativeError(a.LinkPose(q, link).matrix(), b.LinkPose(q, link).matrix())});
      worst_kinematics = std::max(worst_kinematics, k);
      EXPECT_LT(k, kRelTol) << chain.name << " trial " << trial << " link " << link;
      EXPECT_EQ(pa, a.PointPosition(q, link, p_LP)) << trial << " link " << link;  // one FK, bit for bit
      EXPECT_EQ(Ja, a.PointJacobian(q, link, p_LP)) << trial << " link " << link;
    }
  }
  return {worst_dynamics, worst_kinematics};
}

TEST(RobotModel, FixedSizeChainPassesEqualKdlsTreeSolvers) {
  RobotModelOptions options;
  options.X_WB = SkewBase();
  options.gravity_W = Eigen::Vector3d(0.3, -0.2, -9.7);
  for (const RobotDescription& d : {MakeLwrLikeArm(), MakeMixedChain()}) {
    const auto [dynamics, kinematics] = ExpectChainEqualsKdl(d, options, 300, 1414);
    std::printf("%s: largest relative difference to KDL: dynamics %.2e, kinematics %.2e\n", d.name.c_str(),
                dynamics, kinematics);
  }
}

TEST(RobotModel, FixedSizeChainPassesEqualKdlsTreeSolversWithMismatchAndNewBase) {
  RobotModelOptions options;
  options.mismatch.mass_scale = 1.3;
  PayloadMass payload;
  payload.link = "link7";
  payload.mass = 0.8;
  payload.p_LC = Eigen::Vector3d(0.01, 0.02, 0.07);
  payload.I_C = Eigen::Vector3d(1e-3, 2e-3, 1.5e-3).asDiagonal();
  options.mismatch.payloads = {payload};
  ExpectChainEqualsKdl(MakeLwrLikeArm(), options, 100, 7);
  // SetBasePose / SetGravity rebuild the chain's constants: still KDL's results after them.
  RobotModel a(MakeLwrLikeArm()), b(WithLeaf(MakeLwrLikeArm()));
  for (RobotModel* m : {&a, &b}) {
    m->SetBasePose(SkewBase());
    m->SetGravity(Eigen::Vector3d(1.0, 0.0, -9.0));
  }
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = RandomQ(7, rng), qd = RandomQ(7, rng, 2.0), qdd = RandomQ(7, rng, 5.0);
    Eigen::VectorXd ta(7), tb(7);
    a.InverseDynamics(q, qd, qdd, ta);
    b.InverseDynamics(q, qd, qdd, tb);
    EXPECT_LT(RelativeError(ta, tb), kRelTol) << trial;
    EXPECT_LT(RelativeError(a.LinkPose(q, 7).matrix(), b.LinkPose(q, 7).matrix()), kRelTol) << trial;
  }
}

TEST(RobotModel, MassScaleAndPayloadMismatch) {
  const RobotDescription d = MakeLwrLikeArm();
  Eigen::VectorXd q(7);
  q << 0.2, 0.7, 0.1, -1.0, 0.3, 0.9, 0.0;
  const RobotModel nominal(d);
  RobotModelOptions scaled_options;
  scaled_options.mismatch.mass_scale = 1.3;
  const RobotModel scaled(d, scaled_options);
  // Gravity is linear in the masses (the base link's mass never enters G).
  EXPECT_LT((scaled.Gravity(q) - 1.3 * nominal.Gravity(q)).cwiseAbs().maxCoeff(), 1e-12);

  RobotModelOptions payload_options;
  const Eigen::Vector3d p_LC(0.0, 0.02, 0.07);
  payload_options.mismatch.payloads.push_back({"tool", 2.0, p_LC, Eigen::Matrix3d::Zero()});
  const RobotModel loaded(d, payload_options);
  // A point mass m at C adds -J_C^T (m g_W) to G.
  const Eigen::Matrix<double, 3, Eigen::Dynamic> J_C = nominal.PointJacobian(q, 8, p_LC);
  const Eigen::VectorXd expected = nominal.Gravity(q) - J_C.transpose() * (2.0 * Eigen::Vector3d(0, 0, -9.81));
  EXPECT_LT((loaded.Gravity(q) - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RobotModel, SetBasePoseAndGravity) {
  const RobotDescription d = MakeBranchedTree();
  RobotModel model(d);
  model.SetBasePose(SkewBase());
  model.SetGravity(Eigen::Vector3d(0, 0, -3.7));
  RobotModelOptions options;
  options.X_WB = SkewBase();
  options.gravity_W = Eigen::Vector3d(0, 0, -3.7);
  const RobotModel direct(d, options);
  Eigen::VectorXd q(5);
  q << 0.3, -0.2, 0.1, 0.5, -0.7;
  EXPECT_EQ(model.Gravity(q), direct.Gravity(q));
  EXPECT_EQ(model.LinkPose(q, 6).matrix(), direct.LinkPose(q, 6).matrix());
}

TEST(RobotModel, RejectsMalformedDescriptionsWithNamedErrors) {
  auto message = [](const RobotDescription& d, const RobotModelOptions& o = RobotModelOptions{}) {
    try {
      RobotModel m(d, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  RobotDescription d = MakeBranchedTree();
  d.links[3].inertial.mass = -1.0;
  EXPECT_NE(message(d).find("link 'l3' has mass -1"), std::string::npos) << message(d);
  d = MakeBranchedTree();
  d.joints[1].axis.setZero();
  EXPECT_NE(message(d).find("joint 'j1' has a zero"), std::string::npos) << message(d);
  d = MakeBranchedTree();
  d.joints[5].mimic_joint = "j0";
  EXPECT_NE(message(d).find("joint 'j5' mimics 'j0'"), std::string::npos) << message(d);
  d = MakeBranchedTree();
  d.joints[2].child_link = 5;
  EXPECT_NE(message(d).find("joint 'j2'"), std::string::npos) << message(d);
  RobotModelOptions o;
  o.mismatch.payloads.push_back({"nope", 1.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()});
  EXPECT_NE(message(MakeBranchedTree(), o).find("no link named 'nope'"), std::string::npos);
  o = RobotModelOptions{};
  o.mismatch.mass_scale = 0.0;
  EXPECT_NE(message(MakeBranchedTree(), o).find("mass_scale = 0"), std::string::npos);
}

}  // namespace
}  // namespace refshape::sim
