// LumpFixedLinks keeps the dynamics and the kept frames of the robot exactly (the controller's model
// of the shipped robot is built from the lumped description).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "refshape/sim/robot_description.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/urdf_loader.h"

namespace refshape::sim {
namespace {

TEST(LumpFixedLinks, ShippedRobotHasTheSameGravityMassMatrixAndFrames) {
  const std::filesystem::path root = REFSHAPE_SOURCE_DIR;
  const RobotProfile p = LoadRobotProfile(root / "robots" / "lwr4plus_shadow_lite" / "profile.yaml");
  RobotDescription full = LoadRobotDescription(p.urdf);
  FreezeJoints(full, p.frozen_joints);
  const RobotDescription lumped = LumpFixedLinks(full, {p.controlled_link});
  ASSERT_LT(lumped.links.size(), full.links.size() / 2);  // the frozen hand is gone...
  ASSERT_EQ(lumped.MovableJoints().size(), full.MovableJoints().size());  // ...the arm is not
  double mass_full = 0, mass_lumped = 0;
  for (const Link& l : full.links) mass_full += l.inertial.mass;
  for (const Link& l : lumped.links) mass_lumped += l.inertial.mass;
  EXPECT_NEAR(mass_lumped, mass_full, 1e-12);

  RobotModelOptions o;
  o.X_WB = p.X_WB;
  const RobotModel a(full, o), b(lumped, o);
  const int la = full.LinkIndex(p.controlled_link), lb = lumped.LinkIndex(p.controlled_link);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(a.num_dofs());
    for (int i = 0; i < q.size(); ++i) q[i] = u(rng);
    EXPECT_LT((a.Gravity(q) - b.Gravity(q)).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((a.MassMatrix(q) - b.MassMatrix(q)).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((a.PointPosition(q, la, p.controlled_offset) - b.PointPosition(q, lb, p.controlled_offset)).norm(), 1e-12);
    EXPECT_LT((a.PointJacobian(q, la, p.controlled_offset) - b.PointJacobian(q, lb, p.controlled_offset))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);
  }
}

// The controller's model of the shipped robot is the lumped chain, so its per-tick queries are the
// fixed-size passes: against KDL's tree solvers on the same dynamics (the lumped description plus a
// massless fixed leaf, which makes it a tree) over random states, to 1e-12 relative.
TEST(LumpFixedLinks, ShippedLumpedModelsFixedSizePassesEqualKdlsTreeSolvers) {
  const std::filesystem::path root = REFSHAPE_SOURCE_DIR;
  const RobotProfile p = LoadRobotProfile(root / "robots" / "lwr4plus_shadow_lite" / "profile.yaml");
  RobotDescription full = LoadRobotDescription(p.urdf);
  FreezeJoints(full, p.frozen_joints);
  const RobotDescription lumped = LumpFixedLinks(full, {p.controlled_link});
  RobotDescription tree = lumped;
  Link leaf;
  leaf.name = "test_leaf";
  leaf.parent_joint = static_cast<int>(tree.joints.size());
  Joint weld;
  weld.name = "test_leaf_joint";
  weld.type = JointType::kFixed;
  weld.parent_link = 1;
  weld.child_link = static_cast<int>(tree.links.size());
  weld.X_PJ = Eigen::Isometry3d::Identity();
  weld.X_PJ.translation() = Eigen::Vector3d(0.01, 0.0, 0.02);
  tree.links.push_back(leaf);
  tree.joints.push_back(weld);
  RobotModelOptions o;
  o.X_WB = p.X_WB;
  const RobotModel a(lumped, o), b(tree, o);
  const int n = a.num_dofs(), tip = lumped.LinkIndex(p.controlled_link);
  ASSERT_EQ(b.num_dofs(), n);
  auto relative = [](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    return (x - y).cwiseAbs().maxCoeff() / std::max(1.0, y.cwiseAbs().maxCoeff());
  };
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) {
      q[i] = 2.5 * u(rng);
      qd[i] = 2.0 * u(rng);
      qdd[i] = 20.0 * u(rng);
    }
    Eigen::VectorXd ta(n), tb(n), ba(n), bb(n);
    a.InverseDynamicsAndBias(q, qd, qdd, ta, ba);
    b.InverseDynamicsAndBias(q, qd, qdd, tb, bb);
    Eigen::Vector3d pa, pb;
    Eigen::Matrix<double, 3, Eigen::Dynamic> Ja(3, n), Jb(3, n);
    a.PointPositionAndJacobian(q, tip, p.controlled_offset, &pa, Ja);
    b.PointPositionAndJacobian(q, tip, p.controlled_offset, &pb, Jb);
    const double e = std::max({relative(ta, tb), relative(ba, bb), relative(pa, pb), relative(Ja, Jb)});
    worst = std::max(worst, e);
    EXPECT_LT(e, 1e-12) << "trial " << trial;
  }
  std::printf("shipped lumped model: largest relative difference to KDL %.2e\n", worst);
}

}  // namespace
}  // namespace refshape::sim
