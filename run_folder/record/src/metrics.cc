#include "refshape/run_folder/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace refshape::run_folder {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// ISO/TS 15066:2016 Table A.2: quasi-static force of the region [N]; the lowest quasi-static
// pressure of its specific areas [N/cm^2 -> Pa]; the transient multiplier (2 for force and pressure
// in these regions; the standard gives none for the skull, forehead and face, which are not here).
constexpr Iso15066Region kRegions[] = {
    // radial bone 190, forearm muscle 180, arm nerve 180 N/cm^2
    {"lower_arm", "lower arms and wrist joints", 160.0, 180e4, 2.0},
    // deltoid muscle 190, humerus 220 N/cm^2
    {"upper_arm", "upper arms and elbow joints", 150.0, 190e4, 2.0},
    // the lowest of the hand's areas: back of the (non-dominant) hand, 190 N/cm^2
    {"hand", "hands and fingers", 140.0, 190e4, 2.0},
    // sternum 120, pectoral muscle 170 N/cm^2
    {"chest", "chest", 140.0, 120e4, 2.0},
};

void Track(RunMetrics::PeakForce& p, const Eigen::Vector3d& f) {
  p.norm = std::max(p.norm, f.norm());
  p.axis = p.axis.cwiseMax(f.cwiseAbs());
}

// The relative normal speed at the first contact tick i_c (metrics.h); NaN without a contact, on
// the first tick, without the obstacle's velocity or without a contact normal.
double ImpactVelocity(const RunRecord& rec, std::size_t i_c) {
  const auto& ticks = rec.ticks;
  if (i_c == 0 || i_c >= ticks.size()) return kNaN;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::size_t i = i_c; i < ticks.size() && n.squaredNorm() == 0.0; ++i) n = ticks[i].contact_normal;
  if (n.squaredNorm() == 0.0) return kNaN;
  const Eigen::Vector3d v_robot = (ticks[i_c].s - ticks[i_c - 1].s) / rec.dt;
  return -(v_robot - ticks[i_c].obstacle_velocity).dot(n.normalized());  // NaN if no obstacle state
}

// The signed value of largest magnitude seen so far (the first one wins a tie).
void TrackExtreme(double& extreme, double v) {
  if (std::abs(v) > std::abs(extreme)) extreme = v;
}

// The contact gate of eq. 2 is open: some axis of the measured force at or above fth.
bool GateOpen(const TickSample& k, double fth) { return k.f_meas.cwiseAbs().maxCoeff() >= fth; }

// The metrics of the behaviour after detection (metrics.h): the latch, the yield, the creep, the
// stop and the reference's velocity jumps while the switch is under way. i_d < n.
void BehaviourAfterDetection(const RunRecord& rec, const MetricsOptions& opt, std::size_t i_d,
                             const Eigen::Vector3d* normal, RunMetrics* m) {
  const auto& ticks = rec.ticks;
  const std::size_t n = ticks.size();
  const double dt = rec.dt;
  // The latch: its progress u = max_j z_j / delta on every tick (NaN: no latch state).
  const auto progress = [&](std::size_t i) { return ticks[i].shaper_z.maxCoeff() / opt.latch_delta; };
  std::size_t i_complete = n;
  if (std::isfinite(progress(i_d))) {
    double u_max = 0.0, stall = 0.0;
    for (std::size_t i = i_d; i < n; ++i) {
      const double u = progress(i);
      u_max = std::max(u_max, u);
      if (u >= 1.0) {
        i_complete = i;
        break;
      }
      if (i > i_d && u == progress(i - 1)) stall += dt;
    }
    m->latch_progress_max = std::min(1.0, u_max);
    m->latch_time = i_complete < n ? ticks[i_complete].t - ticks[i_d].t : kNaN;
    m->latch_stall_time = stall;
    m->latch_stalled = stall > 0.0 ? 1.0 : 0.0;
    // The reference's velocity jumps while the switch is under way (after its own three stencils,
    // up to the three that see its completion), and the part of them the latch term makes.
    const std::size_t last = std::min(n - 1, i_complete == n ? n - 1 : i_complete + 2);
    const auto latch_term = [&](std::size_t i) -> Eigen::Vector3d {
      return ((ticks[i].shaper_if - ticks[i - 1].shaper_if).array() *
              (ticks[i - 1].shaper_x - ticks[i - 1].sn).array() / dt).matrix();
    };
    const auto track = [](double& into, double v) { into = std::isnan(into) ? v : std::max(into, v); };
    for (std::size_t i = std::max<std::size_t>(i_d, 2); i <= last; ++i) {
      const Eigen::Vector3d v1 = (ticks[i - 1].sd - ticks[i - 2].sd) / dt;
      const Eigen::Vector3d v2 = (ticks[i].sd - ticks[i - 1].sd) / dt;
      const double jump = (v2 - v1).norm();
      track(m->ref_jump_transition, jump);
      if (i < i_d + 3 || i < 3) continue;  // the switch's own stencils: ref_jump_switch
      track(m->ref_jump_latch, jump);
      track(m->latch_term_jump, (latch_term(i) - latch_term(i - 1)).norm());
    }
  }
  if (normal) {
    // The yield: the largest move back along the force from the deepest point reached so far.
    const Eigen::Vector3d s0 = ticks[i_d].s;
    double deepest = 0.0;
    m->yield_after_detect = 0.0;
    for (std::size_t i = i_d; i < n; ++i) {
      const double d = (ticks[i].s - s0).dot(*normal);
      deepest = std::max(deepest, d);
      m->yield_after_detect = std::max(m->yield_after_detect, deepest - d);
    }
  }
  const double fth = opt.detect_threshold;
  if (!std::isfinite(fth)) return;
  if (normal) {
    // The creep: the reference's advance into the obstacle over the ticks at which the gate is
    // closed (the law's own motion with no force to yield to; the controller's swing past a
    // stopped reference is the point's, not the law's, and is left to the displacements).
    m->creep_after_detect = 0.0;
    for (std::size_t i = i_d + 1; i < n; ++i)
      if (!GateOpen(ticks[i], fth))
        m->creep_after_detect += std::max(0.0, (ticks[i].sd - ticks[i - 1].sd).dot(*normal));
  }
  // The stop: the travel from the release (the gate closed for good) to the end of the run.
  std::size_t last_open = i_d;
  for (std::size_t i = i_d; i < n; ++i)
    if (GateOpen(ticks[i], fth)) last_open = i;
  if (last_open + 1 < n) {
    const Eigen::Vector3d s_release = ticks[last_open + 1].s;
    m->disp_after_release = 0.0;
    for (std::size_t i = last_open + 1; i < n; ++i)
      m->disp_after_release = std::max(m->disp_after_release, (ticks[i].s - s_release).norm());
  }
}

}  // namespace

const Iso15066Region* FindIso15066Region(const std::string& key) {
  for (const Iso15066Region& r : kRegions)
    if (key == r.key) return &r;
  return nullptr;
}

RunMetrics ComputeMetrics(const RunRecord& rec, const MetricsOptions& opt) {
  RunMetrics m{};
  const auto& ticks = rec.ticks;
  const double dt = rec.dt;
  const std::size_t n = ticks.size();
  m.t_contact = m.t_detect = m.detection_delay = kNaN;
  m.impulse = m.contact_duration = 0.0;
  m.disp_3d_from_detect = m.disp_normal_from_detect = m.disp_normal_from_touch = kNaN;
  m.disp_lateral_from_detect = m.rest_displacement = m.retraction_max = m.time_to_rest = kNaN;
  m.penetration_max = 0.0;
  m.tissue_depth_max = m.dome_compression_max = 0.0;
  m.ref_jump_switch = m.ref_jump_after_switch = kNaN;
  m.latch_progress_max = m.latch_time = m.latch_stall_time = m.latch_stalled = kNaN;
  m.yield_after_detect = m.creep_after_detect = m.disp_after_release = kNaN;
  m.ref_jump_latch = m.ref_jump_transition = m.latch_term_jump = kNaN;

  std::size_t i_contact = n, i_detect = n;
  double last_contact_t = -1e300;
  for (std::size_t i = 0; i < n; ++i) {
    const TickSample& k = ticks[i];
    if (k.contact && i_contact == n) i_contact = i;
    if (k.detected && i_detect == n) i_detect = i;
    Track(m.measured, k.f_meas);
    Track(m.true_sensors, k.f_true);
    Track(m.true_robot, k.f_obstacle);
    m.impulse += k.f_obstacle.norm() * dt;
    m.penetration_max = std::max(m.penetration_max, k.penetration);
    m.tissue_depth_max = std::max(m.tissue_depth_max, k.tissue_depth);
    m.dome_compression_max = std::max(m.dome_compression_max, k.dome_compression);
    if (k.contact) {
      m.contact_duration += dt;
      if (k.t - last_contact_t > opt.episode_gap + 0.5 * dt) ++m.contact_episodes;
      last_contact_t = k.t;
    }
  }
  m.recontacts = std::max(0, m.contact_episodes - 1);
  if (i_contact < n) m.t_contact = ticks[i_contact].t;

  // Tracking before contact (or over the whole run without one).
  {
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i < std::min(i_contact, n); ++i, ++count) sum += (ticks[i].s - ticks[i].sn).squaredNorm();
    m.tracking_rms_before_contact = count ? std::sqrt(sum / static_cast<double>(count)) : kNaN;
  }

  // The contact normal into the obstacle: the first non-zero one from the first touch on (the first
  // touch may report its normal a tick late); the record's normal points into the robot.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (std::size_t i = i_contact; i < n && normal.squaredNorm() == 0.0; ++i) normal = -ticks[i].contact_normal;
  const bool has_normal = normal.squaredNorm() > 0.0;
  if (has_normal) normal.normalize();

  if (i_contact < n && has_normal) {
    const Eigen::Vector3d s0 = ticks[i_contact].s;
    m.disp_normal_from_touch = 0.0;
    for (std::size_t i = i_contact; i < n; ++i) TrackExtreme(m.disp_normal_from_touch, (ticks[i].s - s0).dot(normal));
  }

  if (i_detect < n) {
    m.t_detect = ticks[i_detect].t;
    if (i_contact < n) m.detection_delay = m.t_detect - m.t_contact;
    const Eigen::Vector3d s0 = ticks[i_detect].s;
    m.disp_3d_from_detect = 0.0;
    if (has_normal) m.disp_normal_from_detect = m.disp_lateral_from_detect = m.retraction_max = 0.0;
    for (std::size_t i = i_detect; i < n; ++i) {
      const Eigen::Vector3d d = ticks[i].s - s0;
      m.disp_3d_from_detect = std::max(m.disp_3d_from_detect, d.norm());
      if (!has_normal) continue;
      const double along = d.dot(normal);
      TrackExtreme(m.disp_normal_from_detect, along);
      m.disp_lateral_from_detect = std::max(m.disp_lateral_from_detect, (d - along * normal).norm());
      m.retraction_max = std::max(m.retraction_max, -along);
    }
    m.rest_displacement = (ticks[n - 1].s - s0).norm();
    // Time to rest: the last tick moving faster than rest_speed, after detection.
    std::size_t last_moving = i_detect;
    for (std::size_t i = i_detect + 1; i < n; ++i)
      if ((ticks[i].s - ticks[i - 1].s).norm() / dt >= opt.rest_speed) last_moving = i;
    m.time_to_rest = last_moving + 1 < n ? ticks[last_moving].t - m.t_detect : kNaN;

    // Jumps of the reference velocity: at the switch (the stencils i_detect .. i_detect + 2, each
    // using sd(i-2), sd(i-1), sd(i)), and after it.
    for (std::size_t i = std::max<std::size_t>(i_detect, 2); i < n; ++i) {
      const Eigen::Vector3d v1 = (ticks[i - 1].sd - ticks[i - 2].sd) / dt;
      const Eigen::Vector3d v2 = (ticks[i].sd - ticks[i - 1].sd) / dt;
      const double jump = (v2 - v1).norm();
      double& into = i <= i_detect + 2 ? m.ref_jump_switch : m.ref_jump_after_switch;
      into = std::isnan(into) ? jump : std::max(into, jump);
    }
    BehaviourAfterDetection(rec, opt, i_detect, has_normal ? &normal : nullptr, &m);
  }

  m.impact_velocity = ImpactVelocity(rec, i_contact);

  // ISO/TS 15066: each contact tick is in the transient phase (first transient_duration of its
  // episode, not clamped) or in the quasi-static phase.
  Iso15066Result& iso = m.iso15066;
  const Iso15066Region* region = FindIso15066Region(opt.iso_region);
  if (region) {
    iso.region = region->key;
    iso.quasi_static.force_limit = region->quasi_static_force;
    iso.quasi_static.pressure_limit = region->quasi_static_pressure;
    iso.transient.force_limit = region->transient_factor * region->quasi_static_force;
    iso.transient.pressure_limit = region->transient_factor * region->quasi_static_pressure;
  } else {
    iso.region = "none";
    iso.transient.force_limit = iso.transient.pressure_limit = kNaN;
    iso.quasi_static.force_limit = iso.quasi_static.pressure_limit = kNaN;
  }
  iso.transient.force = iso.transient.pressure = kNaN;
  iso.quasi_static.force = iso.quasi_static.pressure = kNaN;
  if (region) {
    const double radius = opt.contact_radius;
    double episode_start = -1e300;
    last_contact_t = -1e300;
    // Per phase: the largest dome force so far; the pressure is taken where it is largest.
    double dome_force[2] = {-1.0, -1.0};
    for (std::size_t i = 0; i < n; ++i) {
      const TickSample& k = ticks[i];
      if (!k.contact) continue;
      if (k.t - last_contact_t > opt.episode_gap + 0.5 * dt) episode_start = k.t;
      last_contact_t = k.t;
      const bool transient = !opt.iso_clamped && k.t - episode_start < opt.iso_transient_duration - 0.5 * dt;
      Iso15066Phase& phase = transient ? iso.transient : iso.quasi_static;
      phase.force = std::isnan(phase.force) ? k.f_obstacle.norm() : std::max(phase.force, k.f_obstacle.norm());
      // Hertz's peak pressure grows with the force (p0 ~ F^(1/3) on one contact), so a phase's peak
      // pressure is at its peak dome force: evaluated there, from the indentation there. (Taken
      // over every tick instead, the millinewton forces at a barely touching dome, delta ~ 1e-7 m,
      // where the simulator's contact force is not elastic, would give the largest "pressure".)
      const double f = k.f_true.norm();
      double& peak = dome_force[transient ? 0 : 1];
      if (f <= peak) continue;
      peak = f;
      // Hertz: a^2 = R delta, capped at the hemisphere (a <= R); no indentation, no pressure.
      const double a2 = std::min(radius * std::max(k.penetration, 0.0), radius * radius);
      phase.pressure = a2 > 0.0 ? 3.0 * f / (2.0 * kPi * a2) : 0.0;
    }
    const bool any_transient = !std::isnan(iso.transient.force);
    const bool any_quasi_static = !std::isnan(iso.quasi_static.force);
    iso.contact = any_quasi_static ? "quasi_static" : any_transient ? "transient" : "none";
    for (const Iso15066Phase* p : {&iso.transient, &iso.quasi_static})
      if (!std::isnan(p->force))
        iso.pass = iso.pass.value_or(true) && p->force <= p->force_limit && p->pressure <= p->pressure_limit;
  }
  return m;
}

}  // namespace refshape::run_folder
