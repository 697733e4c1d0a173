// The fields of metrics.json, in file order: the one list of their names, units, labels, meanings
// and where each value lives (a member of RunMetrics or RunInfo). Every user of the list visits it:
//   MetricSchema() (schema.h)   the table of names, units, labels and meanings (summary.csv's
//                               columns, `compare`, `plot`, reproduce, run_folder/README.md's table)
//   MetricsJson()  (writer.h)   metrics.json itself
//   ReadMetricsJson() (reader.h) metrics.json back into RunMetrics and RunInfo
// Adding a metric is one line here (and its computation in metrics.cc).
//
// A visitor has these members (each `meaning` one sentence; `unit` SI, "1" for a count, ratio or
// 0/1 flag, "" for text):
//   Text(name, label, meaning, std::string RunInfo::*)                  a text of the run
//   Seed(name, label, meaning, std::uint64_t RunInfo::*)                the run's seed
//   Number(name, unit, label, meaning, double RunMetrics::*)            a number (null: NaN)
//   Count(name, unit, label, meaning, int RunMetrics::*)                a whole number
//   Force(key, what, where, RunMetrics::PeakForce RunMetrics::*)        a peak force: peak_force_<key>,
//                                   its _axis (x, y, z) and _any_axis; `what` names it, `where` says where it acts
//   Iso15066(&RunMetrics::iso15066, region, contact, phases, pass)      the ISO/TS 15066 object
//   Timing(name, unit, label, meaning, double RunInfo::*, format)       a time of the run (format: printf)
//   RealTimeFactor(name, unit, label, meaning)                          simulated_time / wall_time
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "refshape/run_folder/metrics.h"
#include "refshape/run_folder/writer.h"

namespace refshape::run_folder {

// One ISO/TS 15066 phase as metrics.json names it (iso15066.<key>_force, ...).
struct IsoPhaseField {
  const char* key;     // "transient", "quasi_static"
  const char* phase;   // "transient", "quasi-static": as the labels say it
  Iso15066Phase Iso15066Result::*member;
};

// One described field of the ISO/TS 15066 object that is not a phase (region, contact, pass).
struct IsoTextField {
  const char* name;
  const char* unit;
  const char* label;
  const char* meaning;
};

// The described entries of one field group, as summary.csv flattens them: a peak force
// (peak_force_<key>, _axis_x/_y/_z, _any_axis) and an ISO/TS 15066 phase (iso15066.<key>_force, ...).
struct MetricText {
  std::string name, unit, label, meaning;
};
inline std::vector<MetricText> ForceFieldTexts(const std::string& key, const std::string& what,
                                               const std::string& where) {
  const std::string name = "peak_force_" + key;
  std::vector<MetricText> out{{name, "N", "peak " + what + " |F|", "max over the run of |F|, F the " + what + " " + where}};
  for (const char* axis : {"x", "y", "z"})
    out.push_back({name + "_axis_" + axis, "N", "peak " + what + " |F_" + axis + "|",
                   "max over the run of |F_" + std::string(axis) + "| of the " + what + " " + where});
  out.push_back({name + "_any_axis", "N", "peak " + what + ", any axis",
                 "max over the run and the world axes of |F_i| of the " + what + " " + where +
                     ": the paper's force \"in any direction\" read as the largest single axis"});
  return out;
}
inline std::vector<MetricText> IsoPhaseFieldTexts(const std::string& key, const std::string& phase) {
  const std::string name = "iso15066." + key, label = "ISO/TS 15066 " + phase;
  return {
      {name + "_force", "N", label + " force",
       "max |F| of the true force on the whole robot over the " + phase + " phase of the contact (null without one)"},
      {name + "_force_limit", "N", label + " force limit",
       "the body region's " + phase + " force limit (ISO/TS 15066 Annex A)"},
      {name + "_force_margin", "1", label + " force margin",
       "1 - " + key + "_force / " + key + "_force_limit (negative: over the limit)"},
      {name + "_pressure", "Pa", label + " pressure",
       "the Hertz peak pressure 3 |F| / (2 pi R delta) of the sensor dome (radius R, indentation delta = "
       "penetration, F the true force on the sensor links) at the largest |F| of the " + phase + " phase"},
      {name + "_pressure_limit", "Pa", label + " pressure limit",
       "the body region's " + phase + " pressure limit (ISO/TS 15066 Annex A, the region's lowest)"},
      {name + "_pressure_margin", "1", label + " pressure margin",
       "1 - " + key + "_pressure / " + key + "_pressure_limit (negative: over the limit)"},
  };
}

template <class V>
void VisitMetricFields(V& v) {
  v.Text("status", "status", "ok, or diverged: <reason>", &RunInfo::status);
  v.Text("strategy", "strategy", "the strategy's type", &RunInfo::strategy);
  v.Seed("seed", "seed", "the run's random seed", &RunInfo::seed);
  v.Number("t_contact", "s", "first touch", "first tick with any robot-obstacle contact", &RunMetrics::t_contact);
  v.Number("t_detect", "s", "detection", "first tick at which the strategy detected the contact", &RunMetrics::t_detect);
  v.Number("detection_delay", "s", "detection delay", "t_detect - t_contact", &RunMetrics::detection_delay);
  // Forces are those BY the environment ON the robot; "measured" is what the sensor model reports
  // (the sum over the fingertip sensors), "true" is the simulator's contact force, on the sensor
  // links or on the whole robot (any link).
  v.Force("measured", "measured force", "(the sum over the fingertip sensors of the sensor model's output)",
          &RunMetrics::measured);
  v.Force("true_sensors", "true force on the sensors", "(the contact force on the sensor links)",
          &RunMetrics::true_sensors);
  v.Force("true_robot", "true force on the robot", "(the obstacle's contact force on the whole robot, any link)",
          &RunMetrics::true_robot);
  v.Number("impulse", "N·s", "impulse on the robot",
           "integral over the run of |F| dt, F the true force on the whole robot", &RunMetrics::impulse);
  v.Number("contact_duration", "s", "contact duration", "total time in contact", &RunMetrics::contact_duration);
  v.Count("contact_episodes", "1", "contact episodes", "contact episodes (a new one after >= 20 ms without contact)",
          &RunMetrics::contact_episodes);
  v.Count("recontacts", "1", "re-contacts", "contact_episodes - 1", &RunMetrics::recontacts);
  // The contact normal n points into the obstacle: a displacement along it is positive when the
  // point moves into the obstacle (a push) and negative when it backs off (a yield).
  v.Number("disp_3d_from_detect", "m", "displacement 3-D from detection",
           "max over t >= t_detect of |s(t) - s(t_detect)|, s the actual controlled point (a distance: no sign)",
           &RunMetrics::disp_3d_from_detect);
  v.Number("disp_normal_from_detect", "m", "displacement along the normal from detection",
           "the extreme over t >= t_detect of (s(t) - s(t_detect)) . n, n the unit contact normal at first touch "
           "into the obstacle: the signed value of largest magnitude (+ into the obstacle, - backing off)",
           &RunMetrics::disp_normal_from_detect);
  v.Number("disp_normal_from_touch", "m", "displacement along the normal from first touch",
           "the extreme over t >= t_contact of (s(t) - s(t_contact)) . n, signed as disp_normal_from_detect",
           &RunMetrics::disp_normal_from_touch);
  v.Number("disp_lateral_from_detect", "m", "sideways deviation from detection",
           "max over t >= t_detect of the part of s(t) - s(t_detect) perpendicular to n (a distance: no sign)",
           &RunMetrics::disp_lateral_from_detect);
  v.Number("rest_displacement", "m", "rest displacement from detection", "|s(end) - s(t_detect)|",
           &RunMetrics::rest_displacement);
  v.Number("penetration_max", "m", "max penetration", "deepest robot-obstacle penetration", &RunMetrics::penetration_max);
  v.Number("tissue_depth_max", "m", "max tissue depth",
           "deepest indentation of the forearm's soft tissue (its part of the penetration; 0 for another obstacle)",
           &RunMetrics::tissue_depth_max);
  v.Number("dome_compression_max", "m", "max dome compression",
           "largest compression of the robot's compliant layer, the sensor dome (its part of the penetration, "
           "at most the dome's height)",
           &RunMetrics::dome_compression_max);
  v.Number("retraction_max", "m", "max retraction from detection",
           "max over t >= t_detect of (s(t_detect) - s(t)) . n: how far the point backed off along the normal (>= 0)",
           &RunMetrics::retraction_max);
  v.Number("time_to_rest", "s", "time to rest", "from t_detect until |s'| < 1 mm/s for the rest of the run",
           &RunMetrics::time_to_rest);
  v.Number("tracking_rms_before_contact", "m", "tracking RMS before contact", "RMS of |s - sn| before t_contact",
           &RunMetrics::tracking_rms_before_contact);
  v.Number("ref_jump_switch", "m/s", "reference velocity jump at the switch",
           "max |sd'(i) - sd'(i-1)| (sd' by backward differences) over the three ticks from the detection on: "
           "the C1 property of Corollary 1: it vanishes with dt for the shaper, it is the full step for a reaction "
           "switched in at once",
           &RunMetrics::ref_jump_switch);
  v.Number("ref_jump_after_switch", "m/s", "reference velocity jump after the switch",
           "the same over every later tick: jumps caused by steps of the force after the switch",
           &RunMetrics::ref_jump_after_switch);
  v.Number("impact_velocity", "m/s", "impact velocity",
           "relative approach speed of the controlled point and the obstacle along the contact normal at first "
           "touch: -(s'(i_c) - v_obstacle(i_c)) . n, n the first contact normal (into the robot); > 0 approaching",
           &RunMetrics::impact_velocity);
  v.Number("latch_progress_max", "1", "latch progress",
           "min(1, max over t >= t_detect of max_j z_j / delta), z the shaper's latch variable (eq. 5): 1 once the "
           "latch is complete (If = 1); null for a strategy without a latch",
           &RunMetrics::latch_progress_max);
  v.Number("latch_time", "s", "latch completion time",
           "from t_detect until max_j z_j >= delta (the switch complete on the latch's leading axis); null if it "
           "never completes",
           &RunMetrics::latch_time);
  v.Number("latch_stall_time", "s", "latch stall time",
           "time after t_detect during which the latch was incomplete and stopped (z unchanged: the measured force "
           "below fth on its leading axis), until it completes",
           &RunMetrics::latch_stall_time);
  v.Number("latch_stalled", "1", "latch stalled",
           "1 if the latch stopped before completing (latch_stall_time > 0), else 0: the nominal reference then "
           "keeps weight 1 - If(z) > 0 with no force to latch on",
           &RunMetrics::latch_stalled);
  v.Number("yield_after_detect", "m", "yield along the force after detection",
           "max over t >= t_detect of the distance the point moved back along -n (along the force) from the deepest "
           "point it had reached since t_detect",
           &RunMetrics::yield_after_detect);
  v.Number("creep_after_detect", "m", "creep into the obstacle after detection",
           "the sum over the ticks after t_detect at which the gate is closed (|F_i| < fth on every axis of the "
           "measured force) of the reference sd's advance along n into the obstacle (positive parts only): the "
           "nominal's pull of a stalled latch, 0 once If = 1",
           &RunMetrics::creep_after_detect);
  v.Number("disp_after_release", "m", "travel after the release",
           "max over t >= t_release of |s(t) - s(t_release)|, t_release the first tick after which the measured "
           "force stays below fth on every axis (null: it is at or above fth at the end of the run)",
           &RunMetrics::disp_after_release);
  v.Number("ref_jump_latch", "m/s", "reference velocity jump while latching",
           "max |sd'(i) - sd'(i-1)| over the ticks after the switch's three (ref_jump_switch) up to the three that "
           "see the latch's completion (or the run's end): the C1 property with the latch under way, its completion "
           "included",
           &RunMetrics::ref_jump_latch);
  v.Number("ref_jump_transition", "m/s", "reference velocity jump over the transition",
           "max |sd'(i) - sd'(i-1)| from the detection until three ticks after the latch's completion (or the run's "
           "end): the whole transition from sn to sd of Corollary 1 (the largest of ref_jump_switch and "
           "ref_jump_latch)",
           &RunMetrics::ref_jump_transition);
  v.Number("latch_term_jump", "m/s", "latch-term velocity jump",
           "the maximum of ref_jump_latch for the latch term If'(z) z' (x - sn) of sd' alone, (If(i) - If(i-1)) "
           "(x(i-1) - sn(i-1)) / dt: a jump of z' (a force sample crossing fth) times the gap x - sn that grew while "
           "the latch was stopped",
           &RunMetrics::latch_term_jump);
  v.Iso15066(&RunMetrics::iso15066,
             IsoTextField{"region", "", "ISO/TS 15066 body region",
                          "the body region of the obstacle (none: not a human body region)"},
             IsoTextField{"contact", "", "ISO/TS 15066 contact type",
                          "transient (not clamped, every episode within the transient duration), quasi_static "
                          "(clamped, or an episode longer than that), or none"},
             IsoPhaseField{"transient", "transient", &Iso15066Result::transient},
             IsoPhaseField{"quasi_static", "quasi-static", &Iso15066Result::quasi_static},
             IsoTextField{"pass", "1", "ISO/TS 15066 pass",
                          "1 if every force and pressure checked is within its limit, 0 if one is over; n/a (null) "
                          "when nothing was checked: no body region (wood) or no contact"});
  v.Timing("simulated_time", "s", "simulated time", "simulated time of the run", &RunInfo::simulated_time, "%.17g");
  v.Timing("wall_time", "s", "wall time", "wall-clock time of the run", &RunInfo::wall_time, "%.6g");
  v.RealTimeFactor("real_time_factor", "1", "real-time factor", "simulated_time / wall_time");
}

}  // namespace refshape::run_folder
