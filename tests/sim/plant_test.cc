// The Bullet plant against independent references: forward kinematics (COM-frame recipe), energy of
// an undamped pendulum, contact force and penetration at rest (series stiffness), friction, the
// forearm proxy's spring, and bit-identical repeat runs.
#include "refshape/sim/plant.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <map>
#include <memory>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>

#include "plant_test_util.h"
#include "refshape/io/input_error.h"
#include "refshape/sim/obstacle_motion.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/urdf_loader.h"

namespace refshape::sim {
namespace {

using testing::InertialXml;
using testing::WriteFile;

constexpr double kG = 9.81;

std::string RobotXml(const std::string& body) { return "<robot name=\"t\">\n" + body + "</robot>\n"; }

std::string Sphere(double r, const std::string& xyz = "0 0 0") {
  return "<collision><origin xyz=\"" + xyz + "\"/><geometry><sphere radius=\"" + std::to_string(r) +
         "\"/></geometry></collision>";
}

// A branched tree: off-diagonal inertias, COM offsets with rotations, tilted joint axes, a fixed
// branch, a massless tool frame, every joint type.
std::string BranchedUrdf() {
  return RobotXml(
      "<link name=\"base\">" +
      InertialXml(2.0, "0.01 -0.02 0.05", "0.1 0.2 0.3", "0.02 0.001 -0.002 0.03 0.0015 0.025") +
      "<collision><geometry><box size=\"0.2 0.2 0.1\"/></geometry></collision></link>\n"
      "<link name=\"l1\">" +
      InertialXml(1.5, "0.05 0.02 0.1", "0.5 0.1 -0.3", "0.012 -0.002 0.001 0.018 0.003 0.01") +
      "<collision><origin xyz=\"0 0 0.1\" rpy=\"0.3 0 0\"/><geometry><cylinder radius=\"0.03\" "
      "length=\"0.2\"/></geometry></collision></link>\n"
      "<link name=\"l2\">" +
      InertialXml(0.7, "-0.03 0.04 0.02", "-0.2 0.7 0.4", "0.004 0.0005 0.0003 0.005 -0.0004 0.003") +
      "</link>\n"
      "<link name=\"l3\">" +
      InertialXml(0.3, "0.0 0.01 0.03", "0.9 0 0", "0.001 0 0.0001 0.0012 0 0.0008") + "</link>\n" +
      "<link name=\"l4\">" +
      InertialXml(0.4, "0.02 0 -0.01", "0 0 1.2", "0.0011 0.0002 0 0.0009 0.0001 0.0013") +
      Sphere(0.02) + "</link>\n" + "<link name=\"l5\">" +
      InertialXml(0.2, "0 0 0.04", "0.3 -0.2 0.1", "0.0004 0.00005 0.00002 0.0005 0 0.0003") +
      Sphere(0.01, "0 0 0.08") + "</link>\n" +
      "<link name=\"tool\"/>\n"
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/>"
      "<origin xyz=\"0.1 0.05 0.3\" rpy=\"0.2 -0.4 0.7\"/><axis xyz=\"1 2 3\"/>"
      "<limit lower=\"-2\" upper=\"2\" effort=\"100\" velocity=\"2\"/></joint>\n"
      "<joint name=\"j2\" type=\"prismatic\"><parent link=\"l1\"/><child link=\"l2\"/>"
      "<origin xyz=\"0 0.1 0.2\" rpy=\"0.3 0.3 0\"/><axis xyz=\"0 1 1\"/>"
      "<limit lower=\"-0.2\" upper=\"0.3\" effort=\"100\" velocity=\"1\"/></joint>\n"
      "<joint name=\"j3\" type=\"fixed\"><parent link=\"l1\"/><child link=\"l3\"/>"
      "<origin xyz=\"0.05 -0.1 0.1\" rpy=\"1.0 0 0.5\"/></joint>\n"
      "<joint name=\"j4\" type=\"continuous\"><parent link=\"l3\"/><child link=\"l4\"/>"
      "<origin xyz=\"0 0 0.15\" rpy=\"0 0.6 0\"/><axis xyz=\"0 0 -1\"/></joint>\n"
      "<joint name=\"j5\" type=\"revolute\"><parent link=\"l2\"/><child link=\"l5\"/>"
      "<origin xyz=\"0.02 0 0.1\" rpy=\"-0.5 0.2 0\"/><axis xyz=\"1 0 0\"/>"
      "<limit lower=\"-1.5\" upper=\"1.5\" effort=\"10\" velocity=\"3\"/></joint>\n"
      "<joint name=\"jt\" type=\"fixed\"><parent link=\"l5\"/><child link=\"tool\"/>"
      "<origin xyz=\"0 0 0.09\" rpy=\"0 0 0.4\"/></joint>\n");
}

// The forearm these tests were written for: the plant's values before the plant and the scenario
// shared one ForearmConfig (mount damping 200 N s/m, a Kelvin-Voigt skin of 1e4 N/m and 50 N s/m).
ForearmConfig PlantTestForearm() {
  ForearmConfig f;
  f.tissue_model = TissueModel::kKelvinVoigt;
  f.mount_damping = 200.0;
  f.skin_stiffness = 1.0e4;
  f.skin_damping = 50.0;
  return f;
}

Eigen::Isometry3d SomeBasePose() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(-0.4, 0.25, 0.8);
  return X;
}

Eigen::VectorXd RandomQ(const RobotDescription& d, std::mt19937_64& rng) {
  const auto movable = d.MovableJoints();
  Eigen::VectorXd q(static_cast<Eigen::Index>(movable.size()));
  for (std::size_t k = 0; k < movable.size(); ++k) {
    const Joint& j = d.joints[movable[k]];
    const double lo = std::isfinite(j.lower) ? j.lower : -3.0;
    const double hi = std::isfinite(j.upper) ? j.upper : 3.0;
    q[static_cast<Eigen::Index>(k)] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  for (std::size_t k = 0; k < movable.size(); ++k) {  // mimic followers follow their leader
    const Joint& j = d.joints[movable[k]];
    if (j.mimic_joint.empty()) continue;
    const auto it = std::find(movable.begin(), movable.end(), d.JointIndex(j.mimic_joint));
    q[static_cast<Eigen::Index>(k)] =
        j.mimic_multiplier * q[static_cast<Eigen::Index>(it - movable.begin())] + j.mimic_offset;
  }
  return q;
}

// Max FK error of the plant against the independent chain over n random states.
void ExpectFkMatches(const RobotDescription& d, const Eigen::Isometry3d& X_WB, int n, double tol_m,
                     double tol_rad) {
  Plant plant(d, X_WB);
  std::mt19937_64 rng(42);
  double worst_p = 0, worst_r = 0;
  for (int trial = 0; trial < n; ++trial) {
    const Eigen::VectorXd q = RandomQ(d, rng);
    plant.SetState(q, Eigen::VectorXd::Zero(q.size()));
    EXPECT_EQ(plant.q(), q);
    const auto X_ref = testing::ForwardKinematics(d, X_WB, q);
    for (int i = 0; i < plant.num_links(); ++i) {
      worst_p = std::max(worst_p, testing::DistanceBetween(plant.LinkPose(i), X_ref[i]));
      worst_r = std::max(worst_r, testing::AngleBetween(plant.LinkPose(i), X_ref[i]));
    }
  }
  EXPECT_LT(worst_p, tol_m);
  EXPECT_LT(worst_r, tol_rad);
  std::cout << "[ measured ] FK worst error over " << n << " random q: " << worst_p << " m, "
            << worst_r << " rad (" << d.links.size() << " links)\n";
}

TEST(PlantKinematics, EveryLinkPoseMatchesIndependentChainOnBranchedTree) {
  const RobotDescription d = LoadRobotDescription(WriteFile("branched.urdf", BranchedUrdf()));
  ASSERT_EQ(d.links.size(), 7u);
  ExpectFkMatches(d, SomeBasePose(), 50, 1e-12, 1e-12);
}

TEST(PlantKinematics, PosesStayExactAfterSteppingWithZeroGravity) {
  // After Step the poses are read from the new state (not one step stale).
  const RobotDescription d = LoadRobotDescription(WriteFile("branched.urdf", BranchedUrdf()));
  PhysicsConfig cfg;
  cfg.gravity = 0.0;
  Plant plant(d, SomeBasePose(), cfg);
  Eigen::VectorXd qd(plant.num_dofs());
  qd << 0.3, -0.05, 0.8, -0.4;
  Eigen::VectorXd q(plant.num_dofs());
  q << 0.1, 0.05, 0.2, 0.3;
  plant.SetState(q, qd);
  for (int s = 0; s < 20; ++s) plant.Step();
  const auto X_ref = testing::ForwardKinematics(d, SomeBasePose(), plant.q());
  for (int i = 0; i < plant.num_links(); ++i) {
    EXPECT_LT(testing::DistanceBetween(plant.LinkPose(i), X_ref[i]), 1e-12) << i;
    EXPECT_LT(testing::AngleBetween(plant.LinkPose(i), X_ref[i]), 1e-12) << i;
  }
  EXPECT_GT((plant.q() - q).norm(), 1e-3);  // it did move
}

TEST(PlantKinematics, ShippedRobotIfPresent) {
  const std::filesystem::path urdf = std::filesystem::path(REFSHAPE_SOURCE_DIR) /
                                     "robots/lwr4plus_shadow_lite/lwr4plus_shadow_lite.urdf";
  if (!std::filesystem::exists(urdf))
    GTEST_SKIP() << urdf << " does not exist yet (the robots/ URDF has not landed)";
  ExpectFkMatches(LoadRobotDescription(urdf), Eigen::Isometry3d::Identity(), 50, 1e-12, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Pendulum: a rigid body with an off-diagonal inertia and an offset, rotated COM on one hinge.

constexpr double kPendulumMass = 1.3;
std::string PendulumUrdf() {
  return RobotXml("<link name=\"base\">" + InertialXml(1.0, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") +
               "</link>\n<link name=\"arm\">" +
               InertialXml(kPendulumMass, "0.3 0.02 0.05", "0.2 0.4 0.1",
                           "0.01 0.002 0.001 0.02 -0.001 0.015") +
               "</link>\n<joint name=\"hinge\" type=\"revolute\"><parent link=\"base\"/>"
               "<child link=\"arm\"/><origin xyz=\"0 0 1\" rpy=\"0 0 0\"/><axis xyz=\"0 1 0\"/>"
               "<limit lower=\"-10\" upper=\"10\" effort=\"1\" velocity=\"100\"/></joint>\n");
}

struct PendulumEnergy {
  double kinetic, potential;
};

PendulumEnergy Energy(const Plant& plant, const Inertial& in) {
  const Eigen::Isometry3d X_WL = plant.LinkPose(1);
  const Eigen::Isometry3d X_WC = X_WL * in.origin;
  const Eigen::Vector3d a_W = X_WL.linear() * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d r = X_WC.translation() - X_WL.translation();  // pivot -> COM
  const Eigen::Matrix3d I_W = X_WC.linear() * in.inertia * X_WC.linear().transpose() +
                              in.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  const double qd = plant.qd()[0];
  return {0.5 * qd * qd * a_W.dot(I_W * a_W), in.mass * kG * X_WC.translation().z()};
}

TEST(PlantDynamics, PendulumInitialAccelerationAndEnergyConservation) {
  const RobotDescription d = LoadRobotDescription(WriteFile("pendulum.urdf", PendulumUrdf()));
  const Inertial& in = d.links[1].inertial;
  Plant plant(d, Eigen::Isometry3d::Identity());
  plant.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));

  // Analytic q'' at rest: gravity torque about the hinge / inertia about the hinge.
  const Eigen::Isometry3d X_WC = plant.LinkPose(1) * in.origin;
  const Eigen::Vector3d r = X_WC.translation() - plant.LinkPose(1).translation();
  const Eigen::Vector3d a_W = Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d I_W = X_WC.linear() * in.inertia * X_WC.linear().transpose() +
                              in.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  const double qdd_ref = r.cross(Eigen::Vector3d(0, 0, -in.mass * kG)).dot(a_W) / a_W.dot(I_W * a_W);
  const PendulumEnergy e0 = Energy(plant, in);
  plant.Step();
  const double qdd = plant.qd()[0] / plant.config().dt;  // semi-implicit Euler: qd1 = dt q''(0)
  EXPECT_NEAR(qdd, qdd_ref, 1e-9 * std::abs(qdd_ref));

  // 1 s of free swing from horizontal: E = T + V stays at its initial value.
  double worst = 0;
  for (int s = 1; s < 1000; ++s) {
    plant.Step();
    const PendulumEnergy e = Energy(plant, in);
    worst = std::max(worst, std::abs(e.kinetic + e.potential - e0.kinetic - e0.potential));
  }
  const double scale = in.mass * kG * r.norm();  // energy scale of the swing [J]
  EXPECT_LT(worst / scale, 5e-3);
  EXPECT_GT(std::abs(plant.q()[0]), 0.5);  // it swung
  std::cout << "[ measured ] pendulum: q''(0) rel. error " << std::abs(qdd - qdd_ref) / std::abs(qdd_ref)
            << ", energy drift over 1 s " << worst / scale << " of m g r\n";
}

// ---------------------------------------------------------------------------------------------
// Contact: a fingertip sphere pressed onto a static box by a vertical prismatic joint.

constexpr double kTipMass = 0.05, kTipRadius = 0.01;
std::string SliderUrdf(bool with_tangential_joint) {
  const std::string base = "<link name=\"base\">" +
                           InertialXml(1.0, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") + "</link>\n";
  const std::string tip = "<link name=\"tip\">" +
                          InertialXml(kTipMass, "0 0 0", "0 0 0", "1e-5 0 0 1e-5 0 1e-5") +
                          Sphere(kTipRadius) + "</link>\n";
  const std::string lift =
      "<joint name=\"lift\" type=\"prismatic\"><parent link=\"base\"/><child link=\"" +
      std::string(with_tangential_joint ? "carriage" : "tip") +
      "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-0.5\" upper=\"0.5\" effort=\"100\" "
      "velocity=\"1\"/></joint>\n";
  if (!with_tangential_joint) return RobotXml(base + tip + lift);
  return RobotXml(base + "<link name=\"carriage\">" +
               InertialXml(kTipMass, "0 0 0", "0 0 0", "1e-5 0 0 1e-5 0 1e-5") + "</link>\n" + tip +
               lift +
               "<joint name=\"slide\" type=\"prismatic\"><parent link=\"carriage\"/><child "
               "link=\"tip\"/><axis xyz=\"1 0 0\"/><limit lower=\"-0.5\" upper=\"0.5\" "
               "effort=\"100\" velocity=\"1\"/></joint>\n");
}

// Base at z = 0.2; the box top is at 0.19 = the sphere's bottom at q = 0 (just touching).
struct PressRig {
  explicit PressRig(bool tangential, const ContactMaterial& tip, const ContactMaterial& box)
      : plant(LoadRobotDescription(WriteFile(tangential ? "slider2.urdf" : "slider.urdf",
                                             SliderUrdf(tangential))),
              Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.2))) {
    tip_link = plant.description().LinkIndex("tip");
    plant.SetLinkContactMaterial(tip_link, tip);
    Eigen::Isometry3d X_WO(Eigen::Translation3d(0, 0, 0.19 - 0.05));
    box_id = plant.AddStaticBox(X_WO, Eigen::Vector3d(0.3, 0.3, 0.1), box);
    plant.SetState(Eigen::VectorXd::Zero(plant.num_dofs()), Eigen::VectorXd::Zero(plant.num_dofs()));
  }
  // Holds the joint forces for n steps and returns the mean reading over the last 100.
  ContactReading Hold(const Eigen::VectorXd& tau, int n) {
    ContactReading mean;
    for (int s = 0; s < n; ++s) {
      EXPECT_TRUE(plant.SetJointTorques(tau));
      plant.Step();
      if (s >= n - 100) mean.F_W += plant.LinkContact(tip_link).F_W / 100.0;
    }
    mean.penetration = plant.LinkContact(tip_link).penetration;
    mean.in_contact = plant.LinkContact(tip_link).in_contact;
    mean.n_W = plant.LinkContact(tip_link).n_W;
    return mean;
  }
  Plant plant;
  int tip_link = -1, box_id = -1;
};

const ContactMaterial kWood{5.0e5, 200.0, 0.7};

double Series(double k1, double k2) { return 1.0 / (1.0 / k1 + 1.0 / k2); }

TEST(PlantContact, PressedSensorReadsAppliedForcePlusWeightAndDepthIsFOverK) {
  PressRig rig(false, OptoForceDomeMaterial(), kWood);
  const double F = 5.0;
  const ContactReading r = rig.Hold(Eigen::VectorXd::Constant(1, -F), 1000);
  const double N = F + kTipMass * kG;
  EXPECT_TRUE(r.in_contact);
  EXPECT_NEAR(r.F_W.z(), N, 0.01 * N);  // +z: AWAY from the box, onto the robot
  EXPECT_LT(r.F_W.head<2>().norm(), 1e-6 * N);
  EXPECT_NEAR(r.n_W.z(), 1.0, 1e-9);
  const double k = Series(2.0e4, kWood.stiffness);
  EXPECT_NEAR(r.penetration, N / k, 0.05 * N / k);
  EXPECT_NEAR(-rig.plant.q()[0], r.penetration, 1e-6);  // depth agrees with the kinematics
  // The box feels the opposite force.
  EXPECT_NEAR((rig.plant.ObstacleContact(rig.box_id).F_W + r.F_W).norm(), 0.0, 1e-9 * N);
  std::cout << "[ measured ] dome on wood, F = " << N << " N: reading " << r.F_W.z()
            << " N (rel. error " << (r.F_W.z() - N) / N << "), depth " << r.penetration
            << " m vs F/k_series " << N / k << " m (rel. error " << (r.penetration - N / k) / (N / k)
            << ")\n";
}

TEST(PlantContact, StiffnessCombinesInSeries) {
  // Dome on a box as soft as the dome: k_eff = 1/(1/k1 + 1/k2) = k/2, twice the depth of a rigid box.
  const double F = 4.0, N = F + kTipMass * kG;
  PressRig soft(false, OptoForceDomeMaterial(), ContactMaterial{2.0e4, 20.0, 0.7});
  const ContactReading r_soft = soft.Hold(Eigen::VectorXd::Constant(1, -F), 1000);
  PressRig rigid(false, OptoForceDomeMaterial(), ContactMaterial{});  // rigid box
  const ContactReading r_rigid = rigid.Hold(Eigen::VectorXd::Constant(1, -F), 1000);
  PressRig wood(false, OptoForceDomeMaterial(), kWood);
  const ContactReading r_wood = wood.Hold(Eigen::VectorXd::Constant(1, -F), 1000);
  EXPECT_NEAR(r_soft.penetration, N / Series(2e4, 2e4), 0.01 * N / Series(2e4, 2e4));
  EXPECT_NEAR(r_rigid.penetration, N / 2e4, 0.01 * N / 2e4);
  EXPECT_NEAR(r_wood.penetration, N / Series(2e4, 5e5), 0.01 * N / Series(2e4, 5e5));
  EXPECT_NEAR(r_soft.F_W.z(), N, 0.01 * N);
  EXPECT_NEAR(r_rigid.F_W.z(), N, 0.01 * N);
  std::cout << "[ measured ] depth at " << N << " N: dome+dome " << r_soft.penetration
            << " m (ref " << N / 1e4 << "), dome+rigid " << r_rigid.penetration << " m (ref "
            << N / 2e4 << "), dome+wood " << r_wood.penetration << " m (ref "
            << N / Series(2e4, 5e5) << ")\n";
}

TEST(PlantContact, StaticFrictionBalancesATangentialPushAndSlidingReadsMuN) {
  const double F = 4.0, N = F + 2 * kTipMass * kG, mu = kWood.friction;  // tip friction 1
  {
    PressRig rig(true, OptoForceDomeMaterial(), kWood);
    Eigen::VectorXd tau(2);
    tau << -F, 0.0;
    rig.Hold(tau, 300);  // settle the normal force first
    const double Ft = 0.5 * mu * N;
    tau << -F, Ft;
    const double x0 = rig.plant.q()[1];
    const ContactReading r = rig.Hold(tau, 500);
    EXPECT_NEAR(r.F_W.z(), N, 0.01 * N);
    EXPECT_NEAR(r.F_W.x(), -Ft, 0.01 * Ft);  // the surface resists the push
    EXPECT_LT(std::abs(rig.plant.q()[1] - x0), 1e-4);  // it sticks
    std::cout << "[ measured ] static friction: push " << Ft << " N, reading " << r.F_W.x()
              << " N, creep " << rig.plant.q()[1] - x0 << " m\n";
  }
  {
    PressRig rig(true, OptoForceDomeMaterial(), kWood);
    Eigen::VectorXd tau(2);
    tau << -F, 0.0;
    rig.Hold(tau, 300);
    tau << -F, 1.1 * mu * N;  // net 0.1 mu N: stays on the box (0.08 m in 0.15 s)
    const ContactReading r = rig.Hold(tau, 150);
    EXPECT_NEAR(r.F_W.x(), -mu * N, 0.02 * mu * N);  // kinetic: |F_t| = mu N
    EXPECT_GT(rig.plant.qd()[1], 0.1);               // it slides
    std::cout << "[ measured ] sliding: reading " << r.F_W.x() << " N vs -mu N " << -mu * N
              << " N\n";
  }
}

// ---------------------------------------------------------------------------------------------
// Forearm proxy: a horizontal push on the capsule.

std::string PusherUrdf() {
  return RobotXml("<link name=\"base\">" + InertialXml(1.0, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") +
               "</link>\n<link name=\"tip\">" +
               InertialXml(kTipMass, "0 0 0", "0 0 0", "1e-5 0 0 1e-5 0 1e-5") + Sphere(kTipRadius) +
               "</link>\n<joint name=\"push\" type=\"prismatic\"><parent link=\"base\"/><child "
               "link=\"tip\"/><axis xyz=\"1 0 0\"/><limit lower=\"-0.5\" upper=\"0.5\" "
               "effort=\"100\" velocity=\"1\"/></joint>\n");
}

TEST(PlantForearm, StaticDisplacementIsFOverKAndForcesAreOpposite) {
  const RobotDescription d = LoadRobotDescription(WriteFile("pusher.urdf", PusherUrdf()));
  Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
  ForearmConfig f = PlantTestForearm();
  f.center = Eigen::Vector3d(kTipRadius + f.radius, 0, 0.5);
  f.rpy = Eigen::Vector3d(std::numbers::pi / 2, 0, 0);  // axis along world y
  const Eigen::Isometry3d X_WO = PoseFromXyzRpy(f.center, f.rpy);
  const int id = plant.AddForearmProxy(f);
  const int tip = d.LinkIndex("tip");
  plant.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  const double F = 5.0;
  Eigen::Vector3d mean_robot = Eigen::Vector3d::Zero();
  double worst_balance = 0;
  for (int s = 0; s < 1500; ++s) {
    ASSERT_TRUE(plant.SetJointTorques(Eigen::VectorXd::Constant(1, F)));
    plant.Step();
    const Eigen::Vector3d Fr = plant.LinkContact(tip).F_W, Fo = plant.ObstacleContact(id).F_W;
    worst_balance = std::max(worst_balance, (Fr + Fo).norm());
    if (s >= 1400) mean_robot += Fr / 100.0;
  }
  const double dx = plant.ObstaclePose(id).translation().x() - X_WO.translation().x();
  EXPECT_NEAR(dx, F / f.mount_stiffness, 0.02 * F / f.mount_stiffness);
  EXPECT_NEAR(mean_robot.x(), -F, 0.01 * F);  // the arm pushes back on the robot
  EXPECT_LT(worst_balance, 1e-9);
  EXPECT_NEAR(plant.ObstaclePose(id).translation().z(), 0.5, 1e-9);  // no gravity on the proxy
  EXPECT_LT(testing::AngleBetween(plant.ObstaclePose(id), X_WO), 1e-12);  // rotation locked
  const double depth = plant.LinkContact(tip).penetration;
  EXPECT_NEAR(depth, F / f.skin_stiffness, 0.05 * F / f.skin_stiffness);
  std::cout << "[ measured ] forearm: displacement " << dx << " m vs F/K " << F / f.mount_stiffness
            << " m, skin depth " << depth << " m vs F/k " << F / f.skin_stiffness
            << ", robot reading " << mean_robot.x() << " N\n";
}

TEST(PlantForearm, AnchorMotionMovesTheProxy) {
  const RobotDescription d = LoadRobotDescription(WriteFile("pusher.urdf", PusherUrdf()));
  Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
  ForearmConfig f = PlantTestForearm();
  f.center = Eigen::Vector3d(0.3, 0, 0.5);
  f.rpy = Eigen::Vector3d(std::numbers::pi / 2, 0, 0);
  f.motion.velocity = Eigen::Vector3d(-0.1, 0, 0);
  f.motion.start = 0.1;
  f.motion.duration = 0.5;
  const int id = plant.AddForearmProxy(f);
  for (int s = 0; s < 1000; ++s) plant.Step();
  // Anchor moved 0.05 m; after 0.4 s at rest the spring-damper has settled on it.
  EXPECT_NEAR(plant.ForearmAnchor(id).x(), 0.25, 1e-12);
  EXPECT_NEAR(plant.ObstaclePose(id).translation().x(), 0.25, 1e-5);
}

// The soft tissue over bone (soft_tissue.h): a sphere on a 2 kg carriage (about an arm's effective
// mass at the fingertip) pressed into the shipped forearm, the force ramped up over 1 s and held.
// At rest the contact force is the law's F(depth); the depth never reaches the tissue thickness, and
// the force rises steeply toward the bone.
std::string HeavyPusherUrdf() {
  return RobotXml("<link name=\"base\">" + InertialXml(1.0, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") +
                  "</link>\n<link name=\"tip\">" +
                  InertialXml(2.0, "0 0 0", "0 0 0", "1e-3 0 0 1e-3 0 1e-3") + Sphere(kTipRadius) +
                  "</link>\n<joint name=\"push\" type=\"prismatic\"><parent link=\"base\"/><child "
                  "link=\"tip\"/><axis xyz=\"1 0 0\"/><limit lower=\"-0.5\" upper=\"0.5\" "
                  "effort=\"100\" velocity=\"1\"/></joint>\n");
}

struct PressResult {
  double depth = 0, force = 0, max_depth = 0, tissue_depth = 0, dome_compression = 0;
};
// Pushes with F_peak [N] (ramped over ramp_time, then held until 2 s) from a gap of `gap` [m] at
// speed v0 [m/s]; depth and force are the means over the last 0.2 s.
ForearmConfig KelvinVoigtHuman() {  // the shipped human's geometry with the earlier tissue model
  ForearmConfig f;
  f.tissue_model = TissueModel::kKelvinVoigt;
  return f;
}
PressResult PressForearm(double F_peak, const ContactMaterial& tip_material, double ramp_time = 1.0,
                         double gap = 0.0, double v0 = 0.0, ForearmConfig f = KelvinVoigtHuman(),
                         int steps = 4000) {
  const RobotDescription d = LoadRobotDescription(WriteFile("heavy_pusher.urdf", HeavyPusherUrdf()));
  Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
  f.center = Eigen::Vector3d(kTipRadius + f.radius + gap, 0, 0.5);
  f.rpy = Eigen::Vector3d(std::numbers::pi / 2, 0, 0);  // axis along world y
  const int id = plant.AddForearmProxy(f);
  const int tip = d.LinkIndex("tip");
  plant.SetLinkContactMaterial(tip, tip_material);
  plant.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, v0));
  PressResult r;
  const int kSteps = steps;
  for (int s = 0; s < kSteps; ++s) {
    // The push, and a viscous damping of the carriage (30 N s/m, about critical on the tissue's k0;
    // zero at rest) so that it settles.
    const double F = F_peak * std::min(1.0, plant.time() / ramp_time) - 30.0 * plant.qd()[0];
    plant.SetJointTorques(Eigen::VectorXd::Constant(1, F));
    plant.Step();
    r.max_depth = std::max(r.max_depth, plant.LinkContact(tip).penetration);
    if (s >= kSteps - 200) {
      r.depth += plant.LinkContact(tip).penetration / 200.0;
      r.tissue_depth += plant.LinkContact(tip).tissue_depth / 200.0;
      r.dome_compression += plant.LinkContact(tip).dome_compression / 200.0;
      r.force += plant.ObstacleContact(id).F_W.x() / 200.0;  // the tip's push on the arm, +x
    }
  }
  return r;
}

TEST(PlantForearm, StaticPressFollowsTheTissueLawAndNeverReachesTheBone) {
  const ForearmConfig f = KelvinVoigtHuman();
  const TissueLaw law = f.tissue();
  double last_depth = 0;
  std::vector<double> depth;
  for (double F : {0.2, 1.0, 3.0, 10.0, 30.0, 100.0, 1000.0}) {
    const PressResult r = PressForearm(F, ContactMaterial{});  // a rigid sphere
    EXPECT_NEAR(r.force, F, 1e-3 * F) << F;                    // at rest
    EXPECT_NEAR(law.Force(r.depth), F, 0.01 * F) << "F = " << F << " N, depth " << r.depth;
    EXPECT_LT(r.max_depth, f.tissue_thickness) << F;  // never on (or past) the bone
    EXPECT_GT(r.depth, last_depth) << F;
    std::cout << "[ measured ] press " << F << " N: depth " << r.depth * 1e3 << " mm (law "
              << F * f.tissue_thickness / (F + law.k0 * f.tissue_thickness) * 1e3 << " mm), max "
              << r.max_depth * 1e3 << " mm of " << f.tissue_thickness * 1e3 << " mm\n";
    last_depth = r.depth;
    depth.push_back(r.depth);
  }
  // Steep near the bone: 10x the force from 100 N to 1 kN moves the tip less than a tenth of what
  // the first newton did.
  EXPECT_LT(depth[6] - depth[5], 0.1 * depth[1]);
  // A compliant dome in series: the overlap splits, and the tissue's part follows the law.
  const ContactMaterial dome = OptoForceDomeMaterial();
  for (double F : {1.0, 100.0}) {
    const PressResult r = PressForearm(F, dome);
    const double d_tissue = law.DepthInSeries(r.depth, dome.stiffness);
    EXPECT_NEAR(law.Force(d_tissue), F, 0.01 * F) << F;
    EXPECT_NEAR(r.depth - d_tissue, F / dome.stiffness, 0.01 * F / dome.stiffness) << F;
    EXPECT_LT(d_tissue, f.tissue_thickness);
  }
}

TEST(PlantForearm, AnImpactFarPastTheTissueStopsBeforeTheBone) {
  // The 2 kg sphere arrives at 0.3 m/s (the paper's fastest contact) and is then pushed on with a
  // force rising to 1 kN within 0.1 s: the linear skin of before let a fingertip through the arm;
  // now the depth stays under the tissue thickness throughout.
  // The same with the 1 kN applied at once (the sphere reaches the bone region at ~2 m/s).
  const ForearmConfig f = KelvinVoigtHuman();
  for (double ramp_time : {0.1, 1e-9}) {
    const PressResult r = PressForearm(1000.0, ContactMaterial{}, ramp_time, /*gap=*/0.005, /*v0=*/0.3);
    EXPECT_LT(r.max_depth, f.tissue_thickness) << ramp_time;
    EXPECT_GT(r.max_depth, 0.99 * f.tissue_thickness) << ramp_time;  // it did go deep
    EXPECT_NEAR(r.force, 1000.0, 1.0) << ramp_time;
    std::cout << "[ measured ] 0.3 m/s + 1 kN in " << ramp_time << " s: max depth " << r.max_depth * 1e3
              << " mm of " << f.tissue_thickness * 1e3 << " mm, at rest " << r.depth * 1e3 << " mm\n";
  }
}

// ---------------------------------------------------------------------------------------------
// The viscoelastic Hertz tissue (the shipped human, soft_tissue.h) in the plant: the 2 kg carriage
// with a 10 mm sphere (rigid, or the OptoForce dome with its 10 mm end stop) against the forearm.

struct TissueTrace {
  std::vector<double> force, depth, tissue_depth, dome_compression;  // per step: the arm's normal force [N]
};
// Starts at `gap` [m] from the skin at v0 [m/s] and pushes with push(t, x, v) [N] for `steps` steps
// (x, v: the carriage's position from its start and velocity, + toward the arm).
template <class Push>
TissueTrace DriveTissue(const ContactMaterial& tip_material, double gap, double v0, int steps, Push push,
                        ForearmConfig f = ForearmConfig{}) {
  const RobotDescription d = LoadRobotDescription(WriteFile("heavy_pusher.urdf", HeavyPusherUrdf()));
  Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
  f.center = Eigen::Vector3d(kTipRadius + f.radius + gap, 0, 0.5);
  f.rpy = Eigen::Vector3d(std::numbers::pi / 2, 0, 0);
  const int id = plant.AddForearmProxy(f);
  const int tip = d.LinkIndex("tip");
  plant.SetLinkContactMaterial(tip, tip_material);
  plant.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, v0));
  TissueTrace r;
  for (int s = 0; s < steps; ++s) {
    plant.SetJointTorques(Eigen::VectorXd::Constant(1, push(plant.time(), plant.q()[0], plant.qd()[0])));
    plant.Step();
    const ContactReading& c = plant.LinkContact(tip);
    r.force.push_back(plant.ObstacleContact(id).F_W.x());
    r.depth.push_back(c.penetration);
    r.tissue_depth.push_back(c.tissue_depth);
    r.dome_compression.push_back(c.dome_compression);
  }
  return r;
}

ContactMaterial DomeWithStop() {
  ContactMaterial m = OptoForceDomeMaterial();
  m.travel = 0.010;
  return m;
}

TEST(PlantTissue, TheStaticPressThroughTheDomeFollowsTheRelaxedLaw) {
  const ForearmConfig f;
  const ViscoelasticTissue law = f.viscoelastic(kTipRadius);
  for (double F : {0.5, 2.0, 10.0}) {
    // Ramped in 0.5 s, held 7.5 s (11 relaxation times), with a viscous damping of the carriage.
    const TissueTrace r = DriveTissue(DomeWithStop(), 0.0, 0.0, 8000, [&](double t, double, double v) {
      return F * std::min(1.0, t / 0.5) - 30.0 * v;
    });
    const double d = r.tissue_depth.back(), x = r.dome_compression.back();
    EXPECT_NEAR(r.force.back(), F, 1e-3 * F);
    EXPECT_NEAR((1.0 - law.relaxation) * law.elastic.Force(d), F, 0.01 * F) << F;
    EXPECT_NEAR(x, F / 2e4, 0.01 * F / 2e4) << F;
    EXPECT_NEAR(d + x, r.depth.back(), 1e-12) << F;
    std::cout << "[ measured ] viscoelastic tissue, " << F << " N at rest: tissue " << d * 1e3
              << " mm, dome " << x * 1e3 << " mm (law: (1 - alpha) F_e(d) = "
              << (1.0 - law.relaxation) * law.elastic.Force(d) << " N)\n";
  }
}

TEST(PlantTissue, TheDomeBottomsOutAndTheTissueStopsAtTheBone) {
  // 300 N, about what the strategy `none` reaches at 0.1 m/s: the dome at its 10 mm stop, the tissue
  // short of its 25 mm, read separately.
  const ForearmConfig f;
  const TissueTrace r = DriveTissue(DomeWithStop(), 0.0, 0.0, 3000, [&](double t, double, double v) {
    return 300.0 * std::min(1.0, t / 0.5) - 30.0 * v;
  });
  double worst_dome = 0, worst_tissue = 0;
  for (std::size_t i = 0; i < r.force.size(); ++i) {
    worst_dome = std::max(worst_dome, r.dome_compression[i]);
    worst_tissue = std::max(worst_tissue, r.tissue_depth[i]);
    EXPECT_NEAR(r.tissue_depth[i] + r.dome_compression[i], r.depth[i], 1e-12) << i;
  }
  EXPECT_NEAR(r.force.back(), 300.0, 0.3);
  EXPECT_LE(worst_dome, 0.010 + 400.0 / Indenter::kStopStiffness);
  EXPECT_GT(worst_dome, 0.0099);  // it did bottom out
  EXPECT_LT(worst_tissue, f.tissue_thickness);
  std::cout << "[ measured ] 300 N through the dome: dome " << worst_dome * 1e3 << " mm of 10, tissue "
            << worst_tissue * 1e3 << " mm of " << f.tissue_thickness * 1e3 << ", overlap "
            << r.depth.back() * 1e3 << " mm\n";
}

TEST(PlantTissue, TheForceIsZeroAtTouchAtAnySpeed) {
  // The carriage coasts into the arm at v0: the first step in contact carries only what the overlap
  // of that step gives (no damper term c v at d = 0); the Kelvin-Voigt skin of before steps by c v.
  for (double v0 : {0.03, 0.1, 0.3, 1.0}) {
    for (bool viscoelastic : {true, false}) {
      ForearmConfig f;
      if (!viscoelastic) f.tissue_model = TissueModel::kKelvinVoigt;
      const TissueTrace r = DriveTissue(ContactMaterial{}, 0.002, v0, 200, [](double, double, double) { return 0.0; }, f);
      std::size_t first = 0;
      while (first < r.force.size() && !(r.force[first] > 0)) ++first;
      ASSERT_LT(first, r.force.size()) << v0;
      const double F1 = r.force[first];
      if (viscoelastic) {
        // Bounded by the instantaneous law at two steps' travel, ~v^1.5: 0 as the step shrinks.
        EXPECT_LE(F1, f.viscoelastic(kTipRadius).elastic.Force(2 * v0 * 1e-3)) << v0;
      } else {
        EXPECT_GT(F1, 0.5 * f.skin_damping * v0) << v0;
      }
      std::cout << "[ measured ] touch at " << v0 << " m/s, " << (viscoelastic ? "viscoelastic" : "Kelvin-Voigt")
                << ": first force " << F1 << " N (c v = " << f.skin_damping * v0 << " N)\n";
    }
  }
}

TEST(PlantTissue, ReleaseHasNoTensionAndTheSurfaceRecovers) {
  // The carriage on a stiff position servo (1e5 N/m on 2 kg: ~20 um per 2 N): in 8 mm over 0.1 s,
  // held 0.4 s, out to 5 mm off the skin in 5 ms (2.6 m/s), then the same press again after a wait.
  // The force never pulls; the tip leaves a surface that is still indented; after 3 s (4 of the
  // surface's time constants) the tissue answers the second press as the first, after 0.1 s it does
  // not (it has not recovered).
  const ForearmConfig f;
  const ViscoelasticTissue law = f.viscoelastic(kTipRadius);
  const double tau_surface = law.relaxation_time / (1 - law.relaxation);
  auto press = [](double t) {  // the target position [m], + into the arm
    if (t < 0.1) return 0.008 * t / 0.1;
    if (t < 0.5) return 0.008;
    if (t < 0.505) return 0.008 - 0.013 * (t - 0.5) / 0.005;
    return -0.005;
  };
  for (double wait : {3.0, 0.1}) {
    const double t2 = 0.505 + wait;  // the second press starts
    const int steps = static_cast<int>(std::lround((t2 + 0.3) * 1e3));
    const TissueTrace r = DriveTissue(ContactMaterial{}, 0.0, 0.0, steps, [&](double t, double x, double v) {
      const double target = t < t2 ? press(t) : press(t - t2);
      return 1e5 * (target - x) - 630.0 * v;
    });
    double least = 0, overlap_at_release = 0;
    for (std::size_t i = 1; i < r.force.size(); ++i) {
      least = std::min(least, r.force[i]);
      if (i > 500 && i < 520 && r.force[i] == 0 && r.force[i - 1] > 0) overlap_at_release = r.depth[i];
    }
    EXPECT_GE(least, 0.0) << wait;
    EXPECT_GT(overlap_at_release, 2e-4) << wait;  // the surface did not follow the tip out at once
    const std::size_t i2 = static_cast<std::size_t>(std::lround(t2 * 1e3));
    for (int k : {50, 100, 250}) {
      const double first = r.force[static_cast<std::size_t>(k)], second = r.force[i2 + static_cast<std::size_t>(k)];
      if (wait > 1) {
        EXPECT_NEAR(second, first, 0.03 * first) << k;  // recovered
      } else if (k == 50) {
        EXPECT_LT(second, 0.9 * first) << k;  // the surface is still down
      }
    }
    std::cout << "[ measured ] release at 2.6 m/s: least force " << least << " N, overlap when the force reached 0 "
              << overlap_at_release * 1e3 << " mm; second press after " << wait << " s, 50 ms in: "
              << r.force[i2 + 50] << " N vs " << r.force[50] << " N the first time (surface time constant "
              << tau_surface << " s)\n";
  }
}

// The tangential contact of the tissue: a press of 2 N, then the arm's anchor moves along the capsule
// (sideways to the press). By 50 um: the skin shears (Mindlin's k_t, 2/3 of the normal tangent
// stiffness), so the tangential force is a few mN; Bullet's rigid friction rows dragged the 2 kg arm
// on its 4e4 N/m mount instead, to the Coulomb limit (0.6 N per N in a head-on press of the paper's
// contact). By 20 mm: the contact slips, at Coulomb's mu N.
TEST(PlantTissue, ASidewaysMotionShearsTheSkinAndSlipsOnlyAtTheCoulombLimit) {
  for (double shift : {5e-5, 0.02}) {
    ForearmConfig f;
    f.motion.profile = MotionProfile::kRamp;
    f.motion.start = 1.0;
    f.motion.duration = 0.5;
    f.motion.velocity = Eigen::Vector3d(0, shift / 0.5, 0);  // along the capsule's axis (world y)
    const RobotDescription d = LoadRobotDescription(WriteFile("heavy_pusher.urdf", HeavyPusherUrdf()));
    Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
    f.center = Eigen::Vector3d(kTipRadius + f.radius, 0, 0.5);
    f.rpy = Eigen::Vector3d(std::numbers::pi / 2, 0, 0);
    const int id = plant.AddForearmProxy(f);
    const int tip = d.LinkIndex("tip");
    plant.SetLinkContactMaterial(tip, DomeWithStop());
    plant.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
    double worst_ratio = 0, normal = 0, tangential = 0;
    for (int s = 0; s < 2000; ++s) {
      plant.SetJointTorques(Eigen::VectorXd::Constant(1, 2.0 * std::min(1.0, plant.time() / 0.5) - 30.0 * plant.qd()[0]));
      plant.Step();
      const Eigen::Vector3d F = plant.ObstacleContact(id).F_W;  // the tip's force on the arm
      if (s > 1000 && F.x() > 0.5) worst_ratio = std::max(worst_ratio, std::hypot(F.y(), F.z()) / F.x());
      if (s == 1999) normal = F.x(), tangential = std::hypot(F.y(), F.z());
    }
    if (shift < 1e-3) {
      EXPECT_LT(worst_ratio, 0.02) << "sticking: the skin shears";
    } else {
      EXPECT_NEAR(worst_ratio, f.friction, 0.03 * f.friction) << "slipping: Coulomb";
    }
    std::cout << "[ measured ] press 2 N, anchor moved " << shift * 1e3 << " mm sideways: largest tangential / normal "
              << worst_ratio << " (at the end " << tangential << " N / " << normal << " N)\n";
  }
}

// A csv trajectory (translation and rotation) replayed by the plant: at every sample time the
// anchor and the proxy's orientation are the file's values.
TEST(PlantForearm, CsvTrajectoryIsReplayedExactlyAtItsSamples) {
  const RobotDescription d = LoadRobotDescription(WriteFile("pusher.urdf", PusherUrdf()));
  Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
  ForearmConfig f;
  f.center = Eigen::Vector3d(0.5, 0, 0.5);  // far from the pusher
  f.motion.profile = MotionProfile::kCsv;
  f.motion.file = WriteFile("arm.csv",
                            "t,dx,dy,dz,rx,ry,rz\n0,0,0,0,0,0,0\n0.1,0.01,0,-0.005,0,0,0.2\n"
                            "0.25,0.02,0.01,0,0.1,0,0.5\n0.4,0.015,0.02,0.01,0.1,-0.1,0.3\n");
  const double samples[4][7] = {{0, 0, 0, 0, 0, 0, 0}, {0.1, 0.01, 0, -0.005, 0, 0, 0.2},
                                {0.25, 0.02, 0.01, 0, 0.1, 0, 0.5}, {0.4, 0.015, 0.02, 0.01, 0.1, -0.1, 0.3}};
  const int id = plant.AddForearmProxy(f);
  const Eigen::Matrix3d R0 = PoseFromXyzRpy(f.center, f.rpy).linear();
  int next = 0;
  for (int s = 0; s <= 450 && next < 4; ++s) {
    if (std::abs(plant.time() - samples[next][0]) < 1e-9) {
      const Eigen::Vector3d dp(samples[next][1], samples[next][2], samples[next][3]);
      const Eigen::Vector3d r(samples[next][4], samples[next][5], samples[next][6]);
      EXPECT_LT((plant.ForearmAnchor(id) - (f.center + dp)).norm(), 1e-12) << next;
      const Eigen::Matrix3d R = plant.ObstaclePose(id).linear();
      EXPECT_LT((R - RotationFromVector(r) * R0).norm(), 1e-9) << next;
      ++next;
    }
    plant.Step();
  }
  EXPECT_EQ(next, 4);
  // The translation is the mount's anchor: the body follows it through the spring (lag ~C/K).
  EXPECT_LT((plant.ObstaclePose(id).translation() - plant.ForearmAnchor(id)).norm(), 1e-3);
}

TEST(PlantForearm, ABadCsvTrajectoryIsRefusedWithFileAndLine) {
  const RobotDescription d = LoadRobotDescription(WriteFile("pusher.urdf", PusherUrdf()));
  Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
  ForearmConfig f;
  f.motion.profile = MotionProfile::kCsv;
  f.motion.file = WriteFile("back.csv", "t,dx,dy,dz\n0,0,0,0\n0.2,0,0,0\n0.1,0,0,0\n");
  try {
    plant.AddForearmProxy(f);
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("back.csv:4: column 't': value '0.1' does not increase"),
              std::string::npos)
        << e.what();
  }
}

// The plant checks a config built in code against the ranges its Serialize declares (the ranges
// the scenario reader checks), with the field's name.
TEST(PlantConfigs, OutsideTheirDeclaredRangesAreRefusedByName) {
  const RobotDescription d = LoadRobotDescription(WriteFile("pusher.urdf", PusherUrdf()));
  Plant plant(d, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.5)));
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ForearmConfig f;
  f.mount_damping = -1.0;
  EXPECT_EQ(message([&] { plant.AddForearmProxy(f); }),
            "Plant::AddForearmProxy: ForearmConfig: mount_damping = -1 is out of range: must be a finite "
            "number in [0, 1e+06] (N*s/m)");
  f = ForearmConfig{};
  f.length = 0.05;
  EXPECT_EQ(message([&] { plant.AddForearmProxy(f); }),
            "Plant::AddForearmProxy: ForearmConfig: length = 0.05 is not longer than the "
            "capsule's diameter: must be a length > 2 * radius = 0.07 m");
  f = ForearmConfig{};
  f.motion.velocity.y() = 6.0;
  EXPECT_NE(message([&] { plant.AddForearmProxy(f); }).find("motion.velocity[1] = 6 is out of range"), std::string::npos);
  BoxConfig b;
  b.size[1] = 0.0;
  EXPECT_EQ(message([&] { plant.AddStaticBox(b); }),
            "Plant::AddStaticBox: BoxConfig: size[1] = 0 is out of range: must be a finite number > 0 and <= 10 (m)");
  EXPECT_EQ(message([&] { plant.AddStaticBox(BoxConfig{}); }), "no error");
  PhysicsConfig p;
  p.bullet.substeps = 0;
  EXPECT_EQ(message([&] { Plant(d, Eigen::Isometry3d::Identity(), p); }),
            "PhysicsConfig: bullet.substeps = 0 is out of range: must be a whole number in [1, 100]");
}

// ---------------------------------------------------------------------------------------------

TEST(PlantDeterminism, TwoIdenticalPlantsGiveBitIdenticalTrajectories) {
  const RobotDescription d = LoadRobotDescription(WriteFile("branched.urdf", BranchedUrdf()));
  auto run = [&]() {
    Plant plant(d, SomeBasePose());
    plant.AddStaticBox(SomeBasePose() * Eigen::Translation3d(0.1, 0.0, 0.45),
                       Eigen::Vector3d(0.4, 0.4, 0.05), kWood);
    ForearmConfig f = PlantTestForearm();
    const Eigen::Isometry3d X_WO = SomeBasePose() * Eigen::Translation3d(0.2, 0.2, 0.5);
    f.center = X_WO.translation();
    f.rpy = X_WO.linear().eulerAngles(2, 1, 0).reverse();  // R = Rz(yaw) Ry(pitch) Rx(roll)
    plant.AddForearmProxy(f);
    plant.SetLinkContactMaterial(d.LinkIndex("l5"), OptoForceDomeMaterial());
    plant.SetState(Eigen::VectorXd::Zero(plant.num_dofs()), Eigen::VectorXd::Zero(plant.num_dofs()));
    Eigen::VectorXd tau(plant.num_dofs());
    std::vector<double> trace;
    for (int s = 0; s < 2000; ++s) {
      const double t = s * 1e-3;
      tau << 3 * std::sin(5 * t), 2 * std::cos(3 * t), 0.5 * std::sin(7 * t), 0.2 * std::cos(11 * t);
      plant.SetJointTorques(tau);
      plant.Step();
      for (int k = 0; k < plant.num_dofs(); ++k) trace.push_back(plant.q()[k]);
    }
    EXPECT_TRUE(plant.StateFinite());
    return trace;
  };
  const std::vector<double> a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(PlantApi, RejectsBadInputs) {
  const RobotDescription d = LoadRobotDescription(WriteFile("pendulum.urdf", PendulumUrdf()));
  PhysicsConfig bad;
  bad.dt = 0;
  EXPECT_THROW(Plant(d, Eigen::Isometry3d::Identity(), bad), std::invalid_argument);
  Plant plant(d, Eigen::Isometry3d::Identity());  // sets the process-wide breaking threshold
  bad = PhysicsConfig{};
  bad.contact_breaking_threshold = 0.002;  // differs from the value already in use
  EXPECT_THROW(Plant(d, Eigen::Isometry3d::Identity(), bad), std::invalid_argument);
  EXPECT_THROW(plant.SetState(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
  EXPECT_FALSE(plant.SetJointTorques(Eigen::VectorXd::Zero(3)));
  EXPECT_FALSE(plant.SetJointTorques(Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN())));
  EXPECT_THROW(plant.SetLinkContactMaterial(1, OptoForceDomeMaterial()), std::invalid_argument)
      << "the arm has no collision geometry";
  EXPECT_THROW(plant.AddStaticBox(Eigen::Isometry3d::Identity(), Eigen::Vector3d(1, 0, 1), kWood),
               std::invalid_argument);
  // A mimic of a mimic is refused with the joint named.
  RobotDescription mimic = d;
  for (int k = 1; k <= 2; ++k) {
    Joint extra = mimic.joints[0];
    extra.name = "follower" + std::to_string(k);
    extra.parent_link = k;
    extra.child_link = k + 1;
    extra.mimic_joint = k == 1 ? "hinge" : "follower1";
    Link arm = mimic.links[1];
    arm.name = "arm" + std::to_string(k + 1);
    arm.parent_joint = k;
    mimic.joints.push_back(extra);
    mimic.links.push_back(arm);
  }
  try {
    Plant p(mimic, Eigen::Isometry3d::Identity());
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'follower2'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace refshape::sim

namespace refshape::sim {
namespace {

// The benchmark case of docs/simulator.md "Speed": a 7-DoF chain whose fingertip sensor presses on
// a wooden box, held by a joint PD (no gravity, so no model is needed). Reports steps/s; checks the
// contact.
TEST(PlantPerformance, SevenDofArmWithSensorInContact) {
  const RobotDescription d =
      LoadRobotDescription(WriteFile("arm7.urdf", testing::SevenDofArmUrdf()));
  PhysicsConfig cfg;
  cfg.gravity = 0.0;
  Plant plant(d, Eigen::Isometry3d::Identity(), cfg);
  const int sensor = d.LinkIndex("sensor");
  plant.SetLinkContactMaterial(sensor, OptoForceDomeMaterial());
  const Eigen::VectorXd q0 = testing::SevenDofDownPosture();
  plant.SetState(q0, Eigen::VectorXd::Zero(7));
  const Eigen::Vector3d p_WS = plant.LinkPose(sensor).translation();
  ASSERT_LT(p_WS.x(), -0.3);
  // Box top 2 mm above the sphere's lowest point: the PD pushes the sensor into it.
  const double top = p_WS.z() - 0.01 + 0.002;
  const int box = plant.AddStaticBox(Eigen::Isometry3d(Eigen::Translation3d(p_WS.x(), p_WS.y(), top - 0.025)),
                                     Eigen::Vector3d(0.2, 0.2, 0.05), ContactMaterial{5e5, 200, 0.7});
  Eigen::VectorXd kp(7), kd(7);
  kp << 300, 300, 200, 200, 50, 20, 2;
  kd << 10, 10, 5, 5, 1, 0.2, 0.02;
  Eigen::VectorXd tau(7);
  auto step = [&]() {
    tau = kp.cwiseProduct(q0 - plant.q()) - kd.cwiseProduct(plant.qd());
    plant.SetJointTorques(tau);
    plant.Step();
  };
  for (int s = 0; s < 500; ++s) step();  // settle into contact
  // Thread CPU time as well as wall time: the host is shared, and CPU time is far less noisy.
  auto cpu_now = []() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const int n = 5000;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_now();
  for (int s = 0; s < n; ++s) step();
  const double cpu = cpu_now() - c0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(plant.StateFinite());
  const ContactReading& r = plant.LinkContact(sensor);
  // At rest the generalised forces balance: tau + J(p_C)^T F = 0, with J the Jacobian of the
  // contact point (fixed in the sensor frame) from the independent FK, by central differences.
  EXPECT_LT(plant.qd().norm(), 1e-6);
  const Eigen::Vector3d p_SC = plant.LinkPose(sensor).inverse() * r.p_WC;
  Eigen::Matrix<double, 3, 7> J;
  for (int k = 0; k < 7; ++k) {
    Eigen::VectorXd qp = plant.q(), qm = plant.q();
    qp[k] += 1e-6;
    qm[k] -= 1e-6;
    J.col(k) = (testing::ForwardKinematics(d, Eigen::Isometry3d::Identity(), qp)[sensor] * p_SC -
                testing::ForwardKinematics(d, Eigen::Isometry3d::Identity(), qm)[sensor] * p_SC) /
               2e-6;
  }
  const Eigen::VectorXd residual = tau + J.transpose() * r.F_W;
  EXPECT_LT(residual.norm(), 1e-4 * tau.norm());  // measured 3.5e-6 relative
  EXPECT_TRUE(r.in_contact);
  EXPECT_GT(r.F_W.z(), 0.5);  // pushed up by the box
  EXPECT_NEAR((r.F_W + plant.ObstacleContact(box).F_W).norm(), 0.0, 1e-9);
  // Only the sensor touches: its reading is the box's whole reaction.
  for (int i = 0; i < plant.num_links(); ++i)
    if (i != sensor) {
      EXPECT_FALSE(plant.LinkContact(i).in_contact) << d.links[i].name;
    }
  ::testing::Test::RecordProperty("steps_per_cpu_second", std::to_string(n / cpu));
  std::cout << "[ measured ] 7-DoF balance |tau + J^T F| = " << residual.norm() << " N m (|tau| = "
            << tau.norm() << ")\n";
  std::cout << "[ measured ] 7-DoF chain, sensor in contact (F_z = " << r.F_W.z() << " N, depth "
            << r.penetration << " m): " << n / cpu << " steps per CPU second (" << n / wall
            << " per wall second)\n";
}

}  // namespace
}  // namespace refshape::sim

namespace refshape::sim {
namespace {

std::string TwoLinkUrdf(const std::string& second_joint_extra, const std::string& first_limit) {
  const std::string link = InertialXml(0.5, "0.1 0 0", "0 0 0", "0.001 0 0 0.004 0 0.004");
  return RobotXml("<link name=\"base\">" + InertialXml(1.0, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") +
               "</link>\n<link name=\"a\">" + link + "</link>\n<link name=\"b\">" + link +
               "</link>\n<joint name=\"ja\" type=\"revolute\"><parent link=\"base\"/><child "
               "link=\"a\"/><origin xyz=\"0 0 1\"/><axis xyz=\"0 1 0\"/>" + first_limit +
               "</joint>\n<joint name=\"jb\" type=\"revolute\"><parent link=\"a\"/><child "
               "link=\"b\"/><origin xyz=\"0.2 0 0\"/><axis xyz=\"0 1 0\"/><limit lower=\"-3\" "
               "upper=\"3\" effort=\"10\" velocity=\"10\"/>" + second_joint_extra + "</joint>\n");
}

TEST(PlantConstraints, MimicFollowerTracksItsLeader) {
  const RobotDescription d = LoadRobotDescription(WriteFile(
      "mimic2.urdf",
      TwoLinkUrdf("<mimic joint=\"ja\" multiplier=\"-0.5\" offset=\"0.1\"/>",
                  "<limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"10\"/>")));
  PhysicsConfig cfg;
  cfg.gravity = 0.0;
  Plant plant(d, Eigen::Isometry3d::Identity(), cfg);
  plant.SetState(Eigen::Vector2d(0.2, 5.0), Eigen::Vector2d::Zero());  // follower entry ignored
  EXPECT_DOUBLE_EQ(plant.q()[1], -0.5 * 0.2 + 0.1);
  double worst = 0;
  for (int s = 0; s < 1000; ++s) {
    plant.SetJointTorques(Eigen::Vector2d(0.3 * std::sin(6.0 * s * 1e-3), 0.0));  // leader only
    plant.Step();
    worst = std::max(worst, std::abs(plant.q()[1] - (-0.5 * plant.q()[0] + 0.1)));
  }
  EXPECT_GT(std::abs(plant.q()[0] - 0.2), 0.05);  // it moved
  EXPECT_LT(worst, 1e-6);
  std::cout << "[ measured ] mimic: worst |q_f - (m q_l + o)| over 1 s " << worst << " rad\n";
}

TEST(PlantConstraints, JointLimitHoldsAFallingArm) {
  // Released horizontal under gravity with the lower limit at -0.5 rad (the arm falls toward +q
  // about +y... x-offset COM: gravity drives q positive); upper limit 0.4 rad stops it.
  const RobotDescription d = LoadRobotDescription(WriteFile(
      "limit2.urdf",
      TwoLinkUrdf("", "<limit lower=\"-0.5\" upper=\"0.4\" effort=\"10\" velocity=\"10\"/>")));
  Plant plant(d, Eigen::Isometry3d::Identity());
  plant.SetState(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  double q_max = 0;
  for (int s = 0; s < 1500; ++s) {
    plant.SetJointTorques(Eigen::Vector2d(0.0, 0.0));
    plant.Step();
    q_max = std::max(q_max, plant.q()[0]);
  }
  EXPECT_GT(q_max, 0.39);  // it reached the limit
  EXPECT_LT(q_max, 0.4 + 0.01);
  EXPECT_NEAR(plant.q()[0], 0.4, 1e-3);  // and rests on it
  std::cout << "[ measured ] joint limit 0.4 rad: max q " << q_max << ", rest q " << plant.q()[0]
            << "\n";
}

TEST(PlantContact, SubstepsGiveTheSameStaticForce) {
  // With 4 substeps the reading is still the mean force over the Step.
  PhysicsConfig cfg;
  cfg.bullet.substeps = 4;
  Plant plant(LoadRobotDescription(WriteFile("slider.urdf", SliderUrdf(false))),
              Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.2)), cfg);
  const int tip = plant.description().LinkIndex("tip");
  plant.SetLinkContactMaterial(tip, OptoForceDomeMaterial());
  plant.AddStaticBox(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.14)),
                     Eigen::Vector3d(0.3, 0.3, 0.1), kWood);
  plant.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  for (int s = 0; s < 500; ++s) {
    plant.SetJointTorques(Eigen::VectorXd::Constant(1, -3.0));
    plant.Step();
  }
  const double N = 3.0 + kTipMass * kG;
  EXPECT_NEAR(plant.LinkContact(tip).F_W.z(), N, 1e-6 * N);
  EXPECT_NEAR(plant.time(), 0.5, 1e-12);
}

}  // namespace
}  // namespace refshape::sim

namespace refshape::sim {
namespace {

// Smoke test of the shipped robot (when present): released with zero torques under gravity, the
// state stays finite and every joint stays inside its limits (limit constraints act on every link,
// collider or not). Run twice: hand joints free, and hand frozen as the robot profile does.
void FallWithinLimits(const RobotDescription& d, double tol_rad) {
  Plant plant(d, Eigen::Isometry3d::Identity());
  const auto movable = d.MovableJoints();
  plant.SetState(Eigen::VectorXd::Zero(plant.num_dofs()), Eigen::VectorXd::Zero(plant.num_dofs()));
  double worst = 0;  // deepest limit violation [rad]
  std::string worst_joint = "none";
  const std::clock_t c0 = std::clock();
  for (int s = 0; s < 1000; ++s) {
    plant.Step();
    for (int k = 0; k < plant.num_dofs(); ++k) {
      const Joint& j = d.joints[movable[k]];
      const double v = std::max(j.lower - plant.q()[k], plant.q()[k] - j.upper);
      if (v > worst) {
        worst = v;
        worst_joint = j.name + " at t = " + std::to_string(plant.time());
      }
    }
  }
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;  // incl. the checks
  EXPECT_TRUE(plant.StateFinite());
  EXPECT_LT(worst, tol_rad) << worst_joint;
  std::cout << "[ measured ] shipped robot (" << plant.num_dofs() << " dofs), 1 s falling: worst "
            << "limit violation " << worst << " rad (" << worst_joint << "); " << 1000 / cpu
            << " steps per CPU second, no contact\n";
}

TEST(PlantShippedRobot, FallsWithinJointLimits) {
  const std::filesystem::path urdf = std::filesystem::path(REFSHAPE_SOURCE_DIR) /
                                     "robots/lwr4plus_shadow_lite/lwr4plus_shadow_lite.urdf";
  if (!std::filesystem::exists(urdf))
    GTEST_SKIP() << urdf << " does not exist yet (the robots/ URDF has not landed)";
  const RobotDescription d = LoadRobotDescription(urdf);
  // Free hand: when the falling arm slams into a limit, the 8 g knuckles are whipped and their
  // limits are transiently violated (Gauss-Seidel with a 1e6 mass ratio; measured 0.07 rad).
  FallWithinLimits(d, 0.1);
  RobotDescription frozen = d;
  std::map<std::string, double> hand;
  for (int j : d.MovableJoints())
    if (d.joints[j].name.rfind("lwr_", 0) != 0 && d.joints[j].mimic_joint.empty())
      hand[d.joints[j].name] = std::clamp(0.0, d.joints[j].lower, d.joints[j].upper);
  FreezeJoints(frozen, hand);
  FallWithinLimits(frozen, 0.02);  // measured 0.009 rad: a4 hitting its limit at speed
}

}  // namespace
}  // namespace refshape::sim

namespace refshape::sim {
namespace {

// A collision mesh becomes a convex hull (assimp -> btConvexHullShape, 1 mm margin): a 2 cm cube
// mesh on the slider, pressed onto the box, reads the applied force; its lowest face sits at the
// box top minus the depth, plus the 1 mm margin the hull is inflated by.
TEST(PlantContact, MeshCollisionBecomesAConvexHull) {
  WriteFile("cube.obj",
            "v -0.01 -0.01 -0.01\nv 0.01 -0.01 -0.01\nv 0.01 0.01 -0.01\nv -0.01 0.01 -0.01\n"
            "v -0.01 -0.01 0.01\nv 0.01 -0.01 0.01\nv 0.01 0.01 0.01\nv -0.01 0.01 0.01\n"
            "f 1 2 3 4\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
  std::string urdf = SliderUrdf(false);
  const std::string sphere = Sphere(kTipRadius);
  urdf.replace(urdf.find(sphere), sphere.size(),
               "<collision><geometry><mesh filename=\"cube.obj\"/></geometry></collision>");
  Plant plant(LoadRobotDescription(WriteFile("meshslider.urdf", urdf)),
              Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.2)));
  const int tip = plant.description().LinkIndex("tip");
  plant.SetLinkContactMaterial(tip, OptoForceDomeMaterial());
  plant.AddStaticBox(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.14)),
                     Eigen::Vector3d(0.3, 0.3, 0.1), kWood);  // top at 0.19 = cube bottom at q = 0
  plant.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  const double F = 3.0, N = F + kTipMass * kG;
  for (int s = 0; s < 800; ++s) {
    plant.SetJointTorques(Eigen::VectorXd::Constant(1, -F));
    plant.Step();
  }
  const ContactReading& r = plant.LinkContact(tip);
  EXPECT_NEAR(r.F_W.z(), N, 0.01 * N);
  EXPECT_LT(r.F_W.head<2>().norm(), 1e-6 * N);
  // Bullet's compliance is PER CONTACT POINT: a face contact with n points is n springs k in
  // parallel, so the depth is F / (n k), not F / k.
  const double k = Series(2.0e4, kWood.stiffness) * r.num_points;
  EXPECT_GE(r.num_points, 2);
  EXPECT_NEAR(r.penetration, N / k, 0.05 * N / k);
  EXPECT_NEAR(plant.q()[0], 0.001 - N / k, 0.05 * N / k);  // the 1 mm hull margin holds it up
  std::cout << "[ measured ] cube hull: reading " << r.F_W.z() << " N (F " << N << "), "
            << r.num_points << " points, depth " << r.penetration << " m (F/(n k) " << N / k
            << "), q " << plant.q()[0] << " m\n";
}

}  // namespace
}  // namespace refshape::sim

namespace refshape::sim {
namespace {

// The frozen hand lumped into the flange's Bullet body. Against one Bullet link per
// URDF link: every description link's pose (the lumped ones from their fixed offsets) and the
// sensors' contact agree while the arm swings down under a PD and presses the first finger's sensor
// into a box; a hand link that is not kept has no material of its own and reports its body's contact.
// The sensor links lumped too as contact links (PhysicsConfig::contact_links) against them kept as
// their own fixed links: the same motion and the same sensor readings (force, contact flag,
// penetration, point), the dome's material taken per contact point from the sensor's child shape.
TEST(PlantLumping, FrozenHandInOneBodyMovesAndTouchesAsPerLink) {
  const std::filesystem::path root = REFSHAPE_SOURCE_DIR;
  const RobotProfile profile = LoadRobotProfile(root / "robots/lwr4plus_shadow_lite/profile.yaml");
  RobotDescription d = LoadRobotDescription(profile.urdf);
  FreezeJoints(d, profile.frozen_joints);
  PhysicsConfig per_link_config, lumped_config;
  lumped_config.lump_rigid_links = true;
  for (const SensorSpec& s : profile.sensors) lumped_config.separate_links.push_back(s.link);
  PhysicsConfig contact_config = lumped_config;
  std::swap(contact_config.separate_links, contact_config.contact_links);
  Plant per_link(d, profile.X_WB, per_link_config), lumped(d, profile.X_WB, lumped_config);
  Plant contact(d, profile.X_WB, contact_config);
  EXPECT_EQ(per_link.num_bodies(), 30);
  EXPECT_EQ(lumped.num_bodies(), 1 + 7 + 3);  // base, arm links (link 7 carries the hand), sensors
  EXPECT_EQ(contact.num_bodies(), 1 + 7);     // link 7 carries the hand and the sensors
  ASSERT_EQ(lumped.num_links(), per_link.num_links());
  const int ff = d.LinkIndex("ff_sensor"), palm = d.LinkIndex("palm");
  ASSERT_GE(ff, 0);
  ASSERT_GE(palm, 0);
  EXPECT_THROW(lumped.SetLinkContactMaterial(palm, OptoForceDomeMaterial()), std::invalid_argument);
  PhysicsConfig unknown = lumped_config;
  unknown.separate_links.push_back("no_such_link");
  EXPECT_THROW(Plant(d, profile.X_WB, unknown), std::invalid_argument);
  PhysicsConfig unknown_contact = contact_config, both = contact_config;
  unknown_contact.contact_links.push_back("no_such_link");
  EXPECT_THROW(Plant(d, profile.X_WB, unknown_contact), std::invalid_argument);
  both.separate_links.push_back("ff_sensor");  // in both lists
  EXPECT_THROW(Plant(d, profile.X_WB, both), std::invalid_argument);
  EXPECT_THROW(contact.SetLinkContactMaterial(palm, OptoForceDomeMaterial()), std::invalid_argument);

  Eigen::VectorXd q_home(7);
  for (int i = 0; i < 7; ++i) q_home[i] = profile.home.at(profile.arm_joints[static_cast<std::size_t>(i)]);
  for (Plant* p : {&per_link, &lumped, &contact}) {
    for (const SensorSpec& s : profile.sensors) p->SetLinkContactMaterial(d.LinkIndex(s.link), OptoForceDomeMaterial());
    p->SetState(q_home, Eigen::VectorXd::Zero(7));
  }
  // The wooden box of the scenarios (face 97 mm ahead of the dome along -y); the controller's own
  // model (the lumped description) gives gravity and the fingertip Jacobian: the PD target moves the
  // dome's centre 105 mm along -y in 1 s, i.e. 8 mm into the face, and holds it there.
  for (Plant* p : {&per_link, &lumped, &contact}) p->AddStaticBox(BoxConfig{});
  RobotModelOptions mo;
  mo.X_WB = profile.X_WB;
  const RobotDescription model_description = LumpFixedLinks(d, {"ff_sensor"});
  const RobotModel model(model_description, mo);
  const Eigen::MatrixXd J =
      model.PointJacobian(q_home, model_description.LinkIndex("ff_sensor"), Eigen::Vector3d::Zero());
  const Eigen::VectorXd dq = J.completeOrthogonalDecomposition().solve(Eigen::Vector3d(0, -0.105, 0));
  Eigen::VectorXd kp(7), kd(7), g(7);
  for (int i = 0; i < 7; ++i) kp[i] = profile.kp[static_cast<std::size_t>(i)], kd[i] = profile.kd[static_cast<std::size_t>(i)];
  double worst_pose = 0.0, worst_force = 0.0, peak = 0.0;
  double contact_pose = 0.0, contact_force = 0.0, contact_depth = 0.0, contact_point = 0.0;
  int contact_steps = 0;
  const int link7 = d.LinkIndex("lwr_link_7");
  for (int step = 0; step < 1500; ++step) {
    const Eigen::VectorXd q_target = q_home + std::min(1.0, step / 1000.0) * dq;
    for (Plant* p : {&per_link, &lumped, &contact}) {
      model.Gravity(p->q(), g);
      p->SetJointTorques(g + kp.cwiseProduct(q_target - p->q()) - kd.cwiseProduct(p->qd()));
      p->Step();
    }
    for (int i = 0; i < lumped.num_links(); ++i)
      worst_pose = std::max(worst_pose, testing::DistanceBetween(lumped.LinkPose(i), per_link.LinkPose(i)));
    for (int i = 0; i < contact.num_links(); ++i)
      contact_pose = std::max(contact_pose, testing::DistanceBetween(contact.LinkPose(i), lumped.LinkPose(i)));
    for (const SensorSpec& s : profile.sensors) {
      const int l = d.LinkIndex(s.link);
      worst_force = std::max(worst_force, (lumped.LinkContact(l).F_W - per_link.LinkContact(l).F_W).norm());
      const ContactReading &a = contact.LinkContact(l), &b = lumped.LinkContact(l);
      contact_force = std::max(contact_force, (a.F_W - b.F_W).norm());
      contact_depth = std::max(contact_depth, std::abs(a.penetration - b.penetration));
      contact_point = std::max(contact_point, (a.p_WC - b.p_WC).norm());
      ASSERT_EQ(a.in_contact, b.in_contact) << s.link << " step " << step;
      ASSERT_EQ(a.num_points, b.num_points) << s.link << " step " << step;
    }
    // Only the first finger's dome touches: link 7's own reading (the hand's other parts) stays empty.
    ASSERT_FALSE(contact.LinkContact(link7).in_contact) << step;
    ASSERT_EQ(contact.LinkContact(link7).F_W.norm(), 0.0) << step;
    ASSERT_EQ((contact.ObstacleContact(0).F_W + contact.LinkContact(ff).F_W).norm(), 0.0) << step;
    peak = std::max(peak, per_link.LinkContact(ff).F_W.norm());
    contact_steps += per_link.LinkContact(ff).in_contact;
    // The palm's reading in the lumped plant is its body's (link 7 and every rigid hand part).
    ASSERT_EQ(&lumped.LinkContact(palm), &lumped.LinkContact(link7));
    ASSERT_EQ(&contact.LinkContact(palm), &contact.LinkContact(link7));
  }
  EXPECT_GT(contact_steps, 300);
  EXPECT_GT(peak, 1.0) << "the sensor must press the box";
  EXPECT_LE(worst_pose, 1e-9);
  EXPECT_LE(worst_force, 1e-5);
  // Contact links against separate sensor links. The dome (2e4 N/m) in series with the wood gives
  // ~0.6 mm at 12 N; with the hand's rigid material it would be ~0.02 mm: a wrong material shows.
  EXPECT_LE(contact_pose, 1e-9);
  EXPECT_LE(contact_force, 1e-5);
  EXPECT_LE(contact_depth, 1e-9);
  EXPECT_LE(contact_point, 1e-9);
  EXPECT_GT(contact.LinkContact(ff).penetration, 3e-4);
  std::cout << "[ measured ] lumped vs per-link: worst link position difference " << worst_pose
            << " m, worst sensor force difference " << worst_force << " N (peak " << peak << " N)\n"
            << "[ measured ] contact links vs separate sensor links: worst link position difference "
            << contact_pose << " m, sensor force " << contact_force << " N, penetration " << contact_depth
            << " m, contact point " << contact_point << " m\n";
}

// The contact links through the forearm's tissue law (its contact-added callback reads the dome's
// material from the sensor's child shape) and with compliant fingers (the sensors lumped into their
// distal phalanges, the finger joints under the plant's loops): against separate sensor links, the
// same motion and sensor forces while the first finger's dome presses the forearm. With the rigid
// hand to 1e-9 m and 1e-5 N. With compliant fingers the world is sensitive to rounding (measured:
// one Bullet link per URDF link against the separate sensor links differs by ~4e-6 m and ~0.1 N,
// the finger's joint loops and <mimic> gear solved with the contact rows by an iterative solver
// that stops at a residual): there the contact links must agree with the separate ones no worse
// than that reference does (a wrong material or reading would differ by mm and N).
TEST(PlantLumping, ContactLinksPressTheForearmAndRideCompliantFingersAsSeparateLinks) {
  const std::filesystem::path root = REFSHAPE_SOURCE_DIR;
  const RobotProfile profile = LoadRobotProfile(root / "robots/lwr4plus_shadow_lite/profile.yaml");
  for (const bool compliant : {false, true}) {
    RobotDescription d = LoadRobotDescription(profile.urdf);
    std::map<std::string, double> frozen = profile.frozen_joints;
    PhysicsConfig separate;
    separate.lump_rigid_links = true;
    separate.bullet.substeps = 4;
    if (compliant)
      for (const char* j : {"ffj4", "ffj3", "ffj2"}) {
        frozen.erase(j);
        separate.joint_servos.push_back({j, profile.frozen_joints.at(j), 5.0, 0.002});
      }
    if (compliant) frozen.erase("ffj1");  // follows ffj2 through its <mimic>
    FreezeJoints(d, frozen);
    for (const SensorSpec& s : profile.sensors) separate.separate_links.push_back(s.link);
    PhysicsConfig lumped = separate;
    std::swap(lumped.separate_links, lumped.contact_links);
    PhysicsConfig per_link_config = separate;
    per_link_config.lump_rigid_links = false;
    per_link_config.separate_links.clear();
    Plant a(d, profile.X_WB, separate), b(d, profile.X_WB, lumped), c(d, profile.X_WB, per_link_config);
    EXPECT_EQ(b.num_bodies(), a.num_bodies() - 3);
    Eigen::VectorXd q_home(7);
    for (int i = 0; i < 7; ++i) q_home[i] = profile.home.at(profile.arm_joints[static_cast<std::size_t>(i)]);
    for (Plant* p : {&a, &b, &c}) {
      for (const SensorSpec& s : profile.sensors) p->SetLinkContactMaterial(d.LinkIndex(s.link), OptoForceDomeMaterial());
      p->SetState(q_home, Eigen::VectorXd::Zero(7));
      p->AddForearmProxy(ForearmConfig{});
    }
    // The controller's model of the frozen hand (the arm's 7 dofs) for both hand modes.
    RobotDescription rigid = LoadRobotDescription(profile.urdf);
    FreezeJoints(rigid, profile.frozen_joints);
    RobotModelOptions mo;
    mo.X_WB = profile.X_WB;
    const RobotDescription model_description = LumpFixedLinks(rigid, {"ff_sensor"});
    const RobotModel model(model_description, mo);
    ASSERT_EQ(model.num_dofs(), 7);
    const Eigen::MatrixXd J =
        model.PointJacobian(q_home, model_description.LinkIndex("ff_sensor"), Eigen::Vector3d::Zero());
    const Eigen::VectorXd dq = J.completeOrthogonalDecomposition().solve(Eigen::Vector3d(0, -0.105, 0));
    Eigen::VectorXd kp(7), kd(7), g(7);
    for (int i = 0; i < 7; ++i) kp[i] = profile.kp[static_cast<std::size_t>(i)], kd[i] = profile.kd[static_cast<std::size_t>(i)];
    const int ff = d.LinkIndex("ff_sensor");
    double worst_pose = 0.0, worst_force = 0.0, peak = 0.0, reference_pose = 0.0, reference_force = 0.0;
    int contact_steps = 0;
    for (int step = 0; step < 1300; ++step) {
      const Eigen::VectorXd q_target = q_home + std::min(1.0, step / 1000.0) * dq;
      for (Plant* p : {&a, &b, &c}) {
        model.Gravity(p->q(), g);
        p->SetJointTorques(g + kp.cwiseProduct(q_target - p->q()) - kd.cwiseProduct(p->qd()));
        p->Step();
      }
      for (int i = 0; i < a.num_links(); ++i) {
        worst_pose = std::max(worst_pose, testing::DistanceBetween(a.LinkPose(i), b.LinkPose(i)));
        reference_pose = std::max(reference_pose, testing::DistanceBetween(a.LinkPose(i), c.LinkPose(i)));
      }
      worst_force = std::max(worst_force, (a.LinkContact(ff).F_W - b.LinkContact(ff).F_W).norm());
      reference_force = std::max(reference_force, (a.LinkContact(ff).F_W - c.LinkContact(ff).F_W).norm());
      ASSERT_EQ(a.LinkContact(ff).in_contact, b.LinkContact(ff).in_contact) << step;
      peak = std::max(peak, a.LinkContact(ff).F_W.norm());
      contact_steps += a.LinkContact(ff).in_contact;
    }
    EXPECT_GT(contact_steps, 200) << "compliant " << compliant;
    EXPECT_GT(peak, 0.3) << "the dome must press the forearm";  // 0.43 N with the shipped tissue
    if (!compliant) {
      EXPECT_LE(worst_pose, 1e-9);
      EXPECT_LE(worst_force, 1e-5);
    } else {
      // With compliant fingers the motion amplifies rounding (the reference's own spread, per-link
      // against separate links, is ~1e-6 m and ~4e-4 N here, and it moves with the build: a unity
      // build gave 5.9e-4 N against 3.7e-4 N for the same code). So the bounds are absolute, at the
      // size of that spread: 10 um of position and 1 % of the peak force, i.e. the same motion.
      EXPECT_LE(reference_pose, 1e-5);
      EXPECT_LE(worst_pose, 1e-5);
      EXPECT_LE(worst_force, std::max(1e-5, 0.01 * peak));
    }
    std::cout << "[ measured ] forearm, compliant fingers " << compliant
              << ": contact links vs separate sensor links: worst link position difference " << worst_pose
              << " m, sensor force " << worst_force << " N (per-link vs separate: " << reference_pose
              << " m, " << reference_force << " N; peak " << peak << " N, " << contact_steps
              << " steps in contact)\n";
  }
}

}  // namespace
}  // namespace refshape::sim

namespace refshape::sim {
namespace {

// A compliant finger under the plant's own joint loops is, statically, the joint
// stiffness mapped through the finger Jacobian: tip deflection = J K_q^-1 J^T F (K_tip^-1). The
// shipped hand's first finger (J4, J3, J2 servoed; J1 = J2 through <mimic>, so J2's column is J2 + J1),
// everything else frozen, no gravity; a frictionless rigid plate pushes its dome 1 mm along the
// finger's most compliant direction. The deflection of the dome's centre (from where it rests
// without the plate) against C F, C from the controller-side KDL model at the posture held.
TEST(PlantServo, FingertipDeflectionIsTheJointStiffnessThroughTheFingerJacobian) {
  const std::filesystem::path root = REFSHAPE_SOURCE_DIR;
  const RobotProfile profile = LoadRobotProfile(root / "robots/lwr4plus_shadow_lite/profile.yaml");
  RobotDescription d = LoadRobotDescription(profile.urdf);
  std::map<std::string, double> frozen = profile.frozen_joints;
  for (const std::string& j : {"ffj4", "ffj3", "ffj2", "ffj1"}) frozen.erase(j);
  for (const std::string& j : profile.arm_joints) frozen[j] = profile.home.at(j);
  FreezeJoints(d, frozen);
  constexpr double kK = 10.0, kD = 0.002;  // N m/rad, N m s/rad
  const std::map<std::string, double> target{{"ffj4", 0.1}, {"ffj3", 0.3}, {"ffj2", 0.3}};
  PhysicsConfig c;
  c.gravity = 0.0;
  c.bullet.substeps = 4;
  c.lump_rigid_links = true;
  c.separate_links = {"ff_sensor"};
  for (const auto& [joint, q] : target) c.joint_servos.push_back({joint, q, kK, kD});
  const int ff = d.LinkIndex("ff_sensor");
  auto make = [&] {
    auto p = std::make_unique<Plant>(d, Eigen::Isometry3d::Identity(), c);
    p->SetLinkContactMaterial(ff, OptoForceDomeMaterial());
    p->SetState(Eigen::VectorXd(0), Eigen::VectorXd(0));
    return p;
  };
  std::unique_ptr<Plant> free = make();
  ASSERT_EQ(free->num_dofs(), 0);  // the servoed joints and J1 are not dofs of q
  const Eigen::Vector3d p0 = free->LinkPose(ff).translation();
  for (int s = 0; s < 200; ++s) free->Step();
  EXPECT_LT((free->LinkPose(ff).translation() - p0).norm(), 1e-9);  // at rest on its targets

  RobotDescription model_d = LumpFixedLinks(d, {"ff_sensor"});
  const RobotModel model(model_d, RobotModelOptions{});
  ASSERT_EQ(model.num_dofs(), 4);  // ffj4, ffj3, ffj2, ffj1 (KDL has no mimic)
  const Eigen::Vector4d q(0.1, 0.3, 0.3, 0.3);
  const Eigen::MatrixXd J4 = model.PointJacobian(q, model_d.LinkIndex("ff_sensor"), Eigen::Vector3d::Zero());
  ASSERT_LT((model.LinkPose(q, model_d.LinkIndex("ff_sensor")).translation() - p0).norm(), 1e-12);
  Eigen::Matrix3d J;
  J << J4.col(0), J4.col(1), J4.col(2) + J4.col(3);
  const Eigen::Matrix3d C = J * J.transpose() / kK;  // K_tip^-1 [m/N]
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d u = es.eigenvectors().col(2);  // most compliant direction
  constexpr double kRadius = 0.01, kPush = 0.001, kThick = 0.01;
  std::unique_ptr<Plant> pushed = make();
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
  X_WO.translation() = p0 + u * (kRadius - kPush + 0.5 * kThick);
  pushed->AddStaticBox(X_WO, Eigen::Vector3d(0.02, 0.02, kThick),
                       ContactMaterial{std::numeric_limits<double>::infinity(), 0.0, 0.0});
  for (int s = 0; s < 3000; ++s) pushed->Step();
  const Eigen::Vector3d F = pushed->LinkContact(ff).F_W;
  const Eigen::Vector3d delta = pushed->LinkPose(ff).translation() - p0;
  ASSERT_GT(F.norm(), 0.3) << "the plate must press the dome";
  EXPECT_GT(-delta.dot(u), 0.9 * delta.norm());  // pushed away from the plate
  const Eigen::Vector3d predicted = C * F;
  EXPECT_LT((delta - predicted).norm(), 0.03 * delta.norm())
      << "deflection " << delta.transpose() << " m, C F " << predicted.transpose() << " m, F " << F.transpose();
  // One step later the state has not moved: static.
  pushed->Step();
  EXPECT_LT((pushed->LinkPose(ff).translation() - p0 - delta).norm(), 1e-9);
  std::cout << "[ measured ] finger tip stiffness along u: " << 1.0 / es.eigenvalues()(2) << " N/m; F "
            << F.norm() << " N, deflection " << delta.norm() << " m, |delta - C F| / |delta| "
            << (delta - predicted).norm() / delta.norm() << "\n";
}

}  // namespace
}  // namespace refshape::sim
