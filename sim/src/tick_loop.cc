#include "refshape/sim/tick_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "refshape/io/demand.h"
#include "refshape/io/number_text.h"
#include "refshape/io/stop_signal.h"

namespace refshape::sim {
namespace {

constexpr double kAbsurdForce = 1e5;          // [N]: no contact of this robot is that strong
constexpr double kVelocityLimitFactor = 5.0;  // a joint this far past its speed limit has diverged

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace

// The state of one tick, filled in stage by stage.
struct TickLoop::Tick {
  int i = 0;
  run_folder::TickSample sample;   // t, s, forces and contact (Sense); sn, sd, detected (Strategy)
  const Eigen::VectorXd* q = nullptr;   // the plant's joint state at t (Sense)
  const Eigen::VectorXd* qd = nullptr;
  Eigen::Vector3d sn_velocity = Eigen::Vector3d::Zero();  // the nominal's velocity (Strategy) [m/s]
  StrategyCommand command;                                // (Strategy)
  const Eigen::VectorXd* q_ref = nullptr;                 // what the controller tracked (Control)
  const Eigen::VectorXd* qd_ref = nullptr;
  IkStatus ik_status = IkStatus::kOk;
  ControllerStatus controller_status = ControllerStatus::kOk;
  const Eigen::VectorXd* tau = nullptr;  // the torque command (Control)
};

TickLoop::TickLoop(const TickLoopParts& parts) : parts_(parts) {
  const TickLoopParts& p = parts_;
  REFSHAPE_DEMAND(p.plant && p.sensors && p.trajectory && p.strategy && p.ik && p.controller);
  n_ = static_cast<int>(p.joint_names.size());
  REFSHAPE_DEMAND(p.plant->q().size() == n_ && p.plant->qd().size() == n_);
  REFSHAPE_DEMAND(p.controller->num_dofs() == n_ && p.ik->q_ref().size() == n_);
  REFSHAPE_DEMAND(p.velocity_limits.size() == n_);
  REFSHAPE_DEMAND(p.prismatic.empty() || p.prismatic.size() == p.joint_names.size());
  REFSHAPE_DEMAND(p.sensors->size() == p.sensor_links.size());
  REFSHAPE_DEMAND(p.pose_bodies.size() == p.pose_links.size());
  REFSHAPE_DEMAND(p.obstacle >= 0 || std::find(p.pose_links.begin(), p.pose_links.end(), -1) == p.pose_links.end());
  REFSHAPE_DEMAND(p.dt > 0 && std::isfinite(p.duration) && p.pose_rate >= 0);
  n_ticks_ = static_cast<int>(std::lround(p.duration / p.dt));
  // Ticks between pose frames, rounded and bounded in double before the conversion: a rate so low
  // that the interval exceeds the run (record.pose_rate 1e-15: 1e18 ticks, beyond an int) records
  // the first frame only, never one every tick.
  if (p.pose_rate > 0) {
    const double every = std::round(1.0 / (p.pose_rate * p.dt));
    pose_every_ = !(every < static_cast<double>(std::max(n_ticks_, 1))) ? std::max(n_ticks_, 1)
                                                                        : std::max(1, static_cast<int>(every));
  }
  zeros_ = Eigen::VectorXd::Zero(n_);
  qd_ref_prev_ = Eigen::VectorXd::Zero(n_);
  qdd_ref_ = Eigen::VectorXd::Zero(n_);
}

TickLoop::~TickLoop() = default;

SimulationResult TickLoop::Run() {
  const auto wall_start = Clock::now();
  SimulationResult result;
  run_folder::RunRecord& rec = result.record;
  rec.dt = parts_.dt;
  rec.joint_names = parts_.joint_names;
  // Sized (not just reserved) up front: the pages are touched here, at set-up, not by the first write
  // of each page inside the tick loop (a reserved pose record was ~130 page faults inside the loop of
  // a 3 s run). Trimmed to what was recorded at the end.
  rec.Resize(static_cast<std::size_t>(n_ticks_));
  result.poses.bodies = parts_.pose_bodies;
  pose_values_ = 0;
  if (pose_every_ > 0)
    result.poses.data.assign(static_cast<std::size_t>((n_ticks_ + pose_every_ - 1) / pose_every_) *
                                 (1 + 7 * parts_.pose_bodies.size()),
                             0.0);

  int ticks_done = 0;
  const auto loop_start = Clock::now();
  for (int i = 0; i < n_ticks_; ++i) {
    if ((i & 1023) == 0) io::ThrowIfStopRequested();  // SIGINT/SIGTERM: leave (io/stop_signal.h)
    Tick k;
    k.i = i;
    k.sample.t = i * parts_.dt;
    Sense(k);
    Strategy(k);
    Control(k);
    Record(k, &result);
    StepPlant(k, &result);
    ++ticks_done;
    if (Diverged(k, &result.status)) break;
  }

  result.loop_time = Seconds(loop_start);
  rec.Resize(static_cast<std::size_t>(ticks_done));
  result.poses.data.resize(pose_values_);
  result.simulated_time = ticks_done * parts_.dt;
  run_folder::MetricsOptions mo;
  mo.iso_region = parts_.iso_region;
  mo.contact_radius = parts_.contact_radius;
  mo.detect_threshold = parts_.detect_threshold;
  mo.latch_delta = parts_.latch_delta;
  result.metrics = run_folder::ComputeMetrics(rec, mo);
  result.wall_time = Seconds(wall_start);
  return result;
}

void TickLoop::Sense(Tick& k) {
  PlantPort& plant = *parts_.plant;
  run_folder::TickSample& x = k.sample;
  k.q = &plant.q();
  k.qd = &plant.qd();
  x.s = plant.LinkPose(parts_.controlled_link) * parts_.controlled_offset;
  std::vector<SensorModel>& sensors = *parts_.sensors;
  for (std::size_t j = 0; j < parts_.sensor_links.size(); ++j) {
    const Eigen::Vector3d& f_true = plant.LinkContact(parts_.sensor_links[j]).F_W;
    x.f_true += f_true;
    x.f_meas += sensors[j].Update(f_true);
  }
  if (parts_.obstacle >= 0) {
    const ContactReading& c = plant.ObstacleContact(parts_.obstacle);
    x.contact = c.in_contact;
    x.f_obstacle = -c.F_W;      // the obstacle's force on the robot
    x.contact_normal = -c.n_W;  // c.n_W points into the obstacle
    x.penetration = c.penetration;
    x.tissue_depth = c.tissue_depth;
    x.dome_compression = c.dome_compression;
    const Eigen::Isometry3d X_WO = plant.ObstaclePose(parts_.obstacle);
    x.obstacle_position = X_WO.translation();
    x.obstacle_velocity = plant.ObstacleVelocity(parts_.obstacle);
    const Eigen::AngleAxisd r(X_WO.linear());
    x.obstacle_rotation = r.angle() * r.axis();
    x.obstacle_angular_velocity = plant.ObstacleAngularVelocity(parts_.obstacle);
  }
}

void TickLoop::Strategy(Tick& k) {
  run_folder::TickSample& x = k.sample;
  const TrajectorySample nominal = parts_.trajectory->Evaluate(x.t);
  x.sn = nominal.position;
  k.sn_velocity = nominal.velocity;
  const StrategyInput in{x.t, x.sn, x.f_meas, x.s, k.q};
  parts_.strategy->Step(in, &k.command);
  x.sd = k.command.sd;
  x.detected = k.command.detected;
  if (const shaper::ShaperState* st = k.command.shaper_state) {
    x.shaper_z = st->z;
    x.shaper_if = st->if_value;
    x.shaper_x = st->x;
  }
}

void TickLoop::Control(Tick& k) {
  const StrategyCommand& c = k.command;
  k.q_ref = c.q_ref;
  k.qd_ref = c.qd_ref;
  if (!k.q_ref) {
    DifferentialIk& ik = *parts_.ik;
    const Eigen::Vector3d& sd = k.sample.sd;
    k.ik_status = ik.Step(sd, k.i == 0 ? k.sn_velocity : Eigen::Vector3d((sd - sd_prev_) / parts_.dt));
    k.q_ref = &ik.q_ref();
    k.qd_ref = &ik.qd_ref();
  }
  REFSHAPE_DEMAND(k.qd_ref && k.q_ref->size() == n_ && k.qd_ref->size() == n_);
  sd_prev_ = k.sample.sd;
  // The reference acceleration: backward difference of the IK's reference velocity (tick_loop.h);
  // the run starts at rest, so the velocity before tick 0 is zero. A strategy's own joint reference
  // is a hold (reflex's brake): its acceleration is zero, not the jump from the IK's velocity.
  if (c.q_ref) {
    qdd_ref_.setZero();
  } else {
    qdd_ref_ = (*k.qd_ref - qd_ref_prev_) / parts_.dt;
  }
  qd_ref_prev_ = *k.qd_ref;
  EmbeddedController& controller = *parts_.controller;
  controller.SetMode(c.mode);
  k.controller_status = controller.Compute(*k.q, *k.qd, *k.q_ref, *k.qd_ref, qdd_ref_,
                                           c.tau_extra ? *c.tau_extra : zeros_);
  k.tau = &controller.tau();
}

void TickLoop::Record(const Tick& k, SimulationResult* result) {
  run_folder::RunRecord& rec = result->record;
  const std::size_t i = static_cast<std::size_t>(k.i);
  REFSHAPE_DEMAND(i < rec.ticks.size());
  rec.ticks[i] = k.sample;
  const std::size_t row = i * static_cast<std::size_t>(n_);
  for (int j = 0; j < n_; ++j) {
    rec.q[row + static_cast<std::size_t>(j)] = (*k.q)[j];
    rec.q_ref[row + static_cast<std::size_t>(j)] = (*k.q_ref)[j];
    rec.tau[row + static_cast<std::size_t>(j)] = (*k.tau)[j];
  }
  if (pose_every_ == 0 || k.i % pose_every_ != 0) return;
  std::vector<double>& d = result->poses.data;
  REFSHAPE_DEMAND(pose_values_ + 1 + 7 * parts_.pose_links.size() <= d.size());
  double* out = d.data() + pose_values_;
  *out++ = k.sample.t;
  for (int link : parts_.pose_links) {
    const Eigen::Isometry3d X = link >= 0 ? parts_.plant->LinkPose(link) : parts_.plant->ObstaclePose(parts_.obstacle);
    const Eigen::Quaterniond quat(X.linear());
    const Eigen::Vector3d p = X.translation();
    for (double v : {p.x(), p.y(), p.z(), quat.w(), quat.x(), quat.y(), quat.z()}) *out++ = v;
  }
  pose_values_ = static_cast<std::size_t>(out - d.data());
}

void TickLoop::StepPlant(const Tick& k, SimulationResult* result) {
  parts_.plant->SetJointTorques(*k.tau);  // refused if not finite: Diverged() stops the run then
  const auto step_start = Clock::now();
  parts_.plant->Step();
  result->physics_time += Seconds(step_start);
}

bool TickLoop::Diverged(const Tick& k, std::string* status) const {
  using io::ShortNumberText;
  const double t = k.sample.t, dt = parts_.dt;
  if (!parts_.plant->StateFinite() || !k.tau->allFinite()) {
    *status = "diverged: non-finite state at t = " + ShortNumberText(t + dt) + " s";
    return true;
  }
  const Eigen::VectorXd& qd = parts_.plant->qd();
  const Eigen::VectorXd& vmax = parts_.velocity_limits;
  for (int j = 0; j < n_; ++j) {
    if (std::abs(qd[j]) > kVelocityLimitFactor * vmax[j]) {
      const std::size_t u = static_cast<std::size_t>(j);
      const char* unit = !parts_.prismatic.empty() && parts_.prismatic[u] ? " m/s" : " rad/s";
      *status = "diverged: joint " + parts_.joint_names[u] + " speed " + ShortNumberText(std::abs(qd[j])) +
                unit + " exceeds " + ShortNumberText(kVelocityLimitFactor) + "x its limit " +
                ShortNumberText(vmax[j]) + unit + " at t = " + ShortNumberText(t + dt) + " s";
      return true;
    }
  }
  const run_folder::TickSample& x = k.sample;
  if (x.f_true.norm() > kAbsurdForce) {
    *status = "diverged: sensor force " + ShortNumberText(x.f_true.norm()) + " N exceeds " +
              ShortNumberText(kAbsurdForce) + " N at t = " + ShortNumberText(t) + " s";
    return true;
  }
  // A NaN force passes the bound above; the IK refuses a non-finite sd, the controller a non-finite
  // input (then tau = 0): none of them may let the run go on.
  if (!x.f_true.allFinite() || !x.f_meas.allFinite() || k.ik_status != IkStatus::kOk ||
      k.controller_status != ControllerStatus::kOk) {
    *status = "diverged: non-finite force or reference at t = " + ShortNumberText(t) + " s";
    return true;
  }
  return false;
}

}  // namespace refshape::sim
