// The engine-neutral world, the plant factory and the obstacle-kind descriptors (both engines), and
// the MuJoCo plant: its generated model (links by name, inertials as the description's), gravity hold,
// F = k depth at rest, and whole scenarios on physics.engine: mujoco.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "refshape/io/input_error.h"
#include "refshape/sim/obstacle_kind.h"
#include "refshape/sim/plant.h"
#include "refshape/sim/plant_factory.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/run_scenario.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/urdf_loader.h"
#include "sim/plant_test_util.h"
#ifdef REFSHAPE_HAVE_MUJOCO
#include "refshape/sim/mujoco_plant.h"
#endif

namespace refshape::sim {
namespace {

using testing::WriteFile;

constexpr double kG = 9.81;
constexpr double kTipMass = 0.05;  // [kg], the slider's 10 mm tip

// A 1-dof vertical slider whose tip (a 10 mm sphere) just touches a box top at q = 0 (base at
// z = 0.2, box top at z = 0.19).
std::string EngineSliderUrdf() {
  return "<robot name=\"slider\">\n<link name=\"base\">" +
         testing::InertialXml(1.0, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") +
         "</link>\n<link name=\"tip\">" + testing::InertialXml(kTipMass, "0 0 0", "0 0 0", "1e-5 0 0 1e-5 0 1e-5") +
         "<collision><geometry><sphere radius=\"0.01\"/></geometry></collision></link>\n"
         "<joint name=\"lift\" type=\"prismatic\"><parent link=\"base\"/><child link=\"tip\"/><axis xyz=\"0 0 "
         "1\"/><limit lower=\"-0.5\" upper=\"0.5\" effort=\"100\" velocity=\"1\"/></joint>\n</robot>\n";
}

World SliderWorld(Engine engine) {
  World w;
  w.robot = LoadRobotDescription(WriteFile(std::string("slider_") + std::string(io::ChoiceName<Engine>(kEngineNames, engine)) + ".urdf",
                                           EngineSliderUrdf()));
  w.X_WB = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.2));
  w.link_materials.push_back({"tip", OptoForceDomeMaterial()});
  ObstacleConfig box;
  box.type = ObstacleType::kBox;
  box.box.center = Eigen::Vector3d(0, 0, 0.19 - 0.05);
  box.box.size = Eigen::Vector3d(0.3, 0.3, 0.1);
  box.box.stiffness = 5e5;
  box.box.damping = 200;
  box.box.friction = 0.7;
  w.obstacles.push_back(box);
  return w;
}

PhysicsConfig PhysicsOn(Engine engine) {
  PhysicsConfig p;
  p.engine = engine;
  return p;
}

TEST(PlantFactory, BulletPlantFromTheWorldIsTheHandBuiltPlantBitForBit) {
  const World w = SliderWorld(Engine::kBullet);
  std::unique_ptr<EnginePlant> made = MakePlant(w, PhysicsOn(Engine::kBullet));
  Plant hand(w.robot, w.X_WB, PhysicsConfig{});
  hand.SetLinkContactMaterial(w.robot.LinkIndex("tip"), OptoForceDomeMaterial());
  hand.AddStaticBox(w.obstacles[0].box);
  hand.SetState(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  for (int s = 0; s < 300; ++s) {
    const Eigen::VectorXd tau = Eigen::VectorXd::Constant(1, -3.0 * std::sin(0.01 * s));
    ASSERT_TRUE(made->SetJointTorques(tau));
    ASSERT_TRUE(hand.SetJointTorques(tau));
    made->Step();
    hand.Step();
  }
  EXPECT_EQ(made->q()[0], hand.q()[0]);
  EXPECT_EQ(made->LinkContact(1).F_W, hand.LinkContact(1).F_W);
  EXPECT_TRUE(made->LinkContact(1).in_contact);
}

TEST(PlantFactory, ListsBothEnginesAndRefusesOneThisBuildLacks) {
  ASSERT_EQ(EngineKinds().size(), 2u);
  EXPECT_EQ(EngineKinds()[0].name, "bullet");
  EXPECT_EQ(EngineKinds()[1].name, "mujoco");
  EXPECT_TRUE(EngineKinds()[0].available);
  for (const EngineKind& k : EngineKinds()) {
    if (k.available) continue;
    const World w = SliderWorld(Engine::kBullet);
    try {
      MakePlant(w, PhysicsOn(k.engine), "s.yaml");
      ADD_FAILURE() << "no error";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("physics.engine"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bullet"), std::string::npos) << e.what();
    }
  }
}

TEST(ObstacleKinds, OneDescriptorPerTypeWithItsVisualAndRegion) {
  ASSERT_EQ(ObstacleKinds().size(), kObstacleTypeNames.size());
  for (std::size_t i = 0; i < kObstacleTypeNames.size(); ++i) {
    EXPECT_EQ(ObstacleKinds()[i].type, kObstacleTypeNames[i].first);
    EXPECT_EQ(ObstacleKinds()[i].name, kObstacleTypeNames[i].second);
  }
  ObstacleConfig c;
  EXPECT_EQ(ObstacleKindOf(ObstacleType::kForearm).iso_region, "lower_arm");
  EXPECT_EQ(ObstacleKindOf(ObstacleType::kBox).iso_region, "none");
  EXPECT_EQ(ObstacleKindOf(ObstacleType::kForearm).scene_body(c)->name, "forearm_proxy");
  EXPECT_EQ(ObstacleKindOf(ObstacleType::kForearm).scene_body(c)->visuals[0].type,
            run_folder::Visual::Type::kCapsule);
  EXPECT_EQ(ObstacleKindOf(ObstacleType::kBox).scene_body(c)->visuals[0].size, c.box.size);
  EXPECT_FALSE(ObstacleKindOf(ObstacleType::kNone).scene_body(c).has_value());
  c.forearm.motion.profile = MotionProfile::kCsv;
  c.forearm.motion.file = "m.csv";
  ASSERT_EQ(ObstacleKindOf(ObstacleType::kForearm).inputs(c).size(), 1u);
  EXPECT_TRUE(ObstacleKindOf(ObstacleType::kBox).inputs(c).empty());
  // A kind without a body builds nothing on any engine.
  World w = SliderWorld(Engine::kBullet);
  w.obstacles[0].type = ObstacleType::kNone;
  std::unique_ptr<EnginePlant> p = MakePlant(w, PhysicsOn(Engine::kBullet));
  EXPECT_EQ(p->ObstacleContact(0).num_points, 0);
}

TEST(PhysicsKeys, EngineSettingsLiveUnderTheirEngine) {
  const std::string yaml = ResolvedScenarioYaml(Scenario{});
  EXPECT_NE(yaml.find("engine: bullet"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("bullet:"), std::string::npos);
  EXPECT_NE(yaml.find("mujoco:"), std::string::npos);
  const std::filesystem::path dir = testing::TestDir();
  const std::filesystem::path f = WriteFile("old_keys.yaml", "physics: {substeps: 2}\n");
  try {
    LoadScenario(f);
    ADD_FAILURE() << "the old key was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("substeps"), std::string::npos) << e.what();
  }
  const std::filesystem::path g = WriteFile("bad_engine.yaml", "physics: {engine: ode}\n");
  try {
    LoadScenario(g);
    ADD_FAILURE() << "engine ode was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bullet"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mujoco"), std::string::npos) << e.what();
  }
}


// The analytic impact of the wood set-up (docs/simulator.md "Two engines"): the fingertip stuck by
// friction moves the arm's effective mass m = 6.177 kg (A^-1 at the first-contact configuration of the
// shipped wood run) at 0.1 m/s into the dome (2e4 N/m) in series with the wood (5e5 N/m):
// k = 19 231 N/m, c = 18.79 N s/m. Here as a 1-dof slider of that mass, gravity off, on each engine at
// the shipped 1 ms step, against the Kelvin-Voigt peak integrated finely (RK4 at 1 us).
double KelvinVoigtPeak(double m, double k, double c, double v0) {
  double x = 0.0, v = v0, peak = 0.0;
  const double h = 1e-6;
  auto acc = [&](double xx, double vv) { return -std::max(0.0, k * xx + c * vv) / m; };
  for (int i = 0; i < 200000 && x >= 0.0; ++i) {
    const double a1 = acc(x, v), v1 = v;
    const double a2 = acc(x + 0.5 * h * v1, v + 0.5 * h * a1), v2 = v + 0.5 * h * a1;
    const double a3 = acc(x + 0.5 * h * v2, v + 0.5 * h * a2), v3 = v + 0.5 * h * a2;
    const double a4 = acc(x + h * v3, v + h * a3), v4 = v + h * a3;
    x += h / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
    v += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    peak = std::max(peak, std::max(0.0, k * x + c * v));
  }
  return peak;
}

double ImpactPeakOn(Engine engine) {
  constexpr double kMass = 6.177;
  World w;
  w.robot = LoadRobotDescription(WriteFile(
      std::string("impact_") + std::string(io::ChoiceName<Engine>(kEngineNames, engine)) + ".urdf",
      "<robot name=\"impact\">\n<link name=\"base\">" +
          testing::InertialXml(1.0, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") + "</link>\n<link name=\"tip\">" +
          testing::InertialXml(kMass, "0 0 0", "0 0 0", "0.01 0 0 0.01 0 0.01") +
          "<collision><geometry><sphere radius=\"0.01\"/></geometry></collision></link>\n"
          "<joint name=\"lift\" type=\"prismatic\"><parent link=\"base\"/><child link=\"tip\"/><axis xyz=\"0 0 "
          "1\"/><limit lower=\"-0.5\" upper=\"0.5\" effort=\"100\" velocity=\"1\"/></joint>\n</robot>\n"));
  w.X_WB = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.2));
  w.link_materials.push_back({"tip", OptoForceDomeMaterial()});
  ObstacleConfig box;
  box.box.center = Eigen::Vector3d(0, 0, 0.19 - 0.05 - 0.000475);  // 0.475 mm below the tip
  box.box.size = Eigen::Vector3d(0.3, 0.3, 0.1);
  box.box.stiffness = 5e5;
  box.box.damping = 200;
  box.box.friction = 0.7;
  w.obstacles.push_back(box);
  w.q0 = Eigen::VectorXd::Zero(1);
  w.qd0 = Eigen::VectorXd::Constant(1, -0.1);
  PhysicsConfig p = PhysicsOn(engine);
  p.gravity = 0.0;
  std::unique_ptr<EnginePlant> plant = MakePlant(w, p);
  double peak = 0.0;
  for (int s = 0; s < 200; ++s) {
    plant->SetJointTorques(Eigen::VectorXd::Zero(1));
    plant->Step();
    peak = std::max(peak, plant->LinkContact(1).F_W.z());
  }
  return peak;
}

TEST(EngineImpact, PeakForceOfTheWoodImpactAgainstKelvinVoigt) {
  const double k = 1.0 / (1.0 / 2e4 + 1.0 / 5e5);
  const double c = 20.0 * std::pow(5e5 / 5.2e5, 2) + 200.0 * std::pow(2e4 / 5.2e5, 2);
  const double ref = KelvinVoigtPeak(6.177, k, c, 0.1);
  EXPECT_NEAR(ref, 33.09, 0.01);
  const double bullet = ImpactPeakOn(Engine::kBullet);
  std::cout << "[ measured ] impact 0.1 m/s, m = 6.177 kg, k = " << k << " N/m, c = " << c
            << " N s/m: Kelvin-Voigt peak " << ref << " N; Bullet " << bullet << " N ("
            << 100 * (bullet - ref) / ref << " %)";
  EXPECT_NEAR(bullet, ref, 0.05 * ref);  // its implicit spring at 1 ms: -3.6 % (docs/simulator.md)
#ifdef REFSHAPE_HAVE_MUJOCO
  const double mujoco = ImpactPeakOn(Engine::kMujoco);
  std::cout << "; MuJoCo " << mujoco << " N (" << 100 * (mujoco - ref) / ref << " %)";
  EXPECT_NEAR(mujoco, ref, 0.03 * ref);
#endif
  std::cout << "\n";
}

#ifdef REFSHAPE_HAVE_MUJOCO

std::filesystem::path ShippedUrdf() {
  return std::filesystem::path(REFSHAPE_SOURCE_DIR) / "robots/lwr4plus_shadow_lite/lwr4plus_shadow_lite.urdf";
}

TEST(MujocoModel, EveryLinkIsABodyOfItsNameWithTheDescriptionsInertial) {
  World w;
  w.robot = LoadRobotDescription(ShippedUrdf());
  MujocoPlant plant(w, PhysicsOn(Engine::kMujoco));
  plant.SetState(Eigen::VectorXd::Zero(plant.num_dofs()), Eigen::VectorXd::Zero(plant.num_dofs()));
  EXPECT_EQ(plant.num_bodies(), static_cast<int>(w.robot.links.size()) + 1);  // + the world body
  double worst_I = 0.0, worst_m = 0.0, worst_c = 0.0;
  for (std::size_t l = 0; l < w.robot.links.size(); ++l) {
    const Inertial& in = w.robot.links[l].inertial;
    const int li = static_cast<int>(l);
    EXPECT_NE(plant.model_xml().find("<body name=\"" + w.robot.links[l].name + "\""), std::string::npos);
    worst_m = std::max(worst_m, std::abs(plant.LinkMass(li) - in.mass));
    if (in.mass <= 0) continue;
    const Eigen::Matrix3d I_L = in.origin.rotation() * in.inertia * in.origin.rotation().transpose();
    worst_I = std::max(worst_I, (plant.LinkInertia(li) - I_L).norm() / I_L.norm());
    worst_c = std::max(worst_c, (plant.LinkCom(li) - in.origin.translation()).norm());
  }
  EXPECT_LT(worst_m, 1e-12);
  EXPECT_LT(worst_I, 1e-9);
  EXPECT_LT(worst_c, 1e-12);
  std::cout << "[ measured ] MuJoCo model of " << w.robot.links.size() << " links: mass " << worst_m
            << " kg, inertia " << worst_I << " (relative), COM " << worst_c << " m from the description\n";
}

TEST(MujocoModel, LinkPosesAreTheDescriptionsForwardKinematics) {
  World w;
  w.robot = LoadRobotDescription(WriteFile("arm7.urdf", testing::SevenDofArmUrdf()));
  w.X_WB = Eigen::Isometry3d(Eigen::Translation3d(0.1, -0.2, 0.3));
  MujocoPlant plant(w, PhysicsOn(Engine::kMujoco));
  double worst_p = 0.0, worst_r = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = Eigen::VectorXd::Random(plant.num_dofs());
    plant.SetState(q, Eigen::VectorXd::Zero(plant.num_dofs()));
    const std::vector<Eigen::Isometry3d> fk = testing::ForwardKinematics(w.robot, w.X_WB, q);
    for (std::size_t l = 0; l < fk.size(); ++l) {
      worst_p = std::max(worst_p, testing::DistanceBetween(plant.LinkPose(static_cast<int>(l)), fk[l]));
      worst_r = std::max(worst_r, testing::AngleBetween(plant.LinkPose(static_cast<int>(l)), fk[l]));
    }
  }
  EXPECT_LT(worst_p, 1e-12);
  EXPECT_LT(worst_r, 1e-9);
}

TEST(MujocoPlant, GravityCompensationFromTheModelHoldsTheArm) {
  World w;
  w.robot = LoadRobotDescription(WriteFile("arm7g.urdf", testing::SevenDofArmUrdf()));
  const Eigen::VectorXd q0 = testing::SevenDofDownPosture();
  w.q0 = q0;
  std::unique_ptr<EnginePlant> plant = MakePlant(w, PhysicsOn(Engine::kMujoco));
  RobotModel model(w.robot, RobotModelOptions{});
  double worst = 0.0;
  for (int s = 0; s < 2000; ++s) {
    ASSERT_TRUE(plant->SetJointTorques(model.Gravity(plant->q())));
    plant->Step();
    worst = std::max(worst, (plant->q() - q0).cwiseAbs().maxCoeff());
  }
  EXPECT_TRUE(plant->StateFinite());
  EXPECT_LT(worst, 1e-6);
  std::cout << "[ measured ] MuJoCo, 7-dof arm under the KDL model's gravity torques, 2 s: drift " << worst
            << " rad\n";
}

// MuJoCo's joint-space dynamics of the shipped robot (the frozen hand welded, as the scenarios
// build it) are the controller's model's: the mass matrix and the bias C(q, qd) qd + G(q) against
// KDL's (the hand lumped into the flange) at random states. The computed-torque controller tracks
// to micrometres only if they agree.
TEST(MujocoPlant, MassMatrixAndBiasAreTheControllersModel) {
  const std::filesystem::path file = std::filesystem::path(REFSHAPE_SOURCE_DIR) / "scenarios/wood_contact.yaml";
  const Scenario s = LoadScenario(file, {ParseOverride("physics.engine=mujoco"), ParseOverride("obstacle.type=none")});
  Simulation sim(s);
  std::unique_ptr<EnginePlant> plant = MakePlant(sim.world(), s.physics);
  auto* mj = dynamic_cast<MujocoPlant*>(plant.get());
  ASSERT_NE(mj, nullptr);
  const RobotProfile profile = LoadRobotProfile(s.robot);
  RobotModelOptions options;
  options.X_WB = profile.X_WB;
  options.gravity_W = Eigen::Vector3d(0, 0, -s.physics.gravity);
  const RobotModel model(LumpFixedLinks(sim.world().robot, {profile.controlled_link}), options);
  ASSERT_EQ(model.num_dofs(), mj->num_dofs());
  const int n = model.num_dofs();
  double worst_M = 0.0, worst_b = 0.0;
  std::srand(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = 1.5 * Eigen::VectorXd::Random(n), qd = 1.0 * Eigen::VectorXd::Random(n);
    Eigen::MatrixXd M;
    Eigen::VectorXd bias;
    mj->JointSpaceDynamics(q, qd, &M, &bias);
    const Eigen::MatrixXd M_kdl = model.MassMatrix(q);
    Eigen::VectorXd b_kdl(n);
    model.InverseDynamics(q, qd, Eigen::VectorXd::Zero(n), b_kdl);
    worst_M = std::max(worst_M, (M - M_kdl).norm() / M_kdl.norm());
    worst_b = std::max(worst_b, (bias - b_kdl).norm() / b_kdl.norm());
  }
  std::cout << "[ measured ] MuJoCo against KDL, 5 random states: mass matrix " << worst_M << ", bias " << worst_b
            << " (relative, Frobenius / 2-norm)\n";
  EXPECT_LT(worst_M, 1e-9);
  EXPECT_LT(worst_b, 1e-9);
}

// A MuJoCo warning (here: the slider's acceleration overflows under a torque of 1e308 N, MuJoCo's
// mjWARN_BADQACC) is one line on stderr, and MuJoCo writes no MUJOCO_LOG.TXT into the working folder.
TEST(MujocoPlant, AWarningGoesToStderrNeverToALogFileInTheWorkingFolder) {
  const std::filesystem::path dir = testing::TestDir() / "mujoco_warning_cwd";
  std::filesystem::create_directories(dir);
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  World w = SliderWorld(Engine::kMujoco);
  w.obstacles.clear();
  std::unique_ptr<EnginePlant> plant = MakePlant(w, PhysicsOn(Engine::kMujoco));
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(plant->SetJointTorques(Eigen::VectorXd::Constant(1, 1e308)));
  for (int s = 0; s < 3; ++s) plant->Step();
  const std::string err = ::testing::internal::GetCapturedStderr();
  std::filesystem::current_path(cwd);
  EXPECT_FALSE(plant->StateFinite());
  EXPECT_NE(err.find("refshape: MuJoCo warning: "), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "MUJOCO_LOG.TXT"));
}

TEST(MujocoPlant, PressedDomeReadsTheForceAndDepthIsFOverK) {
  const World w = SliderWorld(Engine::kMujoco);
  std::unique_ptr<EnginePlant> plant = MakePlant(w, PhysicsOn(Engine::kMujoco));
  const int tip = w.robot.LinkIndex("tip");
  const double F = 5.0, N = F + kTipMass * kG;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int s = 0; s < 1000; ++s) {
    ASSERT_TRUE(plant->SetJointTorques(Eigen::VectorXd::Constant(1, -F)));
    plant->Step();
    if (s >= 900) mean += plant->LinkContact(tip).F_W / 100.0;
  }
  const ContactReading& r = plant->LinkContact(tip);
  const double k = 1.0 / (1.0 / 2e4 + 1.0 / 5e5);
  EXPECT_TRUE(r.in_contact);
  EXPECT_NEAR(mean.z(), N, 0.01 * N);  // +z: onto the robot, away from the box
  EXPECT_LT(mean.head<2>().norm(), 1e-6 * N);
  EXPECT_NEAR(r.n_W.z(), 1.0, 1e-9);
  EXPECT_NEAR(r.penetration, N / k, 0.01 * N / k);
  EXPECT_NEAR(-plant->q()[0], r.penetration, 1e-6);
  EXPECT_NEAR(r.dome_compression, N / 2e4, 0.01 * N / 2e4);
  EXPECT_NEAR((plant->ObstacleContact(0).F_W + r.F_W).norm(), 0.0, 1e-9 * N);
  std::cout << "[ measured ] MuJoCo, dome on wood, F = " << N << " N: reading " << mean.z() << " N, depth "
            << r.penetration << " m vs F/k " << N / k << " m (rel. error " << (r.penetration - N / k) / (N / k)
            << ")\n";
}

TEST(MujocoPlant, SolverStatsCountTheNewtonIterationsOfTheContactSteps) {
  const World w = SliderWorld(Engine::kMujoco);
  std::unique_ptr<EnginePlant> made = MakePlant(w, PhysicsOn(Engine::kMujoco));
  MujocoPlant& plant = dynamic_cast<MujocoPlant&>(*made);
  plant.SetState(Eigen::VectorXd::Constant(1, 0.002), Eigen::VectorXd::Zero(1));  // 2 mm above the wood
  long free_iterations = 0;
  for (int s = 0; s < 600; ++s) {
    const MujocoPlant::SolverStats before = plant.solver_stats();
    ASSERT_TRUE(plant.SetJointTorques(Eigen::VectorXd::Constant(1, s < 100 ? 0.0 : -5.0)));
    plant.Step();
    const MujocoPlant::SolverStats& now = plant.solver_stats();
    ASSERT_EQ(now.steps, before.steps + 1);
    if (now.contact_steps == before.contact_steps) free_iterations += now.iterations - before.iterations;
  }
  const MujocoPlant::SolverStats st = plant.solver_stats();
  EXPECT_EQ(st.steps, 600);
  EXPECT_GT(st.contact_steps, 300);  // falls 2 mm in ~20 ms, pressed from tick 100 on
  EXPECT_LT(st.contact_steps, 600);  // not while falling
  // Newton iterates with a contact row, but a warm start that already meets the tolerance (at rest)
  // may take none.
  EXPECT_GT(st.contact_iterations, 0.9 * static_cast<double>(st.contact_steps));
  EXPECT_EQ(free_iterations, 0);  // nothing to solve without a contact
  EXPECT_EQ(st.iterations, st.contact_iterations);
  plant.SetState(Eigen::VectorXd::Constant(1, 0.002), Eigen::VectorXd::Zero(1));
  EXPECT_EQ(plant.solver_stats().steps, 0);
  EXPECT_EQ(plant.solver_stats().iterations, 0);
}

TEST(MujocoPlant, SameWorldSameTorquesBitIdentical) {
  const World w = SliderWorld(Engine::kMujoco);
  std::unique_ptr<EnginePlant> a = MakePlant(w, PhysicsOn(Engine::kMujoco));
  std::unique_ptr<EnginePlant> b = MakePlant(w, PhysicsOn(Engine::kMujoco));
  for (int s = 0; s < 500; ++s) {
    const Eigen::VectorXd tau = Eigen::VectorXd::Constant(1, -4.0 * std::sin(0.02 * s));
    a->SetJointTorques(tau);
    b->SetJointTorques(tau);
    a->Step();
    b->Step();
  }
  EXPECT_EQ(a->q()[0], b->q()[0]);
  EXPECT_EQ(a->LinkContact(1).F_W, b->LinkContact(1).F_W);
}

TEST(MujocoPlant, MeshCollisionIsRefusedNamingTheLink) {
  World w;
  w.robot = LoadRobotDescription(WriteFile("slider_m.urdf", EngineSliderUrdf()));
  Geometry mesh;
  mesh.type = Geometry::Type::kMesh;
  mesh.mesh_path = "/nonexistent.stl";
  w.robot.links[1].collisions.push_back(mesh);
  try {
    MakePlant(w, PhysicsOn(Engine::kMujoco));
    ADD_FAILURE() << "no error";
  } catch (const UnsupportedByEngine& e) {
    EXPECT_NE(std::string(e.what()).find("'tip'"), std::string::npos) << e.what();
  }
}

TEST(MujocoScenarios, WhatMujocoCannotBuildIsBadInputNamingTheEngine) {
  const std::filesystem::path file = std::filesystem::path(REFSHAPE_SOURCE_DIR) / "scenarios/human_contact.yaml";
  const Scenario s = LoadScenario(file, {ParseOverride("physics.engine=mujoco"),
                                         ParseOverride("obstacle.forearm.motion.angular_velocity=[0, 0, 0.5]"),
                                         ParseOverride("obstacle.forearm.motion.duration=1")});
  try {
    Simulation sim(s);
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("human_contact.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("physics.engine"), std::string::npos) << m;
    EXPECT_NE(m.find("rotate"), std::string::npos) << m;
    EXPECT_NE(m.find("bullet"), std::string::npos) << m;
  }
}

// RunScenario hands the record and the poses to the writer and takes them back (no copy): what it
// returns is what it wrote, at every record level, and at `metrics` the folder has no rows.
TEST(RunScenario, ReturnsTheRecordAndThePosesItWrote) {
  const std::filesystem::path file = std::filesystem::path(REFSHAPE_SOURCE_DIR) / "scenarios" / "wood_contact.yaml";
  const std::filesystem::path out = testing::TestDir();
  run_folder::RunInfo info;
  for (const char* level : {"full", "metrics"}) {
    SCOPED_TRACE(level);
    const Scenario s = LoadScenario(file, {ParseOverride("duration=0.05"), ParseOverride(std::string("record.level=") + level)});
    const std::filesystem::path dir = out / (std::string("levels_") + level);
    const SimulationResult r = RunScenario(s, dir, info);
    ASSERT_TRUE(r.ok()) << r.status;
    ASSERT_GE(r.record.ticks.size(), 40u);  // 0.05 s at the 1 ms tick
    EXPECT_EQ(r.record.q.size(), r.record.ticks.size() * r.record.joint_names.size());
    EXPECT_EQ(r.record.tau.size(), r.record.q.size());
    EXPECT_GT(r.record.ticks.back().t, 0.0);
    std::size_t rows = 0;  // timeseries.csv's lines after the header
    if (std::ifstream csv(dir / "timeseries.csv"); csv)
      for (std::string line; std::getline(csv, line);) ++rows;
    rows = rows > 0 ? rows - 1 : 0;
    if (std::string(level) == "full") {
      EXPECT_EQ(rows, r.record.ticks.size());
      EXPECT_GT(r.poses.frames(), 0u);
      EXPECT_EQ(std::filesystem::file_size(dir / "poses.bin"), 16u + r.poses.data.size() * sizeof(double));
    } else {
      EXPECT_EQ(rows, 0u);
    }
  }
}

// The shipped scenarios end to end on MuJoCo: a run folder, contact, detection, and the peak force
// beside Bullet's.
// `displacement`: the bound on the rest displacement.
void RunOnBothEngines(const char* scenario, double tolerance, double displacement) {  // on the normal peak
  const std::filesystem::path file = std::filesystem::path(REFSHAPE_SOURCE_DIR) / "scenarios" / scenario;
  const std::filesystem::path out = testing::TestDir();
  run_folder::RunInfo info;
  const SimulationResult bullet = RunScenario(LoadScenario(file), out / "bullet", info);
  const SimulationResult mujoco =
      RunScenario(LoadScenario(file, {ParseOverride("physics.engine=mujoco")}), out / "mujoco", info);
  ASSERT_TRUE(bullet.ok()) << bullet.status;
  ASSERT_TRUE(mujoco.ok()) << mujoco.status;
  for (const char* f : {"timeseries.csv", "metrics.json", "scenario.resolved.yaml", "scene.yaml"})
    EXPECT_TRUE(std::filesystem::exists(out / "mujoco" / f)) << f;
  EXPECT_TRUE(std::isfinite(mujoco.metrics.t_detect));
  const double fb = bullet.metrics.true_sensors.norm, fm = mujoco.metrics.true_sensors.norm;
  std::cout << "[ measured ] " << scenario << ": peak |F| on the sensors Bullet " << fb << " N, MuJoCo " << fm
            << " N (" << 100 * (fm - fb) / fb << " %); max penetration " << bullet.metrics.penetration_max
            << " / " << mujoco.metrics.penetration_max << " m; peak per axis Bullet "
            << bullet.metrics.true_sensors.axis.transpose() << " MuJoCo " << mujoco.metrics.true_sensors.axis.transpose()
            << " N; rest displacement "
            << bullet.metrics.rest_displacement << " / " << mujoco.metrics.rest_displacement << " m\n";
  // The peak |F| and the normal force (the axis of Bullet's largest peak) agree.
  EXPECT_NEAR(fm, fb, tolerance * fb);
  Eigen::Index normal = 0;
  bullet.metrics.true_sensors.axis.maxCoeff(&normal);
  EXPECT_NEAR(mujoco.metrics.true_sensors.axis[normal], bullet.metrics.true_sensors.axis[normal],
              tolerance * bullet.metrics.true_sensors.axis[normal]);
  EXPECT_NEAR(mujoco.metrics.penetration_max, bullet.metrics.penetration_max, 0.05 * bullet.metrics.penetration_max);
  EXPECT_NEAR(mujoco.metrics.rest_displacement, bullet.metrics.rest_displacement,
              displacement * bullet.metrics.rest_displacement);
}

TEST(MujocoScenarios, WoodContactRunsEndToEnd) { RunOnBothEngines("wood_contact.yaml", 0.05, 0.05); }
// The forearm's rest displacement: the cross-engine bound on the forearm readings (10 %). Measured
// +5.8 % (1.874 against 1.772 mm); the +0.16 % measured before came from MuJoCo's poses lagging q()
// by one step, which also changed what the shaper saw. The engines' tangential laws on the skin
// differ (MuJoCo's Coulomb cone, Bullet's plant a capped tangential spring: a lateral peak of 0.16
// against 0.01 N), a candidate for the rest, not yet shown.
TEST(MujocoScenarios, HumanContactRunsEndToEnd) { RunOnBothEngines("human_contact.yaml", 0.05, 0.10); }

#endif  // REFSHAPE_HAVE_MUJOCO

}  // namespace
}  // namespace refshape::sim
