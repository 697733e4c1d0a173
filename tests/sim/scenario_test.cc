// Scenario loading: defaults, strictness, ranges, --set overrides, the resolved round trip.
#include "refshape/sim/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "refshape/io/input_error.h"

namespace refshape::sim {
namespace {
namespace fs = std::filesystem;

class ScenarioTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("refshape_scenario_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "robot.yaml") << "# placeholder profile\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& text) {
    const fs::path p = dir_ / "s.yaml";
    std::ofstream(p) << text;
    return p;
  }
  std::string ErrorOf(const std::string& text, const std::vector<Override>& o = {}) {
    try {
      LoadScenario(Write(text), o);
    } catch (const io::InputError& e) {
      return e.what();
    }
    return "no error";
  }
  fs::path dir_;
};

TEST_F(ScenarioTest, FixedKeyPathsAndDefaults) {
  const Scenario s = LoadScenario(Write(
      "seed: 7\nduration: 2.5\nrobot: robot.yaml\ntrajectory:\n  start: [-0.852, 0.094, 0.501]\n"
      "  end: [-0.852, -0.100, 0.501]\n  contact_velocity: 0.2\nobstacle:\n  type: forearm\n"
      "strategy:\n  type: shaper\n  shaper: {fth: 0.4, k: [10, 20, 30], ko: 60, delta: 0.5, switching: cubic}\n"));
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.duration, 2.5);
  EXPECT_EQ(s.robot, fs::absolute(dir_ / "robot.yaml").lexically_normal());
  EXPECT_EQ(*s.trajectory.contact_velocity, 0.2);
  EXPECT_NEAR(s.trajectory.MotionDuration(), 1.875 * 0.194 / 0.2, 1e-12);
  EXPECT_EQ(ObstacleTypeName(s.obstacle.type), "forearm");
  EXPECT_EQ(s.strategy.shaper().k, Vec3(10, 20, 30));
  EXPECT_EQ(s.strategy.shaper().ko, Vec3::Constant(60));
  EXPECT_EQ(s.strategy.shaper().switching, shaper::Switching::kCubic);
  EXPECT_EQ(s.physics.dt, 1e-3);          // default
  EXPECT_EQ(s.sensor.resolution, 0.0025);  // default
}

// scenarios/README.md: a given robot path is relative to the scenario file; without one the robot
// is the built-in profile of refshape's data folder, wherever the scenario is (here: a temporary
// folder without any robots/ beside it).
TEST_F(ScenarioTest, WithoutARobotKeyTheRobotIsTheBuiltInProfileNotOneBesideTheScenario) {
  const Scenario s = LoadScenario(Write("seed: 1\n"));
  EXPECT_EQ(s.robot, DefaultRobotProfile());
  EXPECT_EQ(s.robot, DataDir() / "robots" / "lwr4plus_shadow_lite" / "profile.yaml");
  EXPECT_TRUE(fs::exists(s.robot)) << s.robot;
  EXPECT_FALSE(fs::exists(dir_ / "robots"));
  // The shipped scenarios' own line, copied here, names a file that is not there: refused.
  EXPECT_NE(ErrorOf("robot: ../robots/lwr4plus_shadow_lite/profile.yaml\n").find("does not name an existing file"),
            std::string::npos);
}

TEST_F(ScenarioTest, ControllerTypeAndItsGainsKeys) {
  const Scenario s = LoadScenario(Write("robot: robot.yaml\n"));
  EXPECT_EQ(s.controller.name(), "computed_torque");  // the default (docs/models.md)
  EXPECT_EQ(s.controller.kind().law, ControllerType::kComputedTorque);
  EXPECT_EQ(s.controller.Params<ComputedTorqueParams>("computed_torque").bandwidth, 20.0);
  EXPECT_EQ(s.controller.Params<ComputedTorqueParams>("computed_torque").damping_ratio, 0.7);
  EXPECT_NE(ResolvedScenarioYaml(s).find("  type: computed_torque\n"), std::string::npos);
  EXPECT_EQ(LoadScenario(Write("robot: robot.yaml\ncontroller: {type: pd_gravity}\n")).controller.kind().law,
            ControllerType::kPdGravity);
  EXPECT_EQ(LoadScenario(Write("robot: robot.yaml\n"), {ParseOverride("controller.type=pd_gravity")}).controller.kind().law,
            ControllerType::kPdGravity);
  EXPECT_NE(ErrorOf("robot: robot.yaml\ncontroller:\n  type: pid\n")
                .find(":3: key 'controller.type': value 'pid' is not a known choice; allowed: one of pd_gravity, computed_torque"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\ncontroller: {bandwidth: 0}\n").find("key 'controller.bandwidth': value '0' is out of range"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\ncontroller: {damping_ratio: -1}\n").find("key 'controller.damping_ratio'"),
            std::string::npos);
}

// A forearm trajectory file is named relative to the scenario and read when the scenario is loaded:
// a bad file fails the load (nothing runs) with the csv's own file and line.
TEST_F(ScenarioTest, ForearmCsvTrajectoryIsCheckedAtLoad) {
  std::ofstream(dir_ / "arm.csv") << "t,dx,dy,dz\n0,0,0,0\n0.5,0,0.01,0\n";
  const Scenario s = LoadScenario(Write(
      "robot: robot.yaml\nobstacle:\n  type: forearm\n  forearm:\n    motion: {profile: csv, file: arm.csv}\n"));
  EXPECT_EQ(s.obstacle.forearm.motion.profile, MotionProfile::kCsv);
  EXPECT_EQ(s.obstacle.forearm.motion.file, fs::absolute(dir_ / "arm.csv").lexically_normal());
  std::ofstream(dir_ / "bad.csv") << "t,dx,dy,dz\n0,0,0,0\n0.5,0,x,0\n";
  const std::string e = ErrorOf(
      "robot: robot.yaml\nobstacle:\n  forearm:\n    motion: {profile: csv, file: bad.csv}\n");
  EXPECT_NE(e.find("bad.csv:3"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("robot: robot.yaml\nobstacle:\n  forearm:\n    motion: {profile: csv}\n")
                .find("key 'obstacle.forearm.motion.file': value '' is missing for profile csv"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\nobstacle:\n  forearm:\n    motion: {profile: sinusoid, duration: 0.3}\n")
                .find("is not a whole number of half periods"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\nobstacle:\n  forearm:\n    tissue_thickness: 0.04\n")
                .find("leaves no bone inside the capsule"),
            std::string::npos);
}

TEST_F(ScenarioTest, ErrorsNameFileLineKeyValueAndAllowed) {
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nstrategy:\n  shaper:\n    k: -1\n"),
            (dir_ / "s.yaml").string() +
                ":4: key 'strategy.shaper.k': value '-1' is out of range; allowed: a finite number > 0 (N*s/m)");
  EXPECT_NE(ErrorOf("robot: robot.yaml\nobstacle:\n  type: wall\n").find(":3: key 'obstacle.type': value 'wall' is not a known choice; allowed: one of box, forearm, none"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\ntrajectory:\n  contact_velocty: 0.1\n").find(":3: key 'trajectory.contact_velocty' is not a known key"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\ntrajectory: {contact_velocity: 0.1, duration: 3}\n").find("exactly one of them"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: nothere.yaml\n").find(":1: key 'robot': value 'nothere.yaml' does not name an existing file"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\nduration: -1\n").find("key 'duration'"), std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\nphysics: {bullet: {substeps: 1.5}}\n").find("not a whole number"), std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\ntrajectory:\n  start: [1, 2]\n").find(":3: key 'trajectory.start'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("robot: robot.yaml\nsensor: {noise: abc}\n").find("value 'abc' is not a finite number"),
            std::string::npos);
}

// A run records every step: a duration/dt the memory cannot hold is refused up front.
TEST_F(ScenarioTest, TooManyStepsAreRefusedWithTheMemoryEstimate) {
  const std::string e = ErrorOf("robot: robot.yaml\nduration: 3600\nphysics: {dt: 1.0e-5}\n");
  EXPECT_NE(e.find(":2: key 'duration': value '3600' needs 3.6e+08 steps of physics.dt = 1e-05 s"),
            std::string::npos) << e;
  EXPECT_NE(e.find("GiB of record); allowed: at most 4000000 steps"), std::string::npos) << e;
  // An hour at the default 1 kHz is within the limit.
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nduration: 3600\n"), "no error");
  // The limit also holds for a --set of the duration.
  const std::string o = ErrorOf("robot: robot.yaml\nphysics: {dt: 1.0e-5}\n", {ParseOverride("duration=100")});
  EXPECT_NE(o.find("--set duration: key 'duration': value '100' needs 1e+07 steps"), std::string::npos) << o;
}

TEST_F(ScenarioTest, TooManyPoseFramesAreRefused) {
  const std::string e = ErrorOf("robot: robot.yaml\nduration: 600\nrecord: {pose_rate: 1000}\n");
  EXPECT_NE(e.find(":3: key 'record.pose_rate': value '1000' records 600000 pose frames over duration = 600 s"),
            std::string::npos) << e;
  EXPECT_NE(e.find("allowed: at most 400000 frames"), std::string::npos) << e;
  // A pose rate above the step rate records one frame per step: 0.1 s at dt 1 ms is 100 frames.
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nduration: 0.1\nrecord: {pose_rate: 10000}\n"), "no error");
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nduration: 3600\nrecord: {pose_rate: 100}\n"), "no error");
}

TEST_F(ScenarioTest, ATooLongTrajectoryNamesItsKey) {
  const std::string e = ErrorOf("robot: robot.yaml\ntrajectory: {contact_velocity: 1.0e-9}\n");
  EXPECT_NE(e.find("key 'trajectory'"), std::string::npos) << e;
  EXPECT_NE(e.find("allowed: at most 1e6 s"), std::string::npos) << e;
}

TEST_F(ScenarioTest, OverridesApplyAndAreNamedInErrors) {
  const fs::path p = Write("robot: robot.yaml\nstrategy:\n  shaper: {k: 50}\n");
  const Scenario s = LoadScenario(p, {ParseOverride("strategy.shaper.k=20"),
                                      ParseOverride("trajectory.end=[-0.852,-0.1,0.6]"),
                                      ParseOverride("obstacle.box.stiffness=1e4")});
  EXPECT_EQ(s.strategy.shaper().k, Vec3::Constant(20));
  EXPECT_EQ(s.trajectory.end, Vec3(-0.852, -0.1, 0.6));
  EXPECT_EQ(s.obstacle.box.stiffness, 1e4);
  EXPECT_EQ(ErrorOf("robot: robot.yaml\n", {ParseOverride("strategy.shaper.ko=-3")}),
            "--set strategy.shaper.ko: key 'strategy.shaper.ko': value '-3' is out of range; allowed: a "
            "finite number > 0 (1/(N*s))");
  EXPECT_NE(ErrorOf("robot: robot.yaml\n", {ParseOverride("strategy.shapr.k=3")}).find("'strategy.shapr' is not a known key"),
            std::string::npos);
  try {
    ParseOverride("novalue");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not of the form key.path=VALUE"), std::string::npos);
  }
}

TEST_F(ScenarioTest, ASeedIsAWholeNumber) {
  const std::string file = (dir_ / "s.yaml").string();
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nseed: 1.5\n"),
            file + ":2: key 'seed': value '1.5' is not a whole number; allowed: a whole number in [0, "
                   "2147483647]");
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nseed: 14.000000000000002\n"),
            file + ":2: key 'seed': value '14.000000000000002' is not a whole number; allowed: a whole "
                   "number in [0, 2147483647]");
  EXPECT_EQ(ErrorOf("robot: robot.yaml\n", {{"seed", "1.5"}}),
            "--set seed: key 'seed': value '1.5' is not a whole number; allowed: a whole number in [0, "
            "2147483647]");
  EXPECT_EQ(LoadScenario(Write("robot: robot.yaml\nseed: 2147483647\n")).seed, 2147483647u);
}

TEST_F(ScenarioTest, DuplicateKeysAndSecondDocumentsAreRefused) {
  const std::string file = (dir_ / "s.yaml").string();
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nduration: 2\nstrategy: {type: stop}\nduration: 3\n")
                .rfind(file + ":4: key 'duration' is given twice (lines 2 and 4)", 0),
            0u);
  EXPECT_EQ(ErrorOf("robot: robot.yaml\nduration: 2\n---\nduration: 3\n")
                .rfind(file + ":3: a second YAML document starts at line 3 (the first at line 1)", 0),
            0u);
  // In a --set value as well.
  EXPECT_EQ(ErrorOf("robot: robot.yaml\n", {{"strategy.shaper", "{k: 5, k: 6}"}})
                .rfind("--set strategy.shaper:1: key 'k' is given twice (lines 1 and 1)", 0),
            0u);
}

TEST(IntegerKeys, AreReadFromTheSchema) {
  for (const char* key : {"seed", "physics.bullet.substeps", "physics.bullet.solver_iterations", "physics.mujoco.substeps", "record.decimation"})
    EXPECT_TRUE(FindIntegerKey(key).has_value()) << key;
  for (const char* key : {"duration", "physics.dt", "strategy.shaper.k", "substeps", "physics.substeps", "record"})
    EXPECT_FALSE(FindIntegerKey(key).has_value()) << key;
  EXPECT_EQ(FindIntegerKey("physics.bullet.substeps")->lo, 1);
  EXPECT_EQ(FindIntegerKey("physics.bullet.substeps")->hi, 100);
  EXPECT_EQ(FindIntegerKey("seed")->hi, 2147483647);
}

TEST_F(ScenarioTest, ResolvedScenarioRoundTripsExactly) {
  const Scenario a = LoadScenario(Write(
      "robot: robot.yaml\nseed: 3\ntrajectory: {duration: 2.1, hold: 0.1}\nobstacle: {type: none}\n"
      "strategy: {type: none, shaper: {k: [1.1, 2.2, 3.3]}}\nsensor: {bias: [0.01, 0, -0.02], delay: 0.003}\n"));
  const std::string yaml = ResolvedScenarioYaml(a);
  std::ofstream(dir_ / "r.yaml") << yaml;
  const Scenario b = LoadScenario(dir_ / "r.yaml");
  EXPECT_EQ(ResolvedScenarioYaml(b), yaml);
  EXPECT_EQ(b.strategy.shaper().k, Vec3(1.1, 2.2, 3.3));
  EXPECT_EQ(*b.trajectory.duration, 2.1);
  EXPECT_FALSE(b.trajectory.contact_velocity.has_value());
  EXPECT_EQ(b.sensor.bias, Vec3(0.01, 0, -0.02));
  EXPECT_EQ(b.seed, 3u);
}

}  // namespace
}  // namespace refshape::sim
