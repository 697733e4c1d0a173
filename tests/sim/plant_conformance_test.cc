// The plant conformance suite: one set of physical checks every physics engine behind PlantPort must
// pass, instantiated once per engine (`physics.engine`). Each check compares the engine with a law
// computed here from the model (the controller's own KDL model of the robot, the contact's SI
// stiffness and damping), never with a recorded number of an engine:
//   - the free-arm impact on the wood set-up against the analytic Kelvin-Voigt peak (the effective
//     mass from J M^-1 J^T);
//   - gravity hold by the model's G(q); F = k depth at rest; the embedded controller's tracking (both
//     controllers);
//   - the finger servos' static deflection, the forearm tissue's static press, determinism.
// docs/simulator.md "Conformance" states every bound and what was measured on each engine.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>


#include "plant_conformance_rig.h"
#include "refshape/io/input_error.h"
#include "refshape/sim/urdf_loader.h"
#include "refshape/sim/robot_model.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/soft_tissue.h"

namespace refshape::sim {
namespace {
namespace fs = std::filesystem;
using conformance::EngineRig;

const fs::path kScenarios = fs::path(REFSHAPE_SOURCE_DIR) / "scenarios";

// The analytic reference of the impact: a mass m meeting a Kelvin-Voigt contact (k, c) at speed v,
// m x'' = -(k x + c x'), x(0) = 0, x'(0) = v, the force k x + c x' (the contact pulls nothing: the
// peak comes long before the force would turn negative). Its peak in closed form: with
// x = v/wd e^{-z w t} sin(wd t), F(t) is a damped sinusoid whose maximum is at the first zero of F'.
struct KelvinVoigtPeak {
  double force = 0.0;  // [N]
  double time = 0.0;   // after first touch [s]
  double depth = 0.0;  // [m]
};
KelvinVoigtPeak AnalyticPeak(double m, double k, double c, double v) {
  const double w = std::sqrt(k / m), z = c / (2.0 * std::sqrt(k * m));
  const double wd = w * std::sqrt(1.0 - z * z), s = z * w;
  auto x = [&](double t) { return v / wd * std::exp(-s * t) * std::sin(wd * t); };
  auto xd = [&](double t) { return v / wd * std::exp(-s * t) * (wd * std::cos(wd * t) - s * std::sin(wd * t)); };
  auto f = [&](double t) { return k * x(t) + c * xd(t); };
  // F' = k x' + c x'' = k x' - (c/m)(k x + c x'): bisect its sign change in (0, pi/wd).
  auto fd = [&](double t) { return k * xd(t) - c / m * f(t); };
  double lo = 0.0, hi = M_PI / wd;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (fd(mid) > 0 ? lo : hi) = mid;
  }
  return {f(lo), lo, x(lo)};
}

// A pair's contact as contact.h defines it: stiffness in series, the damping of two layers in series.
struct PairContact {
  double k = 0.0, c = 0.0;
};
PairContact SeriesContact(const ContactMaterial& a, double k_b, double c_b) {
  const double k_a = a.stiffness;
  const double wa = k_b / (k_a + k_b), wb = k_a / (k_a + k_b);
  return {1.0 / (1.0 / k_a + 1.0 / k_b), a.damping * wa * wa + c_b * wb * wb};
}

class PlantConformance : public ::testing::TestWithParam<std::string> {
 protected:
  const std::string& engine() const { return GetParam(); }
  // The shipped scenario `file` on this test's engine.
  Scenario Load(const std::string& file, std::vector<Override> extra = {}) const {
    return conformance::LoadOnEngine(kScenarios / file, engine(), std::move(extra));
  }
};

// Only while an engine's plant is not in this build (the suite is instantiated for every engine
// `physics.engine` names).
#define REFSHAPE_SKIP_IF_ABSENT()                                                            \
  do {                                                                                       \
    if (!conformance::EngineAvailable(engine()))                                             \
      GTEST_SKIP() << "physics.engine: " << engine() << " has no plant in this build yet"; \
  } while (0)

// The checks an engine's plant is known to fail today, each with what was measured: named here so
// that ctest shows them (skipped with the reason), never passed. Remove an entry once its engine
// meets the check.
#define REFSHAPE_SKIP_KNOWN_DEFECT(check)                                                         \
  do {                                                                                            \
    if (const char* why = conformance::KnownDefect(engine(), check)) GTEST_SKIP() << engine() << ": " << why; \
  } while (0)

// The configuration of the shipped wood run at its first contact (tick 2019: the hold and half the
// quintic), from a run of the default engine: the same start for every engine.
const Eigen::VectorXd& WoodFirstContactPosture() {
  static const Eigen::VectorXd q = [] {
    const Scenario s = LoadScenario(kScenarios / "wood_contact.yaml", {ParseOverride("duration=2.1")});
    Simulation sim(s);
    const SimulationResult r = sim.Run();
    const std::size_t n = r.record.joint_names.size(), tick = 2019;
    Eigen::VectorXd out(static_cast<Eigen::Index>(n));
    for (std::size_t j = 0; j < n; ++j) out[static_cast<Eigen::Index>(j)] = r.record.q[tick * n + j];
    return out;
  }();
  return q;
}

struct ImpactResult {
  double peak = 0.0;       // largest normal force [N]
  double t_touch = -1.0;   // first tick with contact [s]
  double t_peak = 0.0;     // [s]
  double duration = 0.0;   // time in contact [s]
};

// The free arm (zero torques, no gravity) thrown at the wood face at `speed`, the fingertip moving
// along -y with the minimum-norm joint velocity; `dt` the control step.
ImpactResult FreeArmImpact(const std::string& engine, const Scenario& wood, double dt,
                           const Eigen::VectorXd& q0, const Eigen::VectorXd& qd0) {
  Scenario s = wood;
  s.physics.gravity = 0.0;
  s.physics.dt = dt;
  EngineRig rig = conformance::MakeRig(engine, s, q0, qd0);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(q0.size());
  ImpactResult out;
  const int steps = static_cast<int>(std::lround(0.15 / dt));
  double last_contact = -1.0;
  for (int i = 1; i <= steps; ++i) {
    rig.plant->SetJointTorques(tau);
    rig.plant->Step();
    const ContactReading& c = rig.plant->LinkContact(rig.sensor_link);
    const double fn = c.F_W.y();  // the face's normal is +y
    if (c.in_contact) {
      if (out.t_touch < 0) out.t_touch = i * dt;
      last_contact = i * dt;
    }
    if (fn > out.peak) {
      out.peak = fn;
      out.t_peak = i * dt;
    }
  }
  out.duration = out.t_touch < 0 ? 0.0 : last_contact - out.t_touch + dt;
  return out;
}

// Bullet's compliant contact row is an implicit (backward Euler) spring-damper: its erp and cfm make
// the row's impulse h F with F = k (x + h v+) + c v+, v+ = v - h F / m (contact.h). The peak that
// discrete law gives for the same mass, contact and gap, stepped at h: it loses energy as ~(pi/4) w h
// over the compression, 4.3 % at the shipped 1 ms (w h = 0.055), 0.6 % at 0.1 ms.
double ImplicitEulerPeak(double m, double k, double c, double v, double gap, double h) {
  double x = -gap, xd = v, peak = 0.0;
  for (int i = 0, n = static_cast<int>(std::lround(0.15 / h)); i < n; ++i) {
    double vn = (xd - h / m * k * x) / (1.0 + h / m * (k * h + c));
    double f = k * (x + h * vn) + c * vn;
    if (f < 0.0) {  // a unilateral row: no pull, the gap closes freely
      f = 0.0;
      vn = xd;
    }
    x += h * vn;
    xd = vn;
    peak = std::max(peak, f);
  }
  return peak;
}

// MuJoCo's soft contact as the plant maps it (mujoco_plant.h), stepped as MuJoCo steps it, without
// MuJoCo: semi-implicit Euler at h, the contact's three rows (the normal n and two tangents) solved
// each step from the positions and velocities at the step's start,
//   (A + R) f = a_ref,   a_ref_n = K d x + B x',  K = k (1 - d) A0 / d^2,  B = c (1 - d) A0 / d,
//   a_ref_t = -v_t / h (the plant's dead-beat friction rows),
//   R = diag(R_n, R_t, R_t),  R_n = (1 - d)/d A0,  R_t = R_n / impratio (the elliptic cone),
//   v+ = v + h A f,   p+ = p + h v+,
// x the depth (MuJoCo's -dist), A = J M^-1 J^T of the contact point (held at the first-contact
// posture: the impact moves it 2 mm), A0 the pair's diagonal approximation. The rows are active while
// x > 0 (MuJoCo's dist < 0) and f_n > 0; the fingertip sticks (the friction force inside the cone,
// checked). The arm's velocity-product forces (a0: 1e-3 of the contact's acceleration here) are left
// out. As h -> 0 this is the Kelvin-Voigt contact with f = (k x + c x') / (1 + A_n / R_n).
struct SoftRowLaw {
  double peak = 0.0;             // largest normal force [N]
  double cone_at_peak = 0.0;     // |f_t| / (mu f_n) there (< 1: stuck)
};
SoftRowLaw MujocoSoftContactPeak(const Eigen::Matrix3d& A_W, const Eigen::Vector3d& v0_W, double gap, double k,
                                 double c, double d, double A0, double impratio, double mu, double h) {
  // Contact frame rows: the face's normal +y (the separating direction) and the tangents z, x.
  Eigen::Matrix3d P;
  P << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  const Eigen::Matrix3d A = P * A_W * P.transpose();
  const double Rn = (1 - d) / d * A0, K = k * (1 - d) * A0 / (d * d), B = c * (1 - d) * A0 / d;
  const Eigen::Matrix3d AR = A + Eigen::Vector3d(Rn, Rn / impratio, Rn / impratio).asDiagonal().toDenseMatrix();
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(AR);
  Eigen::Vector3d v = P * v0_W;
  double sep = gap;  // MuJoCo's dist along n [m]
  SoftRowLaw out;
  for (int i = 0, n = static_cast<int>(std::lround(0.15 / h)); i < n; ++i) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    if (sep < 0) {
      const Eigen::Vector3d aref(-B * v[0] - K * d * sep, -v[1] / h, -v[2] / h);
      f = lu.solve(aref);
      if (f[0] <= 0) f.setZero();
    }
    if (f[0] > out.peak) {
      out.peak = f[0];
      out.cone_at_peak = f.tail<2>().norm() / (mu * f[0]);
    }
    v += h * (A * f);
    sep += h * v[0];
  }
  return out;
}


TEST_P(PlantConformance, FreeArmImpactPeaksAtTheAnalyticSpringDamperForce) {
  REFSHAPE_SKIP_IF_ABSENT();
  REFSHAPE_SKIP_KNOWN_DEFECT("impact");
  // The shipped wood set-up with its face moved 0.5 mm back along -y, so that the posture of first
  // contact starts just short of the face (0.475 mm: it was 0.025 mm deep at that tick).
  Scenario wood = Load("wood_contact.yaml");
  wood.obstacle.box.center.y() -= 5e-4;
  EngineRig probe = conformance::MakeRig(engine(), wood, WoodFirstContactPosture(),
                                         Eigen::VectorXd::Zero(WoodFirstContactPosture().size()));
  const RobotModel& model = *probe.model;
  const Eigen::VectorXd& q0 = WoodFirstContactPosture();
  // The dome's centre (the controlled point) and, one radius towards the face, its pole: the contact
  // point, where friction holds the fingertip (the stuck mass is the pole's; at the centre it would
  // be 6.177 kg instead of 6.246, 0.6 % less peak force).
  const Eigen::Vector3d p_LP = Eigen::Vector3d::Zero();
  const Eigen::MatrixXd J_centre = model.PointJacobian(q0, probe.model_sensor_link, p_LP);
  const Eigen::Vector3d centre = model.PointPosition(q0, probe.model_sensor_link, p_LP);
  const double radius = probe.sensor_radius;
  const double face = wood.obstacle.box.center.y() + 0.5 * wood.obstacle.box.size.y();
  const double gap = centre.y() - radius - face;
  ASSERT_GT(gap, 0.0) << "tick 2019's posture already touches the face";
  ASSERT_LT(gap, 2e-3);
  const Eigen::Vector3d pole_W = centre - Eigen::Vector3d(0, radius, 0);
  const Eigen::Isometry3d X_WL = model.LinkPose(q0, probe.model_sensor_link);
  const Eigen::Vector3d pole_L = X_WL.inverse() * pole_W;
  const Eigen::MatrixXd J = model.PointJacobian(q0, probe.model_sensor_link, pole_L);
  const Eigen::MatrixXd M = model.MassMatrix(q0);
  const Eigen::Matrix3d A = J * M.ldlt().solve(J.transpose());
  const double m_stuck = A.inverse()(1, 1);  // the fingertip held by friction: (A^-1)_yy
  const double m_free = 1.0 / A(1, 1);             // frictionless along the normal
  const double speed = 0.1;  // [m/s]
  // The minimum-norm joint velocity moving the dome's centre along -y at `speed`.
  const Eigen::Vector3d v_W(0, -speed, 0);
  const Eigen::VectorXd qd0 = J_centre.transpose() * (J_centre * J_centre.transpose()).ldlt().solve(v_W);

  const ContactMaterial dome = wood.sensor.dome(radius);
  const PairContact pair = SeriesContact(dome, wood.obstacle.box.stiffness, wood.obstacle.box.damping);
  const KelvinVoigtPeak stuck = AnalyticPeak(m_stuck, pair.k, pair.c, speed);
  const KelvinVoigtPeak free = AnalyticPeak(m_free, pair.k, pair.c, speed);
  RecordProperty("gap_m", std::to_string(gap));
  RecordProperty("A_yy_per_kg", std::to_string(A(1, 1)));
  RecordProperty("m_stuck_kg", std::to_string(m_stuck));
  RecordProperty("k_N_per_m", std::to_string(pair.k));
  RecordProperty("c_Ns_per_m", std::to_string(pair.c));
  RecordProperty("analytic_peak_stuck_N", std::to_string(stuck.force));
  RecordProperty("analytic_peak_frictionless_N", std::to_string(free.force));

  const ImpactResult shipped = FreeArmImpact(engine(), wood, wood.physics.dt, q0, qd0);
  const double error = shipped.peak / stuck.force - 1.0;
  RecordProperty("peak_N", std::to_string(shipped.peak));
  RecordProperty("peak_error", std::to_string(error));
  std::printf("[%s] m_stuck %.4f kg (A_yy %.4f 1/kg), k %.1f N/m, c %.3f N s/m, gap %.3f mm: analytic %.3f N "
              "(frictionless %.3f N) at %.1f ms; engine %.3f N at %.1f ms after touch (%+.2f %%), "
              "contact %.1f ms\n",
              engine().c_str(), m_stuck, A(1, 1), pair.k, pair.c, gap * 1e3, stuck.force, free.force,
              stuck.time * 1e3, shipped.peak, (shipped.t_peak - shipped.t_touch) * 1e3, 100 * error,
              shipped.duration * 1e3);
  // The fingertip sticks: the analytic reference is the stuck one, well above the frictionless one.
  ASSERT_GT(stuck.force, 1.3 * free.force);
  // Each engine's own discrete contact law, stepped here without the engine, at the shipped step and
  // at a tenth of it: the engine must meet it to 0.5 %, and the impact's bound at the shipped step is
  // that law's cost against the continuous peak plus 0.5 % (never more than 3 % but for
  // Bullet, whose implicit spring costs 4.3 % at 1 ms by its own law).
  double law = 0.0, law_tenth = 0.0;
  if (engine() == "bullet") {
    law = ImplicitEulerPeak(m_stuck, pair.k, pair.c, speed, gap, wood.physics.dt);
    law_tenth = ImplicitEulerPeak(m_stuck, pair.k, pair.c, speed, gap, wood.physics.dt / 10);
    RecordProperty("implicit_euler_peak_N", std::to_string(law));
  } else if (engine() == "mujoco") {
    const double A0 = conformance::MujocoPairInvWeight(probe, probe.sensor_link, probe.obstacle);
    ASSERT_TRUE(std::isfinite(A0)) << "no MuJoCo pair of the sensor with the wood";
    const Eigen::Vector3d v_pole = J * qd0;  // the contact point's velocity (the centre's is 0.1 m/s along -y)
    const MujocoSettings& mj = wood.physics.mujoco;
    const double mu = dome.friction * wood.obstacle.box.friction, h = wood.physics.dt / mj.substeps;
    auto soft = [&](double step) {
      return MujocoSoftContactPeak(A, v_pole, gap, pair.k, pair.c, mj.impedance, A0, mj.impratio, mu, step);
    };
    const SoftRowLaw at_step = soft(h), at_tenth = soft(h / 10), limit = soft(1e-6);
    law = at_step.peak;
    law_tenth = at_tenth.peak;
    RecordProperty("soft_row_law_peak_N", std::to_string(law));
    std::printf("[mujoco] its soft-row contact law (A0 %.4f 1/kg, d %g, impratio %g): %.3f N at %g s (%+.2f %%), "
                "%.3f N at %g s, %.3f N at 1e-6 s (%+.2f %%: the A/R of d); |f_t| / (mu f_n) at the peak %.2f\n",
                A0, mj.impedance, mj.impratio, law, h, 100 * (law / stuck.force - 1), law_tenth, h / 10,
                limit.peak, 100 * (limit.peak / stuck.force - 1), at_step.cone_at_peak);
    EXPECT_LT(at_step.cone_at_peak, 1.0) << "the law's fingertip slips at the peak";
    EXPECT_NEAR(limit.peak, stuck.force, 0.005 * stuck.force) << "the law tends to the continuous spring-damper";
    EXPECT_LT(std::abs(law / stuck.force - 1), 0.03) << "the mapping's cost at the shipped step";
  }
  if (law > 0) {
    std::printf("[%s] its discrete contact law at %g s: %.3f N (%+.2f %% of the continuous peak); the engine is "
                "%+.2f %% off that law\n",
                engine().c_str(), wood.physics.dt, law, 100 * (law / stuck.force - 1), 100 * (shipped.peak / law - 1));
    EXPECT_NEAR(shipped.peak, law, 0.005 * law) << engine() << " against its own discrete contact law";
  }
  const double tolerance = law > 0 ? std::abs(law / stuck.force - 1) + 0.005 : 0.03;
  RecordProperty("bound", std::to_string(tolerance));
  EXPECT_LT(std::abs(error), tolerance)
      << engine() << ": impact peak " << shipped.peak << " N against the analytic " << stuck.force << " N";
  EXPECT_NEAR(shipped.duration, M_PI / std::sqrt(pair.k / m_stuck), 0.1 * M_PI / std::sqrt(pair.k / m_stuck))
      << "contact duration against half the undamped period";
  // Converges to the analytic peak as the step shrinks (whatever the step's cost at 1 ms).
  const ImpactResult fine = FreeArmImpact(engine(), wood, wood.physics.dt / 10, q0, qd0);
  const double fine_error = fine.peak / stuck.force - 1.0;
  RecordProperty("peak_tenth_step_N", std::to_string(fine.peak));
  std::printf("[%s] at dt / 10: %.3f N (%+.2f %%)\n", engine().c_str(), fine.peak, 100 * fine_error);
  EXPECT_LT(std::abs(fine_error), 0.01) << "at a tenth of the step";
  if (law_tenth > 0) {
    std::printf("[%s] its law at dt / 10: %.3f N; the engine is %+.3f %% off it\n", engine().c_str(), law_tenth,
                100 * (fine.peak / law_tenth - 1));
    EXPECT_NEAR(fine.peak, law_tenth, 0.005 * law_tenth) << engine() << " against its own law at a tenth of the step";
  }

  EXPECT_LE(std::abs(fine_error), std::abs(error) + 1e-3);
}

// The controller's model G(q) holds the engine's arm still at home: no PD, gravity on, 2 s.
TEST_P(PlantConformance, GravityCompensationByTheModelHoldsTheArm) {
  REFSHAPE_SKIP_IF_ABSENT();
  const Scenario s = Load("wood_contact.yaml", {ParseOverride("obstacle.type=none")});
  EngineRig probe = conformance::MakeRig(engine(), s, Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd q_home(static_cast<Eigen::Index>(probe.profile.arm_joints.size()));
  for (std::size_t i = 0; i < probe.profile.arm_joints.size(); ++i)
    q_home[static_cast<Eigen::Index>(i)] = probe.profile.home.at(probe.profile.arm_joints[i]);
  EngineRig rig = conformance::MakeRig(engine(), s, q_home, Eigen::VectorXd::Zero(q_home.size()));
  Eigen::VectorXd g(q_home.size());
  for (int i = 0; i < 2000; ++i) {
    rig.model->Gravity(rig.plant->q(), g);
    rig.plant->SetJointTorques(g);
    rig.plant->Step();
  }
  const double drift = (rig.plant->q() - q_home).cwiseAbs().maxCoeff();
  RecordProperty("drift_rad", std::to_string(drift));
  std::printf("[%s] gravity hold, 2 s: max joint drift %.3g rad\n", engine().c_str(), drift);
  EXPECT_LT(drift, 1e-6);
}

// The dome pressed statically into a compliant box by the position controller: the normal force is
// k depth with k the two materials in series, and the rest lies inside the friction cone.
TEST_P(PlantConformance, StaticPressIsStiffnessTimesDepth) {
  REFSHAPE_SKIP_IF_ABSENT();
  const double k_box = 2.0e4, k_dome = 2.0e4;  // in series: 1e4 N/m
  // The nominal ends with the dome's centre 8 mm from the face (radius 10 mm): 2 mm of overlap.
  const Scenario s = Load("wood_contact.yaml", {ParseOverride("strategy.type=none"), ParseOverride("duration=4.5"),
                                                ParseOverride("trajectory.end=[-0.852,-0.005,0.501]"),
                                                ParseOverride("trajectory.duration=2.0"),
                                                ParseOverride("obstacle.box.stiffness=" + std::to_string(k_box)),
                                                ParseOverride("obstacle.box.damping=50"),
                                                ParseOverride("sensor.dome_stiffness=" + std::to_string(k_dome))});
  const SimulationResult r = Simulation(s).Run();
  ASSERT_TRUE(r.ok()) << r.status;
  const run_folder::TickSample& k = r.record.ticks.back();
  const double k_series = 1.0 / (1.0 / k_box + 1.0 / k_dome);
  ASSERT_GT(k.penetration, 1e-4);
  std::printf("[%s] static press: F_n %.4f N, k depth %.4f N (depth %.4f mm)\n", engine().c_str(), k.f_true.y(),
              k_series * k.penetration, k.penetration * 1e3);
  RecordProperty("force_N", std::to_string(k.f_true.y()));
  RecordProperty("k_depth_N", std::to_string(k_series * k.penetration));
  EXPECT_NEAR(k.f_true.y(), k_series * k.penetration, 0.01 * k.f_true.y());
  EXPECT_LE(std::hypot(k.f_true.x(), k.f_true.z()), 0.7 * k.f_true.y() + 1e-9) << "beyond the friction cone";
  EXPECT_GT(k.contact_normal.y(), 0.999);
}

// What the plant reports after a Step is of one state: the links' poses are the forward kinematics of
// q() (a pose one substep behind q reads as a tracking error of v h to the controller), the arm
// falling freely under gravity from rest at a moving speed.
TEST_P(PlantConformance, LinkPosesAfterAStepAreTheKinematicsOfTheReportedState) {
  REFSHAPE_SKIP_IF_ABSENT();
  const Scenario s = Load("wood_contact.yaml", {ParseOverride("obstacle.type=none")});
  const Eigen::VectorXd q0 = WoodFirstContactPosture();
  const Eigen::VectorXd qd0 = Eigen::VectorXd::Constant(q0.size(), 0.5);  // [rad/s]
  EngineRig rig = conformance::MakeRig(engine(), s, q0, qd0);
  double worst = 0.0, moved = 0.0;
  const Eigen::Vector3d p_start = rig.plant->LinkPose(rig.sensor_link).translation();
  for (int i = 0; i < 20; ++i) {
    rig.plant->SetJointTorques(Eigen::VectorXd::Zero(q0.size()));
    rig.plant->Step();
    const Eigen::Isometry3d X = rig.plant->LinkPose(rig.sensor_link);
    const Eigen::Isometry3d X_model = rig.model->LinkPose(rig.plant->q(), rig.model_sensor_link);
    worst = std::max(worst, (X.translation() - X_model.translation()).norm());
    moved = (X.translation() - p_start).norm();
  }
  std::printf("[%s] sensor pose after a Step against FK(q()): %.3g m (moved %.3g m in 20 steps)\n", engine().c_str(),
              worst, moved);
  ASSERT_GT(moved, 5e-3);  // a pose one Step behind would be ~0.4 mm off
  EXPECT_LT(worst, 1e-9);
}

// Both embedded controllers on the engine, no contact, the 0.3 m/s quintic: computed_torque (its
// exact model) follows to micrometres; pd_gravity (no feedforward) lags by about a millimetre.
TEST_P(PlantConformance, BothControllersTrackTheNominal) {
  REFSHAPE_SKIP_IF_ABSENT();
  REFSHAPE_SKIP_KNOWN_DEFECT("tracking");
  auto rms = [&](const char* type) {
    const Scenario s = Load("wood_contact.yaml", {ParseOverride("obstacle.type=none"), ParseOverride("duration=1.6"),
                                                  ParseOverride("record.pose_rate=0"),
                                                  ParseOverride("trajectory.contact_velocity=0.3"),
                                                  ParseOverride(std::string("controller.type=") + type)});
    const SimulationResult r = Simulation(s).Run();
    EXPECT_TRUE(r.ok()) << r.status;
    EXPECT_LT((r.record.ticks.back().s - s.trajectory.end).norm(), 2e-3) << type << " ends at the nominal's end";
    return r.metrics.tracking_rms_before_contact;
  };
  const double ct = rms("computed_torque"), pd = rms("pd_gravity");
  std::printf("[%s] tracking RMS at 0.3 m/s: computed_torque %.3g m, pd_gravity %.3g m\n", engine().c_str(), ct, pd);
  RecordProperty("computed_torque_rms_m", std::to_string(ct));
  RecordProperty("pd_gravity_rms_m", std::to_string(pd));
  EXPECT_LT(ct, 2e-6);
  EXPECT_LT(pd, 2e-3);
  EXPECT_GT(pd, 5e-4);  // the lag of a PD without feedforward: the check can tell the two apart
}

// The index finger held by the plant's servos (stiffness K on ffj4, ffj3, ffj2; ffj1 follows ffj2
// through its <mimic>), the arm's joints frozen at home, gravity off, pressed by a rigid frictionless
// plate along its most compliant direction u: the fingertip's static deflection is C F,
// C = J J^T / K (a follower's column added to its leader's: the servo's torque drives both).
TEST_P(PlantConformance, FingerServosDeflectByTheirStiffnessThroughTheFingerJacobian) {
  REFSHAPE_SKIP_IF_ABSENT();
  REFSHAPE_SKIP_KNOWN_DEFECT("finger_servos");
  const RobotProfile profile = LoadRobotProfile(fs::path(REFSHAPE_SOURCE_DIR) / "robots" / "lwr4plus_shadow_lite" / "profile.yaml");
  RobotDescription d = LoadRobotDescription(profile.urdf);
  std::map<std::string, double> frozen = profile.frozen_joints;
  for (const std::string& j : {"ffj4", "ffj3", "ffj2", "ffj1"}) frozen.erase(j);
  for (const std::string& j : profile.arm_joints) frozen[j] = profile.home.at(j);
  FreezeJoints(d, frozen);
  constexpr double kK = 10.0, kD = 0.002;  // N m/rad, N m s/rad (the scenario's hand.finger_* defaults)
  const std::map<std::string, double> target{{"ffj4", 0.1}, {"ffj3", 0.3}, {"ffj2", 0.3}};
  PhysicsConfig c;
  c.gravity = 0.0;
  c.bullet.substeps = 4;
  c.mujoco.substeps = 4;
  c.lump_rigid_links = true;
  c.separate_links = {"ff_sensor"};
  for (const auto& [joint, q] : target) c.joint_servos.push_back({joint, q, kK, kD});
  const int ff = d.LinkIndex("ff_sensor");
  conformance::BareWorld world{d, Eigen::Isometry3d::Identity(), c, {{ff, OptoForceDomeMaterial()}}, {}};
  EngineRig free = conformance::MakeBareRig(engine(), world);
  const Eigen::Vector3d p0 = free.plant->LinkPose(ff).translation();
  for (int s = 0; s < 200; ++s) free.plant->Step();
  EXPECT_LT((free.plant->LinkPose(ff).translation() - p0).norm(), 1e-9);  // at rest on its targets

  const RobotDescription model_d = LumpFixedLinks(d, {"ff_sensor"});
  const RobotModel model(model_d, RobotModelOptions{});
  ASSERT_EQ(model.num_dofs(), 4);  // ffj4, ffj3, ffj2, ffj1 (KDL has no mimic)
  const Eigen::Vector4d q(0.1, 0.3, 0.3, 0.3);
  const Eigen::MatrixXd J4 = model.PointJacobian(q, model_d.LinkIndex("ff_sensor"), Eigen::Vector3d::Zero());
  ASSERT_LT((model.LinkPose(q, model_d.LinkIndex("ff_sensor")).translation() - p0).norm(), 1e-12);
  Eigen::Matrix3d J;
  J << J4.col(0), J4.col(1), J4.col(2) + J4.col(3);
  const Eigen::Matrix3d C = J * J.transpose() / kK;  // K_tip^-1 [m/N]
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d u = es.eigenvectors().col(2);  // the most compliant direction
  constexpr double kRadius = 0.01, kPush = 0.001, kThick = 0.01, kSide = 0.008;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
  X_WO.translation() = p0 + u * (kRadius - kPush + 0.5 * kThick);
  world.boxes.push_back({X_WO, Eigen::Vector3d(kSide, kSide, kThick),
                         ContactMaterial{1e9, 0.0, 0.0}});  // rigid next to the 2e4 N/m dome
  EngineRig pushed = conformance::MakeBareRig(engine(), world);
  // The plate (8 mm square) meets the dome only: the deflection is the servos' answer to the dome's
  // force alone (a plate also overlapping the distal phalanx at the start flings the finger, and it
  // may come to rest on either contact: RigidLinkOnAStiffPlateComesToRestFinite).
  const int distal = d.LinkIndex("ff_distal");
  for (int s = 0; s < 3000; ++s) {
    pushed.plant->Step();
    ASSERT_FALSE(pushed.plant->LinkContact(distal).in_contact) << "the plate touches ff_distal at step " << s;
  }
  const Eigen::Vector3d F = pushed.plant->LinkContact(ff).F_W;
  const Eigen::Vector3d delta = pushed.plant->LinkPose(ff).translation() - p0;
  ASSERT_GT(F.norm(), 0.3) << "the plate must press the dome";
  EXPECT_GT(-delta.dot(u), 0.9 * delta.norm());  // pushed away from the plate
  const Eigen::Vector3d predicted = C * F;
  std::printf("[%s] finger servos: F %.4f N, deflection %.4f mm, C F %.4f mm, |delta - C F| / |delta| = %.3g\n",
              engine().c_str(), F.norm(), delta.norm() * 1e3, predicted.norm() * 1e3,
              (delta - predicted).norm() / delta.norm());
  RecordProperty("deflection_m", std::to_string(delta.norm()));
  RecordProperty("relative_error", std::to_string((delta - predicted).norm() / delta.norm()));
  EXPECT_LT((delta - predicted).norm(), 0.03 * delta.norm())
      << "deflection " << delta.transpose() << " m, C F " << predicted.transpose() << " m, F " << F.transpose();
  pushed.plant->Step();  // one step later the state has not moved: static
  EXPECT_LT((pushed.plant->LinkPose(ff).translation() - p0 - delta).norm(), 1e-9);
}

// A rigid link (the world's default material) against a plate of 1e9 N/m (the stiffest a box takes),
// and of 1e6 N/m: contacts stiffer than the step resolves (the distal phalanx, 12 g, at h = 0.25 ms:
// w h ~ 40 and ~1.3 as explicit springs). The index finger on its servos starts with the plate 20 mm square overlapping both
// its dome and its distal phalanx (0.85 mm): the state stays finite and comes to rest with neither
// contact deeper than 0.1 mm.
TEST_P(PlantConformance, RigidLinkOnAStiffPlateComesToRestFinite) {
  REFSHAPE_SKIP_IF_ABSENT();
  const RobotProfile profile = LoadRobotProfile(fs::path(REFSHAPE_SOURCE_DIR) / "robots" / "lwr4plus_shadow_lite" / "profile.yaml");
  RobotDescription d = LoadRobotDescription(profile.urdf);
  std::map<std::string, double> frozen = profile.frozen_joints;
  for (const std::string& j : {"ffj4", "ffj3", "ffj2", "ffj1"}) frozen.erase(j);
  for (const std::string& j : profile.arm_joints) frozen[j] = profile.home.at(j);
  FreezeJoints(d, frozen);
  PhysicsConfig c;
  c.gravity = 0.0;
  c.bullet.substeps = 4;
  c.mujoco.substeps = 4;
  c.lump_rigid_links = true;
  c.separate_links = {"ff_sensor"};
  for (const auto& [joint, q] : std::map<std::string, double>{{"ffj4", 0.1}, {"ffj3", 0.3}, {"ffj2", 0.3}})
    c.joint_servos.push_back({joint, q, 10.0, 0.002});
  const int ff = d.LinkIndex("ff_sensor"), distal = d.LinkIndex("ff_distal");
  conformance::BareWorld world{d, Eigen::Isometry3d::Identity(), c, {{ff, OptoForceDomeMaterial()}}, {}};
  const Eigen::Vector3d p0 = conformance::MakeBareRig(engine(), world).plant->LinkPose(ff).translation();
  const RobotDescription model_d = LumpFixedLinks(d, {"ff_sensor"});
  const RobotModel model(model_d, RobotModelOptions{});
  const Eigen::MatrixXd J4 = model.PointJacobian(Eigen::Vector4d(0.1, 0.3, 0.3, 0.3), model_d.LinkIndex("ff_sensor"),
                                                 Eigen::Vector3d::Zero());
  Eigen::Matrix3d J;
  J << J4.col(0), J4.col(1), J4.col(2) + J4.col(3);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(J * J.transpose());
  const Eigen::Vector3d u = es.eigenvectors().col(2);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
  X_WO.translation() = p0 + u * (0.01 - 0.001 + 0.005);
  for (double k_plate : {1e9, 1e6}) {
    conformance::BareWorld w = world;
    w.boxes.push_back({X_WO, Eigen::Vector3d(0.02, 0.02, 0.01), ContactMaterial{k_plate, 0.0, 0.0}});
    EngineRig rig = conformance::MakeBareRig(engine(), w);
    bool touched = false;
    for (int s = 0; s < 3000; ++s) {
      rig.plant->Step();
      touched = touched || rig.plant->LinkContact(distal).in_contact;
      ASSERT_TRUE(rig.plant->StateFinite()) << "k_plate " << k_plate << ", step " << s;
    }
    EXPECT_TRUE(touched) << "the set-up must press the rigid phalanx, k_plate " << k_plate;
    if (engine() == "mujoco") {  // the phalanx's pair is MuJoCo's near-rigid constraint, the dome's the SI spring
      EXPECT_TRUE(conformance::MujocoPairIsRigid(rig, distal, 0));
      EXPECT_FALSE(conformance::MujocoPairIsRigid(rig, ff, 0));
    }
    const Eigen::Vector3d p = rig.plant->LinkPose(ff).translation();
    rig.plant->Step();
    const double moved = (rig.plant->LinkPose(ff).translation() - p).norm();
    const double depth = std::max(rig.plant->LinkContact(ff).penetration, rig.plant->LinkContact(distal).penetration);
    std::printf("[%s] rigid phalanx on a %g N/m plate: at rest to %.3g m per step, deepest %.4f mm, "
                "F dome %.4f N, F phalanx %.4f N\n", engine().c_str(), k_plate, moved, depth * 1e3,
                rig.plant->LinkContact(ff).F_W.norm(), rig.plant->LinkContact(distal).F_W.norm());
    EXPECT_LT(moved, 1e-9) << "k_plate " << k_plate;
    EXPECT_LT(depth, 1e-4) << "k_plate " << k_plate;
  }
}

// The dome pressed statically into the forearm (strategy none, the position controller holding a
// point 20 mm inside the skin: the mount yields too) for six relaxation times: the normal force is the relaxed viscoelastic
// Hertz law at the measured tissue depth, (1 - alpha) F_e(d), and the dome's compression is F / k_dome.
TEST_P(PlantConformance, TissueStaticPressFollowsTheRelaxedElasticLaw) {
  REFSHAPE_SKIP_IF_ABSENT();
  const Scenario s = Load("human_contact.yaml", {ParseOverride("strategy.type=none"), ParseOverride("duration=5.7"),
                                                 ParseOverride("record.pose_rate=0"),
                                                 ParseOverride("trajectory.end=[-0.852,-0.023,0.501]"),
                                                 ParseOverride("trajectory.duration=1.5")});
  const SimulationResult r = Simulation(s).Run();
  ASSERT_TRUE(r.ok()) << r.status;
  const run_folder::TickSample& k = r.record.ticks.back();
  const ForearmConfig& f = s.obstacle.forearm;
  const ViscoelasticTissue law = f.viscoelastic(0.01);
  const double F = k.f_true.norm(), relaxed = (1.0 - law.relaxation) * law.elastic.Force(k.tissue_depth);
  std::printf("[%s] tissue press: F %.4f N, tissue %.4f mm, dome %.4f mm; (1 - alpha) F_e(d) = %.4f N\n",
              engine().c_str(), F, k.tissue_depth * 1e3, k.dome_compression * 1e3, relaxed);
  RecordProperty("force_N", std::to_string(F));
  RecordProperty("relaxed_law_N", std::to_string(relaxed));
  ASSERT_GT(F, 1.0);
  EXPECT_NEAR(F, relaxed, 0.01 * F);
  EXPECT_NEAR(k.dome_compression, F / s.sensor.dome_stiffness, 0.01 * F / s.sensor.dome_stiffness);
}

// Two runs of the same scenario on the engine are bit-identical.
TEST_P(PlantConformance, TwoRunsAreBitIdentical) {
  REFSHAPE_SKIP_IF_ABSENT();
  const Scenario s = Load("wood_contact.yaml", {ParseOverride("duration=2.5")});
  const SimulationResult a = Simulation(s).Run(), b = Simulation(s).Run();
  ASSERT_TRUE(a.ok()) << a.status;
  ASSERT_EQ(a.record.ticks.size(), b.record.ticks.size());
  ASSERT_GT(a.metrics.true_sensors.norm, 1.0) << "the run reaches the contact";
  for (std::size_t i = 0; i < a.record.ticks.size(); ++i) {
    const run_folder::TickSample &x = a.record.ticks[i], &y = b.record.ticks[i];
    ASSERT_EQ(x.s, y.s) << i;
    ASSERT_EQ(x.f_true, y.f_true) << i;
    ASSERT_EQ(x.f_meas, y.f_meas) << i;
    ASSERT_EQ(x.penetration, y.penetration) << i;
  }
  EXPECT_EQ(a.record.q, b.record.q);
  EXPECT_EQ(a.record.tau, b.record.tau);
}

INSTANTIATE_TEST_SUITE_P(Engines, PlantConformance, ::testing::ValuesIn(conformance::Engines()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace refshape::sim
