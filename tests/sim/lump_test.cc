// LumpFixedLinks keeps the dynamics and the kept frames of the robot exactly (the controller's model
// of the shipped robot is built from the lumped description).
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace refshape::sim
