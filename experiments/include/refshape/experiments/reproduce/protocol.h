// The reproduction protocol (scenarios/paper/protocol.yaml, docs/protocol.md): everything
// `refshape reproduce` runs and every rule it judges by, declared in one file before anything runs.
//
//   stages       the sweeps (one sweep file each, beside the protocol) and how each is replicated
//                over seeds of the sensor noise and run over the declared unknowns (the band)
//   calibration  the one fit: parameters swept on a grid (its own sweep file) against the primary
//                readings of the claims whose role is `calibration`; the best point's values are
//                then `set` in the stages it applies to (their runs are predictions)
//   unknowns     parameters the paper does not give, each a range [low, high] around the nominal;
//                a band run sets one unknown at one end (one at a time), everything else nominal.
//                Or categorical: `values: [a, b, ...]` (names or numbers, each once) with
//                `nominal:` naming the scenario's value among them, and no low/high; the band runs
//                one case per listed value other than the nominal, named NAME.VALUE
//                (e.g. {name: engine, key: physics.engine, nominal: bullet, values: [bullet, mujoco]}
//                runs the case engine.mujoco)
//   claims       the paper's claims: its words, the quantity, the readings (one primary, argued from
//                the paper's words; the others reported beside it), the role, the paper's number and
//                a two-sided relative tolerance, or a trend test, or (role behaviour: what the law
//                does after a detection, Sec. III) a bound on every reading that every run must meet
//
// What reproduce writes from it (the folder's layout, reproduce.h):
//   OUT/stages/NAME.yaml, OUT/stages/NAME.band.yaml   the sweep files generated for each stage
//   OUT/NAME/          the nominal sweep (replicates: summary.csv, summary_stats.csv)
//   OUT/NAME.band/     the band sweep: cases "UNKNOWN.low" and "UNKNOWN.high" (a categorical
//                      unknown: "UNKNOWN.VALUE" per value but the nominal), one replicate
//                      (the stage's first seed), over the stage's band axes
//   OUT/calibration/   the calibration grid; OUT/calibration.json its result
//   OUT/claims.json    every claim x reading, evaluated (claims.h); report.md is generated from it
#pragma once

#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "refshape/io/config_archive.h"
#include "refshape/io/override.h"
#include "refshape/io/range.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::experiments {

// How much of the protocol runs: `refshape reproduce` (default: within 60 s on 2 cores) or
// `refshape reproduce --full` (every band point, every unknown, the full replicates).
enum class ProtocolScope { kDefault, kFull };

enum class ClaimRole { kCalibration, kPrediction, kTrend, kBehaviour };
const char* ClaimRoleName(ClaimRole r);  // "calibration" | "prediction" | "trend" | "behaviour"

// A key path and a value, e.g. {"trajectory.contact_velocity", 0.3}.
using KeyValue = std::pair<std::string, double>;

struct ProtocolStage {
  std::string name;              // "fig4_k": letters, digits, '_'; the folder name; unique
  std::filesystem::path sweep;   // the sweep file (absolute once loaded; relative to the protocol)
  int replicates = 1;            // nominal runs per point in the default scope (seeds S .. S+R-1)
  int full_replicates = 1;       // ... and with --full (>= replicates)
  bool calibrated = false;       // takes the calibration's values in its `set`
  // The band's points in the default scope: for each listed axis key, the values (of the sweep's
  // own values) the band runs; an axis not listed runs all its values. With --full: all values.
  // A stage without `band` runs no band (band_low/high of its claims are null).
  bool band = false;
  std::vector<std::pair<std::string, std::vector<double>>> band_axes;
  int line = 0;
};

struct ProtocolUnknown {
  std::string name;           // "sensor_delay": letters, digits, '_'; unique; case names NAME.low/high
  std::string key;            // the scenario key path it sets (e.g. "sensor.delay")
  double nominal = 0, low = 0, high = 0;  // low <= nominal <= high, in the key's SI unit
  // A categorical unknown (`values:`, e.g. an engine or a controller kind): the values as written,
  // the nominal among them; its band runs one case per other value, named NAME.VALUE. Empty for a
  // numeric unknown (low/high, cases NAME.low and NAME.high).
  std::vector<std::string> values;
  std::string nominal_text;
  std::vector<io::Override> with;         // set with it in its band runs (e.g. hand.fingers=compliant)
  std::vector<std::string> stages;        // the stages whose band it is in
  bool in_default = true;     // in the default scope's band (every unknown is in --full)
  std::string source;         // why this range (docs/models.md, a datasheet, an estimate)
  int line = 0;
};

struct ProtocolCalibration {
  std::filesystem::path sweep;        // the grid (a sweep file whose axes are the parameters)
  std::vector<std::string> targets;   // ids of the claims with role calibration
  // "sum_sq_log_error": sum over the targets of ln(ours / paper)^2, ours the primary reading at
  // the grid point (its first seed); the grid point with the least objective is chosen (the first
  // in index order on a tie).
  std::string objective = "sum_sq_log_error";
  // The behaviour claims (role behaviour) that make a grid point admissible: a point is a candidate
  // only if, in its run, every reading of every listed claim meets its bound (BoundTest; the claims'
  // `where` is not applied: the grid is the calibration's own). Empty: every point is a candidate.
  std::vector<std::string> admissible;
  std::vector<std::string> applies_to;  // the stages that take the chosen values
  int line = 0;
};

struct Reading {
  std::string metric;    // a metric name (run_folder/schema.h: a summary.csv column)
  bool primary = false;  // exactly one per claim
  std::string argument;  // why this reading: for the primary, from the paper's words
  // Compare |metric| (`magnitude: true`): a signed reading (e.g. disp_normal_from_detect, negative
  // for a yield) against the paper's unsigned number, or in a trend test.
  bool magnitude = false;
  // Role behaviour only, and there required (at least one of the two): every ok run at the claim's
  // point(s) must have a value with at_least <= value <= at_most, in the metric's SI unit (BoundTest).
  std::optional<double> at_most, at_least;
};

// The bound of a behaviour reading: Holds(v) iff v is a number (not NaN: a quantity that does not
// exist in the run, e.g. a latch that never completes, does not meet a bound) within [at_least,
// at_most] (an absent end is no limit).
struct BoundTest {
  std::optional<double> at_most, at_least;
  bool Holds(double v) const {
    return !std::isnan(v) && (!at_most || v <= *at_most) && (!at_least || v >= *at_least);
  }
};
inline BoundTest BoundOf(const Reading& r) { return {r.at_most, r.at_least}; }

// A trend: the mean of `metric` over the plateau points minus its mean over the low-end points
// (all replicates of those axis values, the claim's `where` fixing the other axes) has the sign
// `direction` with its 95 % interval (Welch) excluding zero, and |difference| >= min_effect x the
// low end's mean in magnitude (relative). Ties of saturated points cannot flip it (no ranks).
struct TrendTest {
  std::string axis;              // the swept key path (e.g. "strategy.shaper.ko")
  std::vector<double> low_end;   // axis values forming the low end
  std::vector<double> plateau;   // axis values forming the plateau (the high end)
  int direction = +1;            // +1: larger on the plateau; -1: smaller on the plateau
  double min_effect = 0.0;       // relative, >= 0
};

// The paper's compromise claim: `point` is within max_distance of the Pareto front of the stage's
// grid in the (force, displacement) plane, each normalised by its range over the grid.
struct ParetoTest {
  std::vector<KeyValue> point;   // e.g. {strategy.shaper.k: 50, strategy.shaper.ko: 50}
  std::string force_metric, displacement_metric;
  double max_distance = 0.1;
};

struct ProtocolClaim {
  std::string id;          // "fig6.force.v0.3": letters, digits, '_', '.', '-'; unique
  std::string figure;      // "Fig. 6"
  std::string claim;       // the paper's words
  std::string quantity;    // what is compared, in words
  ClaimRole role = ClaimRole::kPrediction;
  std::string stage;       // the stage whose runs it reads
  std::vector<KeyValue> where;  // fixes axes of the stage (a value claim: every axis)
  std::optional<double> paper;      // the paper's number [SI]; calibration/prediction only
  std::optional<double> tolerance;  // two-sided relative: |ours - paper| <= tolerance * |paper|
  std::optional<TrendTest> trend;   // role trend: one of trend / pareto (role behaviour: neither;
                                    // its readings carry the bounds)
  std::optional<ParetoTest> pareto;
  std::vector<Reading> readings;    // at least one; exactly one primary
  int line = 0;
};

// A value for a scenario key: a whole number in digits ("900000", not "9e+05", which a key taking
// whole numbers refuses), otherwise the shortest round-trip text.
std::string ScenarioValueText(double v);

// One band case of an unknown: its name and the value it sets the unknown's key to.
struct UnknownCase {
  std::string name;   // NAME.low / NAME.high, or NAME.VALUE
  std::string value;  // as the sweep file sets it
};
// A numeric unknown's two ends (low, high); a categorical one's values other than the nominal, in
// the order listed.
std::vector<UnknownCase> BandCases(const ProtocolUnknown& u);

struct Protocol {
  std::filesystem::path file;  // as given
  std::vector<ProtocolStage> stages;         // in run order
  std::optional<ProtocolCalibration> calibration;
  std::vector<ProtocolUnknown> unknowns;
  std::vector<ProtocolClaim> claims;         // in report order
  const ProtocolStage* FindStage(const std::string& name) const;
  const ProtocolClaim* FindClaim(const std::string& id) const;
};

// The behaviour claims (role behaviour) of `stage` whose `where` agrees with `point` (to 1e-9
// relative; a key of `where` that `point` does not give is no constraint): the behaviour Section III
// says a run there must show. For a search (the calibration) that keeps only points where it does.
std::vector<const ProtocolClaim*> BehaviourClaimsAt(const Protocol& p, const std::string& stage,
                                                    const std::vector<KeyValue>& point);
// "" if one run's metrics (`metric(name)`: its value, NaN for null or absent; |value| for a
// magnitude reading) meet the bound of the primary reading of every claim of `claims`; otherwise
// "<claim id>: <metric> = <value> (allowed: <bound>)" for the first that does not.
std::string BehaviourFailure(const std::vector<const ProtocolClaim*>& claims,
                             const std::function<double(const std::string&)>& metric);

// ---- The protocol file as written: each key once, with its default, range or names and meaning,
// read by io's archive (io/config_archive.h: a wrong type, a value out of range, an unknown key or a
// missing required key is one InputError naming the file, line, key, value and what is allowed).
// LoadProtocol reads it, then checks what spans fields and files (CheckProtocolFile).

inline constexpr std::pair<ClaimRole, std::string_view> kClaimRoleNames[] = {
    {ClaimRole::kCalibration, "calibration"},
    {ClaimRole::kPrediction, "prediction"},
    {ClaimRole::kTrend, "trend"},
    {ClaimRole::kBehaviour, "behaviour"}};
enum class CalibrationObjective { kSumSqLogError };
inline constexpr std::pair<CalibrationObjective, std::string_view> kObjectiveNames[] = {
    {CalibrationObjective::kSumSqLogError, "sum_sq_log_error"}};

struct ProtocolStageFile {
  std::string name;                // ProtocolStage::name
  std::string sweep;               // relative to the protocol
  int replicates = 1;
  int full_replicates = 1;         // absent: = replicates
  bool calibrated = false;
  io::OrderedMap<std::vector<double>> band;  // given (even {}): the stage has a band
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("name", &name);
    a->Visit("sweep", &sweep);
    a->Visit("replicates", &replicates, io::Range::Whole(1, kMaxReplicates));
    a->Visit("full_replicates", &full_replicates, io::Range::Whole(1, kMaxReplicates));
    a->Visit("calibrated", &calibrated);
    a->Visit("band", &band, io::Range::Any(), "axis key paths with the values the default band runs, or {} (every point)");
  }
};

struct ProtocolCalibrationFile {
  std::string sweep;
  std::vector<std::string> targets, admissible, applies_to;
  CalibrationObjective objective = CalibrationObjective::kSumSqLogError;
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("sweep", &sweep);
    a->RequireGiven("targets", "the ids of the claims with role calibration");
    a->Visit("targets", &targets, io::ListRule{1, "the ids of the claims with role calibration"});
    a->Visit("objective", &objective, kObjectiveNames);
    a->Visit("admissible", &admissible, io::ListRule{0, "the ids of claims with role behaviour"});
    a->RequireGiven("applies_to", "the names of the calibrated stages");
    a->Visit("applies_to", &applies_to, io::ListRule{1, "the names of the calibrated stages"});
  }
};

// A numeric unknown gives nominal, low and high; a categorical one values and nominal (one of them).
struct ProtocolUnknownFile {
  std::string name, key;
  std::string nominal;  // as written: a number (numeric) or one of `values`
  double low = 0, high = 0;
  std::vector<std::string> values;
  io::OrderedMap<std::string> with;
  std::vector<std::string> stages;
  bool in_default = true;
  std::string source;
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("name", &name);
    a->Visit("key", &key);
    a->Visit("nominal", &nominal);
    a->Visit("low", &low, io::Range::Any());
    a->Visit("high", &high, io::Range::Any());
    a->Visit("values", &values, io::ListRule{0, "a list of at least two values (letters, digits, '_', '-', '.'), the nominal among them"});
    a->Visit("with", &with, "key paths with values, e.g. {hand.fingers: compliant}");
    a->RequireGiven("stages", "a non-empty list of the protocol's stage names");
    a->Visit("stages", &stages, io::ListRule{1, "a non-empty list of the protocol's stage names"});
    a->Visit("in_default", &in_default);
    a->RequireGiven("source", "why this range (docs/models.md, a datasheet, an estimate)");
    a->Visit("source", &source);
  }
};

struct ProtocolReadingFile {
  std::string metric, argument;
  bool primary = false, magnitude = false;
  double at_most = 0, at_least = 0;  // given or not (lines)
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("metric", &metric);
    a->Visit("primary", &primary);
    a->Visit("argument", &argument);
    a->Visit("magnitude", &magnitude);
    a->Visit("at_most", &at_most, io::Range::Any());
    a->Visit("at_least", &at_least, io::Range::Any());
  }
};

struct ProtocolTrendFile {
  std::string axis;
  std::vector<double> low_end, plateau;
  int direction = 0;  // 0: not given
  double min_effect = 0.0;
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("axis", &axis);
    a->Visit("low_end", &low_end, io::Range::Any());
    a->Visit("plateau", &plateau, io::Range::Any());
    a->Visit("direction", &direction, io::Range::Whole(-1, 1));
    a->Visit("min_effect", &min_effect, io::Range::NonNegative());
  }
};

struct ProtocolParetoFile {
  io::OrderedMap<double> point;
  std::string force_metric, displacement_metric;
  double max_distance = 0.1;
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("point", &point, io::Range::Any(), "axis key paths with values, e.g. {trajectory.contact_velocity: 0.1}");
    a->Visit("force_metric", &force_metric);
    a->Visit("displacement_metric", &displacement_metric);
    a->Visit("max_distance", &max_distance, io::Range::Positive());
  }
};

struct ProtocolClaimFile {
  std::string id, figure, claim, quantity;
  ClaimRole role = ClaimRole::kPrediction;
  std::string stage;
  io::OrderedMap<double> where;
  double paper = 0, tolerance = 0;  // given or not (lines)
  std::optional<ProtocolTrendFile> trend;
  std::optional<ProtocolParetoFile> pareto;
  std::vector<ProtocolReadingFile> readings;
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("id", &id);
    a->Visit("figure", &figure);
    a->Visit("claim", &claim);
    a->Visit("quantity", &quantity);
    a->RequireGiven("role", "one of calibration, prediction, trend, behaviour");
    a->Visit("role", &role, kClaimRoleNames);
    a->Visit("stage", &stage);
    a->Visit("where", &where, io::Range::Any(), "axis key paths with values, e.g. {trajectory.contact_velocity: 0.1}");
    a->Visit("paper", &paper, io::Range::Any());
    a->Visit("tolerance", &tolerance, io::Range::Positive());
    a->Visit("trend", &trend);
    a->Visit("pareto", &pareto);
    a->RequireGiven("readings", "a list of {metric, primary, argument, magnitude}, exactly one primary");
    a->Visit("readings", &readings, io::ListRule{1, "a list of {metric, primary, argument, magnitude}, exactly one primary"});
  }
};

struct ProtocolFile {
  std::vector<ProtocolStageFile> stages;
  std::optional<ProtocolCalibrationFile> calibration;
  std::vector<ProtocolUnknownFile> unknowns;
  std::vector<ProtocolClaimFile> claims;
  template <class Archive>
  void Serialize(Archive* a) {
    a->RequireGiven("stages", "a list of {name, sweep, ...}");
    a->Visit("stages", &stages, io::ListRule{1, "a list of {name, sweep, ...}"});
    a->Visit("calibration", &calibration);
    a->Visit("unknowns", &unknowns, io::ListRule{0, "a list of {name, key, nominal, low, high, stages, source}"});
    a->RequireGiven("claims", "a list of {id, figure, claim, quantity, role, stage, ...}");
    a->Visit("claims", &claims, io::ListRule{1, "a list of {id, figure, claim, quantity, role, stage, ...}"});
  }
};

// The checks of a protocol that span fields and files (names once, references to stages, claims and
// axes, the sweeps' own axes and values, roles and their tests, bounds, the calibration's scope),
// and its Protocol; `file` names it in messages. Throws io::InputError.
Protocol CheckProtocolFile(const ProtocolFile& f, const std::filesystem::path& file);

// Reads and checks a protocol file strictly (io::YamlMap): unknown keys, a missing sweep file, a
// claim naming an unknown stage or an axis its stage does not sweep, a `where`/band value that is
// not one of the stage's axis values, no or two primary readings, a metric that run_folder/schema.h
// does not know, a value claim without paper/tolerance or a trend with them, a behaviour claim
// with them or with a reading without a bound (or a bound on a reading of another role), low >
// nominal > high: each an io::InputError naming the file, line, key, value and what is allowed.
Protocol LoadProtocol(const std::filesystem::path& file);

}  // namespace refshape::experiments
