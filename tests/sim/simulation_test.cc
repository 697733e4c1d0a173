// Validation of the simulated robot as a whole: the physics, not just "it runs".
// Uses the shipped robot (robots/lwr4plus_shadow_lite) and scenarios.
#include "refshape/sim/simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "refshape/sim/embedded_controller.h"
#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/sim/plant.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/urdf_loader.h"

namespace refshape::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kSource = REFSHAPE_SOURCE_DIR;

Scenario Wood(std::vector<Override> extra = {}) {
  return LoadScenario(kSource / "scenarios" / "wood_contact.yaml", extra);
}

struct ShippedRobot {
  RobotProfile profile;
  RobotDescription description;
  Eigen::VectorXd q_home;
  ShippedRobot() {
    profile = LoadRobotProfile(kSource / "robots" / "lwr4plus_shadow_lite" / "profile.yaml");
    description = LoadRobotDescription(profile.urdf);
    FreezeJoints(description, profile.frozen_joints);
    q_home.resize(static_cast<Eigen::Index>(profile.arm_joints.size()));
    for (std::size_t i = 0; i < profile.arm_joints.size(); ++i)
      q_home[static_cast<Eigen::Index>(i)] = profile.home.at(profile.arm_joints[i]);
  }
};

// The controller's own model holds the Bullet plant still: gravity compensation without PD.
TEST(SimulationValidation, GravityHoldWithoutPdDriftsLessThanAMicroradian) {
  ShippedRobot r;
  Plant plant(r.description, r.profile.X_WB, PhysicsConfig{});
  RobotModelOptions o;
  o.X_WB = r.profile.X_WB;
  RobotModel model(r.description, o);
  plant.SetState(r.q_home, Eigen::VectorXd::Zero(r.q_home.size()));
  Eigen::VectorXd g(r.q_home.size());
  for (int i = 0; i < 2000; ++i) {  // 2 s
    model.Gravity(plant.q(), g);
    plant.SetJointTorques(g);
    plant.Step();
  }
  const double drift = (plant.q() - r.q_home).cwiseAbs().maxCoeff();
  EXPECT_LT(drift, 1e-6) << "max joint drift after 2 s [rad]";
  RecordProperty("gravity_hold_drift_rad", std::to_string(drift));
}

// computed_torque on the Bullet plant, the controller on its own KDL model: after a step of the
// joint reference (at rest) every joint's error follows the sampled loop of e'' + Kd e' + Kp e = 0,
// v+ = v - dt (Kp e + Kd v), e+ = e + dt v+, and so the continuous second-order response within the
// sampling error, decoupled although the arm's inertia couples every joint.
TEST(SimulationValidation, ComputedTorqueStepOnThePlantFollowsTheErrorDynamics) {
  ShippedRobot r;
  Plant plant(r.description, r.profile.X_WB, PhysicsConfig{});
  RobotModelOptions o;
  o.X_WB = r.profile.X_WB;
  const RobotModel model(r.description, o);
  const int n = static_cast<int>(r.q_home.size());
  const double dt = 1e-3, w = 2 * M_PI * 10.0, zeta = 0.7, wd = w * std::sqrt(1 - zeta * zeta);
  ControllerConfig c;
  c.type = ControllerType::kComputedTorque;
  c.kp = Eigen::VectorXd::Constant(n, w * w);
  c.kd = Eigen::VectorXd::Constant(n, 2 * zeta * w);
  c.q_home = r.q_home;
  EmbeddedController ctrl(model, c);
  Eigen::VectorXd e0(n);
  for (int i = 0; i < n; ++i) e0[i] = (i % 2 ? -2e-3 : 3e-3);  // [rad]
  const Eigen::VectorXd q_ref = r.q_home + e0, zero = Eigen::VectorXd::Zero(n);
  plant.SetState(r.q_home, zero);
  Eigen::VectorXd e_d = e0, v_d = zero;
  double worst_discrete = 0, worst_continuous = 0;
  for (int k = 0; k <= 300; ++k) {
    const Eigen::VectorXd e = q_ref - plant.q();
    const double t = k * dt;
    const Eigen::VectorXd analytic =
        e0 * (std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta * w / wd * std::sin(wd * t)));
    worst_discrete = std::max(worst_discrete, ((e - e_d).array() / e0.array()).abs().maxCoeff());
    worst_continuous = std::max(worst_continuous, ((e - analytic).array() / e0.array()).abs().maxCoeff());
    ASSERT_EQ(ctrl.Compute(plant.q(), plant.qd(), q_ref, zero, zero, zero), ControllerStatus::kOk);
    ASSERT_EQ(ctrl.acceleration_scale(), 1.0) << k;
    plant.SetJointTorques(ctrl.tau());
    plant.Step();
    const Eigen::VectorXd v_next = v_d - dt * (w * w * e_d + 2 * zeta * w * v_d);
    e_d += dt * v_next;
    v_d = v_next;
  }
  EXPECT_LT(worst_discrete, 1e-9);    // relative to each joint's step (measured 3.5e-13: Bullet's step is this loop)
  EXPECT_LT(worst_continuous, 0.05);  // the 1 kHz sampling, O(w dt) (measured 0.023) ...
  EXPECT_GT(worst_continuous, 1e-3);  // ... which is visible: the comparison is not vacuous
  EXPECT_LT((q_ref - plant.q()).cwiseAbs().maxCoeff(), 1e-3 * e0.cwiseAbs().maxCoeff());
  RecordProperty("computed_torque_plant_vs_sampled_loop", io::ShortNumberText(worst_discrete));
  RecordProperty("computed_torque_plant_vs_continuous", std::to_string(worst_continuous));
}

TEST(SimulationValidation, NominalTrackingWithoutContactIsBelowOneMillimetreRms) {
  const Scenario s = Wood({ParseOverride("obstacle.type=none"), ParseOverride("duration=4.5")});
  Simulation sim(s);
  const SimulationResult r = sim.Run();
  ASSERT_TRUE(r.ok()) << r.status;
  EXPECT_LT(r.metrics.tracking_rms_before_contact, 1e-3);
  // ...and the point ends where the nominal ends.
  EXPECT_LT((r.record.ticks.back().s - s.trajectory.end).norm(), 1e-3);
  RecordProperty("tracking_rms_m", std::to_string(r.metrics.tracking_rms_before_contact));
}

TEST(SimulationValidation, SpeedAtFirstTouchIsTheRequestedContactVelocity) {
  for (double v : {0.1, 0.2}) {
    const Scenario s = Wood({ParseOverride("trajectory.contact_velocity=" + std::to_string(v)),
                             ParseOverride("duration=3")});
    Simulation sim(s);
    const SimulationResult r = sim.Run();
    ASSERT_TRUE(r.ok()) << r.status;
    ASSERT_FALSE(std::isnan(r.metrics.t_contact));
    const auto& ticks = r.record.ticks;
    const std::size_t i = static_cast<std::size_t>(std::lround(r.metrics.t_contact / s.physics.dt));
    ASSERT_GT(i, 2u);
    const double speed = (ticks[i - 1].s - ticks[i - 2].s).norm() / s.physics.dt;
    EXPECT_NEAR(speed, v, 0.05 * v) << "contact velocity " << v;
  }
}

TEST(SimulationValidation, SensorForcePointsAwayFromTheObstacle) {
  Simulation sim(Wood({ParseOverride("duration=2.4")}));
  const SimulationResult r = sim.Run();
  ASSERT_TRUE(r.ok()) << r.status;
  ASSERT_GT(r.metrics.true_sensors.norm, 1.0);
  for (const run_folder::TickSample& k : r.record.ticks) {
    if (k.f_true.norm() < 0.5) continue;
    // The surface faces +y: the environment pushes the robot along +y.
    EXPECT_GT(k.f_true.y(), 0.8 * k.f_true.norm()) << "t = " << k.t;
    EXPECT_GT(k.contact_normal.y(), 0.99) << "t = " << k.t;
  }
}

// A fingertip pressed statically into a compliant box: F = k * depth, and the controller's torques
// balance the contact force: tau_pd + J^T F = 0 with tau_pd = tau - G(q).
TEST(SimulationValidation, StaticPressGivesStiffnessTimesDepthAndTorqueBalance) {
  const double k_box = 2.0e4, k_dome = 2.0e4;  // in series: 1e4 N/m
  // The nominal ends with the dome 2 mm inside the face (face y = -0.013, dome centre commanded to
  // y = -0.005, radius 10 mm): the position controller presses and stays.
  const Scenario s = Wood({ParseOverride("strategy.type=none"), ParseOverride("duration=4.5"),
                           ParseOverride("trajectory.end=[-0.852,-0.005,0.501]"),
                           ParseOverride("trajectory.duration=2.0"),
                           ParseOverride("obstacle.box.stiffness=" + std::to_string(k_box)),
                           ParseOverride("obstacle.box.damping=50"),
                           ParseOverride("sensor.dome_stiffness=" + std::to_string(k_dome))});
  Simulation sim(s);
  const SimulationResult r = sim.Run();
  ASSERT_TRUE(r.ok()) << r.status;
  const run_folder::TickSample& k = r.record.ticks.back();
  const double k_series = 1.0 / (1.0 / k_box + 1.0 / k_dome);
  ASSERT_GT(k.penetration, 1e-5);
  // The normal component (the face normal is +y) is the spring; the rest is static friction.
  EXPECT_NEAR(k.f_true.y(), k_series * k.penetration, 0.05 * k.f_true.y())
      << "F = " << k.f_true.transpose() << " N, depth " << k.penetration << " m";
  EXPECT_LE(std::hypot(k.f_true.x(), k.f_true.z()), 0.7 * k.f_true.y() + 1e-9) << "beyond the friction cone";
  RecordProperty("static_press_force_N", std::to_string(k.f_true.y()));
  RecordProperty("static_press_k_depth_N", std::to_string(k_series * k.penetration));

  ShippedRobot robot;
  RobotModelOptions o;
  o.X_WB = robot.profile.X_WB;
  RobotModel model(robot.description, o);
  const std::size_t n = r.record.joint_names.size();
  const std::size_t last = r.record.ticks.size() - 1;
  Eigen::VectorXd q(n), tau(n);
  for (std::size_t j = 0; j < n; ++j) {
    q[static_cast<Eigen::Index>(j)] = r.record.q[last * n + j];
    tau[static_cast<Eigen::Index>(j)] = r.record.tau[last * n + j];
  }
  const int link = robot.description.LinkIndex(robot.profile.controlled_link);
  const Eigen::MatrixXd J = model.PointJacobian(q, link, robot.profile.controlled_offset);
  const Eigen::VectorXd residual = (tau - model.Gravity(q)) + J.transpose() * k.f_true;
  const double scale = (J.transpose() * k.f_true).norm();
  EXPECT_LT(residual.norm(), 0.05 * scale) << "residual " << residual.transpose() << " N m";
  RecordProperty("torque_balance_relative_residual", std::to_string(residual.norm() / scale));
}

TEST(SimulationValidation, TwoRunsAreBitIdentical) {
  const Scenario s = Wood({ParseOverride("duration=2.5")});
  Simulation a(s), b(s);
  const SimulationResult ra = a.Run(), rb = b.Run();
  ASSERT_EQ(ra.record.ticks.size(), rb.record.ticks.size());
  for (std::size_t i = 0; i < ra.record.ticks.size(); ++i) {
    const run_folder::TickSample &x = ra.record.ticks[i], &y = rb.record.ticks[i];
    ASSERT_EQ(x.s, y.s) << i;
    ASSERT_EQ(x.sd, y.sd) << i;
    ASSERT_EQ(x.f_meas, y.f_meas) << i;
    ASSERT_EQ(x.f_true, y.f_true) << i;
  }
  EXPECT_EQ(ra.record.q, rb.record.q);
  EXPECT_EQ(ra.record.tau, rb.record.tau);
}

// The rigid hand lumped into the flange's Bullet body (the sensor links too, as
// contact links with their own material and reading) moves the robot as one Bullet link per URDF link does: the whole wood run, the
// impact, the shaper's reaction and the retreat included, in both the free approach and contact.
TEST(SimulationValidation, LumpedRigidHandGivesThePerLinkFingertipTrajectory) {
  const SimulationResult lumped = Simulation(Wood({ParseOverride("record.pose_rate=0")})).Run();
  const SimulationResult per_link =
      Simulation(Wood({ParseOverride("record.pose_rate=0"), ParseOverride("hand.rigid=per_link")})).Run();
  ASSERT_TRUE(lumped.ok() && per_link.ok()) << lumped.status << " / " << per_link.status;
  ASSERT_GT(lumped.metrics.true_sensors.norm, 5.0);  // the run does hit the wood
  ASSERT_EQ(lumped.record.ticks.size(), per_link.record.ticks.size());
  double worst_s = 0.0, worst_f = 0.0;
  int contact_ticks = 0;
  for (std::size_t i = 0; i < lumped.record.ticks.size(); ++i) {
    const run_folder::TickSample &x = lumped.record.ticks[i], &y = per_link.record.ticks[i];
    worst_s = std::max(worst_s, (x.s - y.s).norm());
    worst_f = std::max(worst_f, (x.f_true - y.f_true).norm());
    ASSERT_EQ(x.contact, y.contact) << i;
    contact_ticks += x.contact;
  }
  EXPECT_GT(contact_ticks, 5);
  EXPECT_LE(worst_s, 1e-9) << "fingertip [m]";
  EXPECT_LE(worst_f, 1e-5) << "sensor force [N]";
  RecordProperty("worst_fingertip_difference_m", std::to_string(worst_s));
}

// Compliant fingers (each finger joint under its own position loop in the plant)
// give under the impact on the wood: a lower peak than the frozen hand at the same step. The arm's
// controller model is the same lumped hand either way (7 dofs).
TEST(SimulationValidation, CompliantFingersLowerTheImpactPeak) {
  auto run = [](const char* fingers) {
    Simulation sim(Wood({ParseOverride("duration=2.6"), ParseOverride("record.pose_rate=0"),
                         ParseOverride("physics.bullet.substeps=2"), ParseOverride(std::string("hand.fingers=") + fingers)}));
    EXPECT_EQ(sim.facts().num_dofs, 7);
    return sim.Run();
  };
  const SimulationResult frozen = run("frozen"), compliant = run("compliant");
  ASSERT_TRUE(frozen.ok() && compliant.ok()) << frozen.status << " / " << compliant.status;
  ASSERT_GT(frozen.metrics.true_sensors.norm, 5.0);
  ASSERT_GT(compliant.metrics.true_sensors.norm, 1.0);
  EXPECT_LT(compliant.metrics.true_sensors.norm, 0.9 * frozen.metrics.true_sensors.norm)
      << "compliant " << compliant.metrics.true_sensors.norm << " N, frozen " << frozen.metrics.true_sensors.norm << " N";
  RecordProperty("peak_frozen_N", std::to_string(frozen.metrics.true_sensors.norm));
  RecordProperty("peak_compliant_N", std::to_string(compliant.metrics.true_sensors.norm));
}

// The plant's finger loop is explicit: a step too long for the finger's inertia is refused at set-up
// (exit 2), naming the key and the substeps that would do.
TEST(SimulationSetup, CompliantFingersTooStiffForTheStepAreABadInput) {
  try {
    Simulation sim(Wood({ParseOverride("hand.fingers=compliant")}));  // 1 substep of 1 ms
    FAIL() << "accepted";
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hand.fingers"), std::string::npos) << m;
    EXPECT_NE(m.find("physics.bullet.substeps >= 2"), std::string::npos) << m;
  }
}

TEST(SimulationValidation, WithoutAReactionThePeakForceIsManyTimesTheShapers) {
  const SimulationResult shaped = Simulation(Wood({ParseOverride("duration=3")})).Run();
  const SimulationResult none =
      Simulation(Wood({ParseOverride("duration=3"), ParseOverride("strategy.type=none")})).Run();
  ASSERT_TRUE(shaped.ok()) << shaped.status;
  // `none` keeps pushing toward the end point 87 mm behind the surface: the force grows until the
  // joints saturate or the run ends; "many times" is taken as at least 5x.
  EXPECT_GT(none.metrics.true_sensors.norm, 5.0 * shaped.metrics.true_sensors.norm)
      << "none " << none.metrics.true_sensors.norm << " N, shaper " << shaped.metrics.true_sensors.norm << " N";
}

// On the Bullet plant (not the model): with the controller's exact model, computed_torque's error
// obeys e'' + Kd e' + Kp e = (sampling residual only), so the fingertip follows the 0.3 m/s quintic
// to micrometres; pd_gravity, with no feedforward, lags by about a millimetre.
TEST(SimulationValidation, ComputedTorqueTracksTheNominalToMicrometres) {
  auto rms = [](const char* type) {
    const Scenario s = Wood({ParseOverride("obstacle.type=none"), ParseOverride("duration=1.6"),
                             ParseOverride("trajectory.contact_velocity=0.3"),
                             ParseOverride(std::string("controller.type=") + type)});
    const SimulationResult r = Simulation(s).Run();
    EXPECT_TRUE(r.ok()) << r.status;
    return r.metrics.tracking_rms_before_contact;
  };
  const double ct = rms("computed_torque"), pd = rms("pd_gravity");
  EXPECT_LT(ct, 2e-6);   // measured 0.2 um
  EXPECT_GT(pd, 5e-4);   // measured 1.17 mm
  RecordProperty("computed_torque_tracking_rms_m", io::ShortNumberText(ct));
  RecordProperty("pd_gravity_tracking_rms_m", io::ShortNumberText(pd));
}

// computed_torque's gains come from controller.bandwidth and damping_ratio; a sampled loop they
// make unstable is refused before anything runs, naming the keys and the bound.
TEST(SimulationSetup, AComputedTorqueBandwidthBeyondTheSampledLoopIsABadInput) {
  try {
    Simulation sim(Wood({ParseOverride("controller.bandwidth=100")}));  // dt 2 zeta w = 0.88 > 0.5
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("wood_contact.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("dt*Kd = 0.879646 exceeds max_damping_number 0.5"), std::string::npos) << what;
    EXPECT_NE(what.find("controller.bandwidth = 100 Hz"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_NO_THROW(Simulation(Wood({ParseOverride("controller.bandwidth=50")})));  // 0.44: allowed
}

TEST(SimulationSetup, UnreachableStartIsABadInput) {
  try {
    Simulation sim(Wood({ParseOverride("trajectory.start=[3,0,0.5]")}));
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'trajectory.start': value '[3, 0, 0.5]' is unreachable"),
              std::string::npos)
        << e.what();
  }
}

// Moving the contact to another axis is a scenario change only. The finger points along -y; its
// dome (r 10 mm) stands 3 mm proud of the finger (r 7 mm), so a small block below (surface facing
// +z) or beside it (facing +x) is touched by the dome first.
struct AxisCase {
  const char* start;
  const char* end;
  const char* center;
  const char* size;
  int axis;  // the surface normal's world axis (+)
};

void PrintTo(const AxisCase& c, std::ostream* os) { *os << "surface normal axis " << c.axis; }

class ContactAxis : public ::testing::TestWithParam<AxisCase> {};

TEST_P(ContactAxis, NeedsNoCodeChange) {
  const AxisCase& c = GetParam();
  const Scenario s = Wood({ParseOverride(std::string("trajectory.start=") + c.start),
                           ParseOverride(std::string("trajectory.end=") + c.end),
                           ParseOverride(std::string("obstacle.box.center=") + c.center),
                           ParseOverride(std::string("obstacle.box.size=") + c.size),
                           ParseOverride("duration=3")});
  Simulation sim(s);
  const SimulationResult r = sim.Run();
  ASSERT_TRUE(r.ok()) << r.status;
  ASSERT_FALSE(std::isnan(r.metrics.t_contact)) << "no contact";
  ASSERT_FALSE(std::isnan(r.metrics.t_detect)) << "no detection";
  const auto& ticks = r.record.ticks;
  const std::size_t i = static_cast<std::size_t>(std::lround(r.metrics.t_contact / s.physics.dt));
  EXPECT_GT(ticks[i].contact_normal[c.axis], 0.95) << "first-touch normal " << ticks[i].contact_normal.transpose();
  EXPECT_GT(r.metrics.true_sensors.axis[c.axis], 0.6 * r.metrics.true_sensors.norm);
  EXPECT_GT(r.metrics.retraction_max, 0.0);  // the shaper yielded along the new normal
  EXPECT_LT(r.metrics.true_sensors.norm, 100.0);
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, ContactAxis,
    ::testing::Values(AxisCase{"[-0.852,0.094,0.56]", "[-0.852,0.094,0.46]", "[-0.852,0.089,0.479]",
                               "[0.03,0.05,0.02]", 2},
                      AxisCase{"[-0.80,0.094,0.501]", "[-0.90,0.094,0.501]", "[-0.872,0.089,0.501]",
                               "[0.02,0.05,0.03]", 0}),
    [](const auto& p) { return p.param.axis == 2 ? std::string("SurfaceFacingZ") : std::string("SurfaceFacingX"); });

}  // namespace
}  // namespace refshape::sim

namespace refshape::sim {
namespace {

// Robot profiles: a sensor's `radius` is its collision sphere, centred at the link
// origin (robots/README.md). The shipped arm + tool, copied to a scratch folder and edited.
class SensorSphere : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("refshape_sensor_sphere_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const fs::path arm = kSource / "robots" / "lwr4plus";
    urdf_ = Read(arm / "lwr4plus_tool.urdf");
    for (std::size_t at = 0; (at = urdf_.find("filename=\"meshes/", at)) != std::string::npos;)
      urdf_.replace(at, 17, "filename=\"" + (arm / "meshes").string() + "/");
    profile_ = Read(arm / "profile.yaml");
    Replace(&profile_, "urdf: lwr4plus_tool.urdf", "urdf: robot.urdf");
  }
  void TearDown() override { fs::remove_all(dir_); }

 public:
  static std::string Read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static void Replace(std::string* text, const std::string& from, const std::string& to) {
    const std::size_t at = text->find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text->replace(at, from.size(), to);
  }

 protected:
  // The tool sensor's <collision> element.
  static constexpr const char* kSensorCollision =
      "<collision><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><geometry><sphere "
      "radius=\"0.01\"/></geometry></collision>\n"
      "  </link>\n  <joint name=\"lwr_a1\"";
  // The wood scenario with the profile as written now.
  Scenario Write(std::vector<Override> extra = {}) {
    std::ofstream(dir_ / "robot.urdf") << urdf_;
    std::ofstream(dir_ / "profile.yaml") << profile_;
    extra.push_back(ParseOverride("robot=" + (dir_ / "profile.yaml").string()));
    return Wood(extra);
  }
  std::string SetupError() {
    try {
      Simulation sim(Write());
    } catch (const io::InputError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "the simulation was set up";
    return "";
  }

  fs::path dir_;
  std::string urdf_, profile_;
};

TEST_F(SensorSphere, ALinkWithoutCollisionGetsTheProfilesSphere) {
  // Before: exit 1, "Plant::SetLinkContactMaterial: link 'tool_sensor' has no collision geometry".
  // The created sphere is the one the shipped URDF declares, so the run is the same, bit for bit.
  const SimulationResult shipped = Simulation(Write({ParseOverride("duration=3")})).Run();
  Replace(&urdf_, kSensorCollision, "</link>\n  <joint name=\"lwr_a1\"");
  const SimulationResult created = Simulation(Write({ParseOverride("duration=3")})).Run();
  ASSERT_TRUE(shipped.ok() && created.ok()) << shipped.status << " / " << created.status;
  EXPECT_GT(shipped.metrics.true_sensors.norm, 1.0);  // it touched the wood
  EXPECT_EQ(created.metrics.true_sensors.norm, shipped.metrics.true_sensors.norm);
  EXPECT_EQ(created.metrics.t_detect, shipped.metrics.t_detect);
  // A smaller declared radius makes a smaller dome: it touches later.
  Replace(&profile_, "radius: 0.01}", "radius: 0.005}");
  const SimulationResult small = Simulation(Write({ParseOverride("duration=3")})).Run();
  ASSERT_TRUE(small.ok()) << small.status;
  EXPECT_GT(small.metrics.t_detect, shipped.metrics.t_detect);
}

TEST_F(SensorSphere, ARadiusOtherThanTheUrdfSphereIsRefused) {
  Replace(&profile_, "radius: 0.01}", "radius: 0.012}");
  EXPECT_EQ(SetupError(),
            (dir_ / "profile.yaml").string() +
                ":9: key 'sensors[0].radius': value '0.012' differs from the collision sphere of "
                "link 'tool_sensor' of " +
                (dir_ / "robot.urdf").string() +
                " (radius 0.01 m); allowed: the URDF's radius 0.01 m, or a link without "
                "<collision> (the profile's sphere is then created)");
}

TEST_F(SensorSphere, ASensorLinkWithoutACentredSphereIsRefused) {
  Replace(&urdf_, kSensorCollision,
          "<collision><origin xyz=\"0 0 0.002\" rpy=\"0 0 0\"/><geometry><sphere "
          "radius=\"0.01\"/></geometry>"
          "</collision><collision><geometry><box size=\"0.02 0.02 0.02\"/></geometry></collision>\n"
          "  </link>\n  <joint name=\"lwr_a1\"");
  const std::string e = SetupError();
  EXPECT_NE(e.find((dir_ / "profile.yaml").string() + ":9: key 'sensors[0].radius': value '0.01'"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("link 'tool_sensor' of " + (dir_ / "robot.urdf").string() +
                   " does not have: its <collision> is sphere, box, with no sphere centred at the "
                   "link origin"),
            std::string::npos)
      << e;
}

TEST_F(SensorSphere, AnUnknownSensorLinkNamesTheProfileLine) {
  Replace(&profile_, "link: tool_sensor, radius", "link: tool_tip, radius");
  EXPECT_NE(
      SetupError().find("profile.yaml:9: key 'sensors[0].link': value 'tool_tip' is not a link of"),
      std::string::npos);
}

TEST(SimulationSetup, AMimicFollowerAmongTheArmJointsIsRefused) {
  // The plant couples ffj1 to ffj2; the embedded controller would drive them as independent joints.
  const fs::path src = kSource / "robots" / "lwr4plus_shadow_lite";
  std::string p = SensorSphere::Read(src / "profile.yaml");
  SensorSphere::Replace(&p, "urdf: lwr4plus_shadow_lite.urdf",
                        "urdf: " + (src / "lwr4plus_shadow_lite.urdf").string());
  SensorSphere::Replace(&p, "  ffj2: 0.0\n  ffj1: 0.0\n", "");
  SensorSphere::Replace(&p, "lwr_a6]", "lwr_a6, ffj2, ffj1]");
  SensorSphere::Replace(&p, "  lwr_a6: -1.280321284282\n",
                        "  lwr_a6: -1.280321284282\n  ffj2: 0.0\n  ffj1: 0.0\n");
  SensorSphere::Replace(&p, "120.0]", "120.0, 0.01, 0.01]");
  SensorSphere::Replace(&p, "0.8]", "0.8, 0.0001, 0.0001]");
  const fs::path file = fs::temp_directory_path() /
                        ("refshape_mimic_profile_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << p;
  try {
    Simulation sim(Wood({ParseOverride("robot=" + file.string())}));
    ADD_FAILURE() << "set up";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() +
                                         ": key 'arm_joints': value 'ffj1' follows joint 'ffj2' "
                                         "through <mimic>"),
              std::string::npos)
        << e.what();
  }
  fs::remove(file);
}

}  // namespace
}  // namespace refshape::sim
