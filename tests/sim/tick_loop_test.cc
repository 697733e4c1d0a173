// The tick loop's stages against a small fake plant (no Bullet): a 3-DoF arm that integrates its
// joint-space dynamics exactly as its own RobotModel says, with a scripted sensor-link contact force
// that does not act on the arm (it is only read). The real components run around it: sensor models,
// the quintic, the strategies, the differential IK and the embedded controller.
#include "refshape/sim/tick_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "model_test_robots.h"
#include "refshape/sim/plant_port.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/scenario.h"

namespace refshape::sim {
namespace {

constexpr double kTickDt = 1e-3;
constexpr int kSensorLink = 3;      // the arm's last link carries the sensor and the controlled point
constexpr int kBaseLink = 0;
const Eigen::Vector3d kOffset(0.0, 0.0, 0.3);  // p_LP [m]

// q'' = H(q)^-1 (tau - G(q)) (no Coriolis: the tests move slowly), semi-implicit Euler over dt.
// The sensor link reads script(steps done); the obstacle (id 0) reads the opposite force.
class FakePlant final : public PlantPort {
 public:
  FakePlant(const RobotModel& model, const Eigen::VectorXd& q0)
      : model_(model), q_(q0), qd_(Eigen::VectorXd::Zero(q0.size())), tau_(Eigen::VectorXd::Zero(q0.size())),
        H_(q0.size(), q0.size()), g_(q0.size()) {
    Read();
  }

  std::function<Eigen::Vector3d(int step)> force = [](int) { return Eigen::Vector3d::Zero(); };
  int nan_after_step = -1;     // q becomes NaN after this step (1-based count of steps)
  int speed_after_step = -1;   // qd[1] becomes `speed` after this step
  double speed = 0.0;

  // What the loop saw and sent: q at each step, the torque of each step.
  std::vector<Eigen::VectorXd> q_log, tau_log;
  int steps = 0;

  const Eigen::VectorXd& q() const override { return q_; }
  const Eigen::VectorXd& qd() const override { return qd_; }
  Eigen::Isometry3d LinkPose(int link) const override { return model_.LinkPose(q_, link); }
  const ContactReading& LinkContact(int link) const override { return link == kSensorLink ? sensor_ : none_; }
  Eigen::Isometry3d ObstaclePose(int) const override {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
    return X;
  }
  Eigen::Vector3d ObstacleVelocity(int) const override { return Eigen::Vector3d(0.0, -0.01, 0.0); }
  const ContactReading& ObstacleContact(int) const override { return obstacle_; }
  bool SetJointTorques(const Eigen::VectorXd& tau) override {
    if (tau.size() != tau_.size() || !tau.allFinite()) return false;
    tau_ = tau;
    return true;
  }
  void Step() override {
    q_log.push_back(q_);
    tau_log.push_back(tau_);
    model_.MassMatrix(q_, H_);
    model_.Gravity(q_, g_);
    qd_ += kTickDt * H_.ldlt().solve(tau_ - g_);
    q_ += kTickDt * qd_;
    ++steps;
    if (steps == nan_after_step) q_[0] = std::numeric_limits<double>::quiet_NaN();
    if (steps == speed_after_step) qd_[1] = speed;
    Read();
  }
  bool StateFinite() const override { return q_.allFinite() && qd_.allFinite(); }

 private:
  void Read() {
    sensor_.F_W = force(steps);
    sensor_.in_contact = sensor_.F_W.norm() > 0;
    obstacle_.F_W = -sensor_.F_W;
    obstacle_.in_contact = sensor_.in_contact;
  }

  const RobotModel& model_;
  Eigen::VectorXd q_, qd_, tau_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
  ContactReading sensor_, obstacle_, none_;
};

// One run's components around the fake plant, built as Simulation builds them for a scenario.
struct Rig {
  RobotModel plant_model{testing::MakeSpatialArm3()};  // the "world"
  RobotModel model{testing::MakeSpatialArm3()};        // the controller's own model
  Eigen::VectorXd q_home = Eigen::Vector3d(0.0, 0.4, 0.9);
  Eigen::Vector3d start, end;
  std::unique_ptr<FakePlant> plant;
  std::vector<bool> prismatic;  // TickLoopParts::prismatic (empty: every joint rotational)
  std::vector<SensorModel> sensors;
  std::unique_ptr<QuinticTrajectory> trajectory;
  std::unique_ptr<DifferentialIk> ik;
  std::unique_ptr<EmbeddedController> controller;
  std::unique_ptr<shaper::ReferenceStrategy> reference;
  std::unique_ptr<shaper::ContactDetector> detector;
  std::unique_ptr<TickStrategy> strategy;
  double fth = 0.5, reflex_gain = 2.0, push_time = 0.05;

  explicit Rig(double sensor_delay = 0.0, bool computed_torque = false) {
    start = model.PointPosition(q_home, kSensorLink, kOffset);
    end = start + Eigen::Vector3d(0.0, 0.05, 0.0);
    plant = std::make_unique<FakePlant>(plant_model, q_home);
    SensorConfig sc;  // an ideal sensor read every tick (the shipped chain filters and holds)
    sc.noise = 0.0;
    sc.resolution = 0.0;
    sc.rate = 1000.0;
    sc.filter = 0.0;
    sc.delay = sensor_delay;
    sensors.emplace_back(sc, kTickDt, 7);
    trajectory = std::make_unique<QuinticTrajectory>(start, end, 0.5, 0.1);
    DifferentialIkConfig ic;
    ic.link_index = kSensorLink;
    ic.p_LP = kOffset;
    ic.q_home = q_home;
    ic.dt = kTickDt;
    ik = std::make_unique<DifferentialIk>(model, ic);
    ik->Reset(q_home);
    // Per joint: dt Kd / H_ii = 0.2 and critical damping of the joint alone.
    const Eigen::MatrixXd H = model.MassMatrix(q_home);
    ControllerConfig cc;
    cc.type = ControllerType::kPdGravity;
    cc.kd = 0.2 * H.diagonal() / kTickDt;
    cc.kp = cc.kd.cwiseProduct(cc.kd).cwiseQuotient(4.0 * H.diagonal());
    if (computed_torque) {  // the error loop at 10 Hz, zeta 0.7
      cc.type = ControllerType::kComputedTorque;
      cc.kp = Eigen::VectorXd::Constant(3, std::pow(2 * M_PI * 10.0, 2));
      cc.kd = Eigen::VectorXd::Constant(3, 2 * 0.7 * 2 * M_PI * 10.0);
    }
    cc.q_home = q_home;
    cc.dt = kTickDt;
    controller = std::make_unique<EmbeddedController>(model, cc);
  }

  void UseStrategy(const std::string& type) {
    detector = std::make_unique<shaper::ContactDetector>(fth);
    if (type == "float") {
      strategy = std::make_unique<FloatStrategy>(*detector);
    } else if (type == "reflex") {
      strategy = std::make_unique<ReflexStrategy>(*detector, model, kSensorLink, kOffset, reflex_gain, push_time);
    } else {  // a reference-level kind of the registry, with its default parameters
      const StrategyKind* kind = StrategyRegistry::Global().Find(type);
      ASSERT_TRUE(kind != nullptr && kind->reference_level) << type;
      StrategySetup setup;
      setup.fth = fth;
      strategy = kind->make(setup, kind->params ? &*kind->params : nullptr);
    }
  }

  SimulationResult Run(const std::string& type, double duration) {
    UseStrategy(type);
    TickLoopParts p;
    p.plant = plant.get();
    p.sensors = &sensors;
    p.trajectory = trajectory.get();
    p.strategy = strategy.get();
    p.ik = ik.get();
    p.controller = controller.get();
    p.controlled_link = kSensorLink;
    p.controlled_offset = kOffset;
    p.sensor_links = {kSensorLink};
    p.obstacle = 0;
    p.joint_names = {"yaw", "shoulder", "elbow"};
    p.velocity_limits = model.velocity_limits();
    p.prismatic = prismatic;
    p.pose_bodies = {"base", "l3", "obstacle"};
    p.pose_links = {kBaseLink, kSensorLink, -1};
    p.dt = kTickDt;
    p.duration = duration;
    p.pose_rate = 100.0;
    return TickLoop(p).Run();
  }
};

Eigen::VectorXd Row(const std::vector<double>& v, std::size_t i, std::size_t n) {
  return Eigen::Map<const Eigen::VectorXd>(v.data() + i * n, static_cast<Eigen::Index>(n));
}

std::size_t FirstDetected(const SimulationResult& r) {
  for (std::size_t i = 0; i < r.record.ticks.size(); ++i)
    if (r.record.ticks[i].detected) return i;
  return r.record.ticks.size();
}

Eigen::Vector3d PushAfter(int tick, int step) {
  return step >= tick ? Eigen::Vector3d(0.0, 2.0, 0.0) : Eigen::Vector3d::Zero();
}

TEST(TickLoop, WithoutContactTheReferenceIsTheNominalAndTheRecordIsWhatThePlantSaw) {
  Rig rig;
  const SimulationResult r = rig.Run("shaper", 1.0);
  ASSERT_TRUE(r.ok()) << r.status;
  const auto& ticks = r.record.ticks;
  ASSERT_EQ(ticks.size(), 1000u);
  ASSERT_EQ(rig.plant->steps, 1000);
  EXPECT_EQ(r.simulated_time, 1.0);
  const std::size_t n = 3;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const run_folder::TickSample& k = ticks[i];
    ASSERT_EQ(k.t, static_cast<double>(i) * kTickDt);
    ASSERT_EQ(k.sn, rig.trajectory->Position(k.t)) << i;
    ASSERT_EQ(k.sd, k.sn) << i;  // no contact: the shaper passes the nominal through
    ASSERT_FALSE(k.detected);
    ASSERT_FALSE(k.contact);
    ASSERT_EQ(k.f_meas, Eigen::Vector3d::Zero());
    // The record is the plant's state and the torque it was sent, at the same tick.
    ASSERT_EQ(Row(r.record.q, i, n), rig.plant->q_log[i]) << i;
    ASSERT_EQ(Row(r.record.tau, i, n), rig.plant->tau_log[i]) << i;
    ASSERT_EQ(k.s, rig.plant_model.PointPosition(rig.plant->q_log[i], kSensorLink, kOffset)) << i;
    ASSERT_EQ(k.obstacle_position, Eigen::Vector3d(0.1, 0.2, 0.3)) << i;  // the plant's obstacle state
    ASSERT_EQ(k.obstacle_velocity, Eigen::Vector3d(0.0, -0.01, 0.0)) << i;
  }
  // The controller and IK close the loop over the fake: the point ends where the nominal ends.
  EXPECT_LT((ticks.back().s - rig.end).norm(), 1e-3);
  // Poses at 100 Hz: t, then 7 numbers per body; the obstacle's is the plant's.
  ASSERT_EQ(r.poses.bodies, (std::vector<std::string>{"base", "l3", "obstacle"}));
  ASSERT_EQ(r.poses.frames(), 100u);
  const double* last = r.poses.data.data() + 99 * (1 + 7 * 3);
  EXPECT_EQ(last[0], 0.99);
  const Eigen::Vector3d p_l3 = rig.plant_model.LinkPose(rig.plant->q_log[990], kSensorLink).translation();
  EXPECT_EQ(Eigen::Vector3d(last[8], last[9], last[10]), p_l3);
  EXPECT_EQ(Eigen::Vector3d(last[15], last[16], last[17]), Eigen::Vector3d(0.1, 0.2, 0.3));
}

// The loop hands computed_torque the reference's acceleration as the backward difference of the IK's
// velocity: q_ref''_i = (q_ref_i - 2 q_ref_{i-1} + q_ref_{i-2}) / dt^2 (q_ref_{-1} = q_ref_{-2} =
// the start: at rest). Rebuilt from the record (q, q_ref per tick; the fake plant's q' is the
// difference of q), every tick's torque is ID(q, q', q_ref'' + Kp e + Kd e') of the controller's model.
TEST(TickLoop, ComputedTorqueGetsTheDifferenceOfTheReferenceVelocity) {
  Rig rig(0.0, true);
  const SimulationResult r = rig.Run("none", 0.8);  // the nominal quintic, no contact
  ASSERT_TRUE(r.ok()) << r.status;
  const std::size_t n = 3;
  const double dt = kTickDt, kp = std::pow(2 * M_PI * 10.0, 2), kd = 2 * 0.7 * 2 * M_PI * 10.0;
  auto q = [&](long i) { return i < 0 ? Row(r.record.q, 0, n) : Row(r.record.q, static_cast<std::size_t>(i), n); };
  auto q_ref = [&](long i) { return i < 0 ? rig.q_home : Eigen::VectorXd(Row(r.record.q_ref, static_cast<std::size_t>(i), n)); };
  double worst = 0, worst_qdd = 0;
  for (long i = 0; i < static_cast<long>(r.record.ticks.size()); ++i) {
    const Eigen::VectorXd qd = (q(i) - q(i - 1)) / dt;
    const Eigen::VectorXd qd_ref = (q_ref(i) - q_ref(i - 1)) / dt;
    const Eigen::VectorXd qdd_ref = (q_ref(i) - 2 * q_ref(i - 1) + q_ref(i - 2)) / (dt * dt);
    Eigen::VectorXd expected(3);
    rig.model.InverseDynamics(q(i), qd, qdd_ref + kp * (q_ref(i) - q(i)) + kd * (qd_ref - qd), expected);
    worst = std::max(worst, (Row(r.record.tau, static_cast<std::size_t>(i), n) - expected).cwiseAbs().maxCoeff());
    worst_qdd = std::max(worst_qdd, qdd_ref.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);      // [N m]: round-off of the differences only
  EXPECT_GT(worst_qdd, 0.1);   // [rad/s^2]: the feedforward is not zero along the quintic
  // And the fingertip follows the nominal closely (the fake plant omits c(q, q'), which the law adds).
  EXPECT_LT(r.metrics.tracking_rms_before_contact, 1e-4);
}

TEST(TickLoop, AScriptedForceIsDetectedAtItsTickByEveryStrategy) {
  for (double delay : {0.0, 0.005}) {
    for (const char* type : {"shaper", "none", "stop", "admittance", "float", "reflex"}) {
      Rig rig(delay);
      rig.plant->force = [](int step) -> Eigen::Vector3d { return PushAfter(300, step); };
      const SimulationResult r = rig.Run(type, 0.5);
      ASSERT_TRUE(r.ok()) << type << ": " << r.status;
      const std::size_t expected = 300 + static_cast<std::size_t>(std::lround(delay / kTickDt));
      EXPECT_EQ(FirstDetected(r), expected) << type << ", delay " << delay;
      EXPECT_EQ(r.record.ticks[300].f_true, Eigen::Vector3d(0, 2, 0)) << type;
      EXPECT_EQ(r.record.ticks[expected].f_meas, Eigen::Vector3d(0, 2, 0)) << type;
      EXPECT_TRUE(r.record.ticks[300].contact);
      EXPECT_EQ(r.record.ticks[300].f_obstacle, Eigen::Vector3d(0, 2, 0));  // -(the obstacle's reading)
    }
  }
}

TEST(TickLoop, FloatSwitchesToGravityCompensationAtDetection) {
  Rig rig;
  rig.plant->force = [](int step) -> Eigen::Vector3d { return PushAfter(300, step); };
  const SimulationResult r = rig.Run("float", 0.6);
  ASSERT_TRUE(r.ok()) << r.status;
  const std::size_t d = FirstDetected(r), n = 3;
  ASSERT_EQ(d, 300u);
  // Before: position control toward the nominal, which is moving: tau differs from G(q).
  const Eigen::VectorXd q_before = Row(r.record.q, 250, n);
  EXPECT_GT((Row(r.record.tau, 250, n) - rig.model.Gravity(q_before)).norm(), 1e-6);
  for (std::size_t i = 0; i < d; ++i) ASSERT_EQ(r.record.ticks[i].sd, r.record.ticks[i].sn);
  // After: tau = G(q) exactly, and the record shows where the point is (no reference).
  for (std::size_t i = d; i < r.record.ticks.size(); ++i) {
    const Eigen::VectorXd q = Row(r.record.q, i, n);
    ASSERT_LT((Row(r.record.tau, i, n) - rig.model.Gravity(q)).norm(), 1e-12) << i;
    ASSERT_EQ(r.record.ticks[i].sd, r.record.ticks[i].s) << i;
  }
  EXPECT_EQ(rig.controller->mode(), ControlMode::kGravityCompensation);
}

TEST(TickLoop, ReflexPushesAlongTheForceThenBrakesToRestWhereItIs) {
  Rig rig;
  rig.plant->force = [](int step) -> Eigen::Vector3d { return PushAfter(300, step); };
  const SimulationResult r = rig.Run("reflex", 1.5);
  ASSERT_TRUE(r.ok()) << r.status;
  const std::size_t d = FirstDetected(r), n = 3;
  const std::size_t brake = d + 50;  // push_time 0.05 s
  ASSERT_EQ(d, 300u);
  const auto& ticks = r.record.ticks;
  for (std::size_t i = d; i < brake; ++i) {  // tau = G(q) + K_R J^T F_meas
    const Eigen::VectorXd q = Row(r.record.q, i, n);
    const Eigen::VectorXd expected =
        rig.model.Gravity(q) + 2.0 * rig.model.PointJacobian(q, kSensorLink, kOffset).transpose() * ticks[i].f_meas;
    ASSERT_LT((Row(r.record.tau, i, n) - expected).norm(), 1e-9) << i;
  }
  // Pushed away along +y (the force's direction) during the push ...
  EXPECT_GT(ticks[brake].s.y() - ticks[d].s.y(), 1e-4);
  // ... then the joint reference is the posture at the brake tick, held, and the arm comes to rest.
  const Eigen::VectorXd q_hold = Row(r.record.q, brake, n);
  for (std::size_t i = brake; i < ticks.size(); ++i) ASSERT_EQ(Row(r.record.q_ref, i, n), q_hold) << i;
  EXPECT_EQ(rig.controller->mode(), ControlMode::kPosition);
  EXPECT_LT(rig.plant->qd().norm(), 1e-3);
  EXPECT_LT((rig.plant->q() - q_hold).norm(), 1e-3);
}

TEST(TickLoop, ANonFinitePlantStateStopsTheRun) {
  Rig rig;
  rig.plant->nan_after_step = 100;
  const SimulationResult r = rig.Run("shaper", 1.0);
  EXPECT_EQ(r.status, "diverged: non-finite state at t = 0.1 s");
  EXPECT_EQ(r.record.ticks.size(), 100u);  // the tick whose step diverged is kept
  EXPECT_EQ(r.record.q.size(), 300u);
  EXPECT_EQ(rig.plant->steps, 100);
  EXPECT_DOUBLE_EQ(r.simulated_time, 0.1);
}

// The pose record is sized (and its memory touched) before the first tick and
// trimmed to what was recorded: a run that stops early keeps exactly its frames; the loop's own time
// excludes that set-up and the metrics.
TEST(TickLoop, ThePoseRecordIsSizedBeforeTheLoopAndTrimmedToTheFramesRecorded) {
  Rig rig;
  rig.plant->nan_after_step = 155;  // stops after tick 154: frames at ticks 0, 10, ..., 150
  const SimulationResult r = rig.Run("shaper", 1.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.poses.frames(), 16u);
  EXPECT_EQ(r.poses.data.size(), 16u * (1 + 7 * 3));
  EXPECT_EQ(r.poses.data[15 * (1 + 7 * 3)], 0.15);  // the last frame's time
  EXPECT_GT(r.loop_time, 0.0);
  EXPECT_LE(r.loop_time, r.wall_time);
  EXPECT_LE(r.physics_time, r.loop_time);
}

TEST(TickLoop, AJointPastFiveTimesItsSpeedLimitStopsTheRun) {
  Rig rig;
  rig.plant->speed_after_step = 50;
  rig.plant->speed = -10.5;  // the shoulder's limit is 2 rad/s
  const SimulationResult r = rig.Run("shaper", 1.0);
  EXPECT_EQ(r.status, "diverged: joint shoulder speed 10.5 rad/s exceeds 5x its limit 2 rad/s at t = 0.05 s");
  EXPECT_EQ(r.record.ticks.size(), 50u);
}

TEST(TickLoop, ThePrismaticJointsSpeedIsInMetresPerSecond) {
  Rig rig;
  rig.prismatic = {false, true, false};  // the message's unit follows the joint's type
  rig.plant->speed_after_step = 50;
  rig.plant->speed = -10.5;
  const SimulationResult r = rig.Run("shaper", 1.0);
  EXPECT_EQ(r.status, "diverged: joint shoulder speed 10.5 m/s exceeds 5x its limit 2 m/s at t = 0.05 s");
}

TEST(TickLoop, ANonFiniteOrAbsurdForceStopsTheRun) {
  {
    Rig rig;
    rig.plant->force = [](int step) -> Eigen::Vector3d {
      return step == 200 ? Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0) : Eigen::Vector3d::Zero();
    };
    const SimulationResult r = rig.Run("reflex", 1.0);
    EXPECT_EQ(r.status, "diverged: non-finite force or reference at t = 0.2 s");
    EXPECT_EQ(r.record.ticks.size(), 201u);
  }
  {
    Rig rig;
    rig.plant->force = [](int step) -> Eigen::Vector3d { return PushAfter(10, step) * 1e5; };
    const SimulationResult r = rig.Run("shaper", 1.0);
    EXPECT_EQ(r.status, "diverged: sensor force 200000 N exceeds 100000 N at t = 0.01 s");
    EXPECT_EQ(r.record.ticks.size(), 11u);
  }
}

}  // namespace
}  // namespace refshape::sim
