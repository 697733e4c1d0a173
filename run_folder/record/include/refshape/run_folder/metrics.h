// Per-run metrics (SI units), computed from a RunRecord after the run. The names, units, labels and
// one-line meanings of what metrics.json holds are the one table of schema.h (MetricSchema());
// docs/law.md "Metrics" says why each exists. Here, the definitions:
//
//   t_contact, t_detect       first tick with any robot-obstacle contact; first detected tick [s]
//   detection_delay           t_detect - t_contact [s]
//   Forces (BY the environment ON the robot), each as a norm, per world axis and "any axis" [N]:
//     peak_force_measured     max |F_meas|: what the sensors report (sum of the sensor models' outputs)
//     peak_force_true_sensors max |F_true| on the sensor links (the simulator's contact force)
//     peak_force_true_robot   max |F_obstacle|: the obstacle's force on the whole robot (any link)
//     ..._axis                max over t of |F_i| per axis; ..._any_axis the largest of the three
//                             (the paper's "in any direction")
//   impulse                   integral of |F_obstacle| dt [N s]
//   contact_duration          total time in contact [s]
//   contact_episodes          number of contact episodes; a new one needs >= 20 ms without contact
//   recontacts                contact_episodes - 1 (>= 0)
//   Displacements of the actual controlled point s [m]; n = the unit contact normal at first touch,
//   pointing INTO the obstacle (TickSample::contact_normal points into the robot: n = -that):
//     disp_3d_from_detect     max over t >= t_detect of |s(t) - s(t_detect)| (unsigned)
//     disp_normal_from_detect extreme over t >= t_detect of d(t) . n, d = s(t) - s(t_detect): the
//                             signed value of largest magnitude (+ pushed into the obstacle, - backed off)
//     disp_normal_from_touch  the same from t_contact, d = s(t) - s(t_contact)
//     disp_lateral_from_detect max over t >= t_detect of |d - (d . n) n| (unsigned)
//     rest_displacement       |s(end) - s(t_detect)|
//     penetration_max         deepest robot-obstacle penetration
//     tissue_depth_max        deepest indentation of the forearm's tissue (0 for any other obstacle)
//     dome_compression_max    largest compression of the robot's compliant layer (the sensor dome)
//     retraction_max          max over t >= t_detect of -(d . n) (>= 0): how far it backed off
//   time_to_rest              from t_detect until |s'| < 1 mm/s for the rest of the run [s]
//   tracking_rms_before_contact  RMS of |s - sn| before t_contact (whole run without contact) [m]
//   Reference velocity jumps, J(i) = |sd'(i) - sd'(i-1)|, sd'(i) = (sd(i) - sd(i-1)) / dt [m/s]:
//     ref_jump_switch         max J(i) for i = i_detect .. i_detect + 2 (the three stencils that see
//                             the switch): Corollary 1's C1 property, O(dt) for the shaper (it
//                             vanishes as dt -> 0), the full velocity step for a reaction switched in
//                             at once (admittance, stop)
//     ref_jump_after_switch   max J(i) for i > i_detect + 2: jumps caused by force steps later on
//   impact_velocity           relative speed of approach at first touch, along the contact normal:
//                             -(s'(i_c) - v_obstacle(i_c)) . n, s' = (s(i_c) - s(i_c - 1)) / dt, n the
//                             first contact normal (into the robot); > 0 approaching [m/s]
//   The behaviour after detection (docs/law.md "The behaviour after detection"); i_d the detection
//   tick, the gate open at tick i when |F_meas,j(i)| >= fth on some axis j (eq. 2, the threshold every
//   strategy detects with, MetricsOptions::detect_threshold), u(i) = max_j z_j(i) / delta the latch's
//   progress (the shaper's state, TickSample::shaper_z; NaN for another strategy):
//     latch_progress_max      min(1, max over t >= t_detect of u): 1 once the latch is complete
//     latch_time              from t_detect to the first tick with u >= 1 (the switch If = 1 on the
//                             latch's leading axis) [s]; NaN if it never completes
//     latch_stall_time        dt x the ticks i_d < i < i_complete with u(i) = u(i-1): the latch
//                             stopped before completing (the gate closed on its leading axis) [s]
//     latch_stalled           1 if latch_stall_time > 0, else 0
//     yield_after_detect      max over t >= t_detect of dmax(t) - d(t), d = (s(t) - s(t_detect)) . n,
//                             dmax(t) its largest value so far: how far the point moved back, along
//                             the force, from the deepest point it had reached [m]
//     creep_after_detect      the sum over the ticks i > i_d at which the gate is closed of
//                             max(0, (sd(i) - sd(i-1)) . n): the reference's advance into the
//                             obstacle while the law has no force to yield to (Df = 0): the nominal's
//                             pull of a stalled latch, (1 - If) sn'; 0 once If = 1 [m]
//     disp_after_release      max over t >= t_release of |s(t) - s(t_release)|, t_release the tick
//                             after the last one (>= i_d) with the gate open [m]; NaN when the gate
//                             is still open at the end of the run (the force never drops below fth)
//     ref_jump_latch          max J(i) for i_d + 3 <= i <= i_complete + 2 (i_complete: the run's end
//                             when the latch never completes): the reference's velocity jumps while
//                             the switch is under way, its completion included, apart from the
//                             switch's own stencils (ref_jump_switch) [m/s]
//     ref_jump_transition     max J(i) for i_d <= i <= i_complete + 2: the whole transition from sn
//                             to sd (Corollary 1), the switch's stencils and its completion included
//                             [m/s] (>= ref_jump_switch and ref_jump_latch)
//     latch_term_jump         the same maximum as ref_jump_latch of |L(i) - L(i-1)|, L(i) = (If(i) - If(i-1)) (x(i-1) -
//                             sn(i-1)) / dt the latch term If'(z) z' (x - sn) of sd' (per axis; sd'
//                             = sn' + L + If (x - sn)' exactly in these differences): how much of
//                             ref_jump_latch the latch term makes [m/s]
//   iso15066                  ISO/TS 15066 (Iso15066Result below)
// Quantities that do not exist in a run (no contact, no detection) are NaN and written as null.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>

#include "refshape/run_folder/record.h"

namespace refshape::run_folder {

// One body region's biomechanical limits, ISO/TS 15066:2016 Annex A (Table A.2): the quasi-static
// force of the region and the lowest quasi-static pressure of its specific areas; transient limits
// are `transient_factor` times those (2 for every region listed here, for force and pressure).
struct Iso15066Region {
  const char* key;              // "lower_arm", ...
  const char* name;             // "lower arms and wrist joints", ...
  double quasi_static_force;    // [N]
  double quasi_static_pressure; // [Pa] (1 N/cm^2 = 1e4 Pa)
  double transient_factor;      // transient limit / quasi-static limit (force and pressure)
};
// The region of `key` ("lower_arm", "hand", "upper_arm", "chest"), or nullptr for an unknown key.
const Iso15066Region* FindIso15066Region(const std::string& key);

// One phase of the contact: its peak force and pressure against the region's limits.
struct Iso15066Phase {
  double force = 0.0;           // max |F_obstacle| over the phase [N] (NaN: no tick in the phase)
  double force_limit = 0.0;     // [N]
  double pressure = 0.0;        // Hertz peak pressure at the phase's peak dome force [Pa] (NaN: none)
  double pressure_limit = 0.0;  // [Pa]
  double ForceMargin() const { return 1.0 - force / force_limit; }        // NaN without the phase
  double PressureMargin() const { return 1.0 - pressure / pressure_limit; }
};

// ISO/TS 15066 transient and quasi-static contact. A contact is transient while the body part is
// free to recoil (not clamped) and for the first `transient_duration` of each contact episode;
// whatever lasts longer, and all of a clamped contact, is quasi-static and held to the quasi-static
// (half) limits. Pressure: the sensor dome (radius R) pressed into the skin by delta (the
// penetration) touches over a disc of radius a = sqrt(R delta) (Hertz, sphere on an elastic
// half-space; the geometric intersection sqrt(2 R delta - delta^2) would give twice the area,
// because it ignores that the skin sinks around the dome), capped at the hemisphere (a <= R); the
// pressure compared is Hertz's maximum, 3 F / (2 pi a^2) (the standard's limits are pressure peaks),
// with F the true force on the sensor links, at the tick of the phase's largest F (Hertz's peak
// pressure grows with the force, as F^(1/3)).
struct Iso15066Result {
  std::string region = "none";    // the region key, or "none" (not a human body region)
  std::string contact = "none";   // "transient", "quasi_static" or "none" (no contact, no region)
  Iso15066Phase transient, quasi_static;
  // Every force and pressure checked is within its limit; empty (n/a, null in metrics.json) when
  // nothing was checked: no body region (the wooden surface) or no contact with it.
  std::optional<bool> pass;
};

struct RunMetrics {
  double t_contact, t_detect, detection_delay;
  // Peak forces [N]: the norm, per world axis, and the largest axis.
  struct PeakForce {
    double norm = 0.0;
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    double AnyAxis() const { return axis.maxCoeff(); }
  };
  PeakForce measured, true_sensors, true_robot;
  double impulse, contact_duration;
  int contact_episodes = 0, recontacts = 0;
  double disp_3d_from_detect, disp_normal_from_detect, disp_normal_from_touch, disp_lateral_from_detect;
  double rest_displacement, penetration_max, retraction_max;
  double tissue_depth_max = 0.0, dome_compression_max = 0.0;
  double time_to_rest, tracking_rms_before_contact;
  double ref_jump_switch, ref_jump_after_switch;
  double impact_velocity;
  // The behaviour after detection (NaN where it does not exist: no detection, no contact normal, no
  // latch state, no threshold).
  double latch_progress_max, latch_time, latch_stall_time, latch_stalled;
  double yield_after_detect, creep_after_detect, disp_after_release;
  double ref_jump_latch, ref_jump_transition, latch_term_jump;
  Iso15066Result iso15066;
};

struct MetricsOptions {
  std::string iso_region = "none";   // "lower_arm" for the forearm proxy
  bool iso_clamped = false;          // the body part cannot recoil (pinned against something)
  double iso_transient_duration = 0.5;  // [s] of an episode counted as transient contact
  double contact_radius = 0.010;     // the sensor dome's radius R [m] (robot profile)
  double rest_speed = 1e-3;          // [m/s]
  double episode_gap = 0.020;        // [s]
  // The contact gate's threshold fth [N] (the strategy's; the same for every strategy); NaN: unknown
  // (creep_after_detect and disp_after_release are then NaN).
  double detect_threshold = std::numeric_limits<double>::quiet_NaN();
  double latch_delta = 1.0;          // the shaper's switching width delta [-], > 0
};

RunMetrics ComputeMetrics(const RunRecord& record, const MetricsOptions& options);

}  // namespace refshape::run_folder
