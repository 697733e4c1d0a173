// SweepSpec: a sweep file (scenarios/README.md "Sweeps"), read strictly, and its expansion into
// points. A point is the base scenario plus an ordered list of overrides (the sweep's `set`, then
// its case's overrides, then one value per axis, then `seed` for a replicate), each a key path and
// a YAML flow value, exactly as `refshape run --set` takes them.
//
//   point index i = (c * P + j) * R + r: the case c varies slowest, then the axis point j (of P,
//         below), the replicate r (of R = `replicates`) fastest, so the replicates of one point
//         are consecutive. Without `cases` there is one unnamed case; R = 1 passes no seed.
//   replicate r runs with seed = S + r, S the seed of the base scenario with `set` (the same
//         seeds in every case and axis point: paired comparisons).
//   grid: the cartesian product of the axes, the FIRST axis varying slowest (row-major order);
//         N = prod_a n_a points, point i has axis a at value index (i / prod_{b>a} n_b) mod n_a.
//   zip:  all axes have the same length n; point i takes value i of every axis; N = n.
//   range {from, to, count, scale}: count >= 2 values, both ends included exactly;
//         linear: v_j = from + ((to - from) j) / (count - 1), the product first (exact for whole
//                 ends: 1..200 in 200 values gives 14, not 14.000000000000002)
//         log:    v_j = from (to / from)^(j / (count - 1)),  from, to > 0
//         each written as the shortest decimal text that reads back as exactly v_j. For a key that
//         takes whole numbers (sim::FindIntegerKey: seed, physics.bullet.substeps, ...) every v_j must be
//         whole (a log value within 4 ulps of a whole number is taken as it) and is written in
//         digits ("100000", not "1e+05"); otherwise the range is refused naming the axis. Listed
//         and `set` values for such a key must be whole numbers too (1.5 is no seed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "refshape/io/config_archive.h"
#include "refshape/sim/scenario.h"

namespace YAML {
class Emitter;
class Node;
}  // namespace YAML

namespace refshape::experiments {

struct SweepAxis {
  std::string key;                  // scenario key path, e.g. "strategy.shaper.k"
  std::vector<std::string> values;  // YAML flow values, e.g. "5", "shaper", "[-0.852, -0.1, 0.501]"
  int line = 0;                     // of the axis in the sweep file (for messages)
};

enum class SweepMode { kGrid, kZip };

// A named case: a set of overrides applied to its points after `set` and before the axes. A key a
// case sets is fixed for its points, so it is neither in `set` nor an axis (refused at load).
struct SweepCase {
  std::string name;                      // letters, digits, '_', '-', '.'; unique
  std::vector<sim::Override> overrides;  // at least one, in file order
  std::vector<int> lines;                // the line of each override (for messages)
  int line = 0;                          // of the case in the sweep file
};

constexpr int kMaxReplicates = 1000;

struct SweepSpec {
  std::filesystem::path file;  // the sweep file as given
  std::filesystem::path base;  // the base scenario (resolved relative to the sweep file)
  SweepMode mode = SweepMode::kGrid;
  std::vector<sim::Override> set;  // applied to every run, before the axes
  std::vector<SweepAxis> axes;     // at least one unless there are cases
  std::vector<SweepCase> cases;    // none: one unnamed case (no `case` column)
  int replicates = 1;              // runs per point, seeds first_seed + r
  std::uint64_t first_seed = 0;    // the seed of the base with `set` (read when replicates > 1)
  std::size_t runs_limit = 10000;  // more points than this is an error unless confirmed
  double run_timeout = 0.0;        // per-run wall-clock limit [s]; 0 = none
};

// ---- The sweep file as written: each key once, with its default, its range or names and its
// meaning, read by io's archive (io/config_archive.h: a wrong type, a value out of range, an unknown
// or a missing key is one InputError naming the file, line, key, value and what is allowed).
// LoadSweepSpec reads it, then checks what spans fields (CheckSweepFile) and builds the SweepSpec.

enum class RangeScale { kLinear, kLog };
inline constexpr std::pair<RangeScale, std::string_view> kRangeScaleNames[] = {
    {RangeScale::kLinear, "linear"}, {RangeScale::kLog, "log"}};
inline constexpr std::pair<SweepMode, std::string_view> kSweepModeNames[] = {
    {SweepMode::kGrid, "grid"}, {SweepMode::kZip, "zip"}};
constexpr int kMaxRangeCount = 1000000;

// `range: {from, to, count, scale}` of an axis (RangeValues).
struct SweepRangeFile {
  RangeScale scale = RangeScale::kLinear;
  double from = 0.0, to = 0.0;  // both ends included exactly; > 0 for a log range
  int count = 0;                // values, both ends included
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("scale", &scale, kRangeScaleNames);
    const io::Range ends = scale == RangeScale::kLog ? io::Range::Positive() : io::Range::Any();
    a->RequireGiven("from", ends.Describe());
    a->Visit("from", &from, ends);
    a->RequireGiven("to", ends.Describe());
    a->Visit("to", &to, ends);
    a->RequireGiven("count", io::Range::Whole(2, kMaxRangeCount).Describe());
    a->Visit("count", &count, io::Range::Whole(2, kMaxRangeCount));
    a->Require(from != to, "to", to, "equals 'from'", "a different end value (use `values: [x]` for one value)");
  }
};

inline constexpr std::string_view kAxisValuesAllowed = "a list of YAML values, e.g. [5, 10, 20]";

// One entry of `axes`: a scenario key and exactly one of `values` (not empty) and `range`.
struct SweepAxisFile {
  std::string key;                  // a scenario key path, e.g. strategy.shaper.k
  std::vector<std::string> values;  // YAML values, each as its flow text
  std::optional<SweepRangeFile> range;
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->RequireGiven("key", "a scenario key path");
    a->Visit("key", &key);
    a->Visit("values", &values,
             io::ListRule{.min_size = 0, .allowed = kAxisValuesAllowed,
                          .element = "YAML values (numbers, names, lists)", .any_value = true});
    a->Visit("range", &range);
  }
};

// A named case: its overrides (key paths with YAML values), at least one.
struct SweepCaseFile {
  io::OrderedMap<std::string> set;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitEntries(&set, "key paths with values, e.g. {strategy.type: shaper, strategy.shaper.k: 20}");
  }
};

inline constexpr std::string_view kAxesAllowed =
    "a list of {key: PATH, values: [...]} or {key: PATH, range: {...}} (optional only when there are cases)";

struct SweepFile {
  std::string base;  // the base scenario, relative to the sweep file
  SweepMode mode = SweepMode::kGrid;
  int runs_limit = 10000;  // more runs than this is refused unless confirmed (--yes)
  double timeout = 0.0;    // per-run wall-clock limit [s]; 0 = none
  io::OrderedMap<std::string> set;           // applied to every run, before the cases and axes
  int replicates = 1;                        // runs per point, seeds S .. S+R-1
  io::OrderedMap<SweepCaseFile> cases;       // none: one unnamed case
  std::vector<SweepAxisFile> axes;           // optional only with cases
  io::SourceLines lines;
  template <class Archive>
  void Serialize(Archive* a) {
    a->VisitLines(&lines);
    a->Visit("base", &base);
    a->Visit("mode", &mode, kSweepModeNames);
    a->Visit("runs_limit", &runs_limit, io::Range::Whole(1, 100000000));
    a->Visit("timeout", &timeout, io::Range::NonNegative("s"));
    a->Visit("set", &set, "key paths with values, e.g. {record.pose_rate: 0}");
    a->Visit("replicates", &replicates, io::Range::Whole(1, kMaxReplicates));
    a->Visit("cases", &cases);
    if (!lines.Given("cases")) a->RequireGiven("axes", kAxesAllowed);  // only a sweep with cases may have none
    a->Visit("axes", &axes, io::ListRule{.min_size = 0, .allowed = kAxesAllowed});
  }
};

// The checks of a sweep file that span fields (each key path once across `set`, the cases and the
// axes; a case's keys fixed; the seed and replicates; a zip's lengths; whole numbers for integer
// keys), and its SweepSpec (ranges expanded, `first_seed` read from the base); `file` names it in
// messages. Throws io::InputError.
SweepSpec CheckSweepFile(const SweepFile& f, const std::filesystem::path& file);

struct SweepPoint {
  std::size_t index = 0;
  std::size_t case_index = 0;            // into spec.cases (0 without cases)
  std::size_t axis_point = 0;            // j: the point of the axes alone, < AxisPoints
  int replicate = 0;                     // r
  std::vector<std::size_t> value_index;  // per axis
  std::vector<sim::Override> overrides;  // set..., the case's, one per axis, then seed if R > 1
};

// Reads and checks a sweep file (not the points: see ValidatePoints); throws io::InputError.
SweepSpec LoadSweepSpec(const std::filesystem::path& file);

// The number of points, without expanding (saturates at SIZE_MAX): cases x AxisPoints x
// replicates.
std::size_t CountPoints(const SweepSpec& spec);

// The points of the axes alone (grid: the product of their lengths; zip: their length; 1 without
// axes).
std::size_t AxisPoints(const SweepSpec& spec);

// The columns of summary.csv between `status` and the metrics: `case` (with cases), the axis keys,
// then `replicate` (when replicates > 1; its seed is first_seed + replicate, and a run's own
// metrics.json carries it as the metric `seed`); and a point's cells in them.
std::vector<std::string> SummaryKeys(const SweepSpec& spec);
std::vector<std::string> SummaryValues(const SweepSpec& spec, const SweepPoint& point);
// The same cells into `cells`, reusing its storage (the engine derives a row per pending point).
void SummaryValuesInto(const SweepSpec& spec, const SweepPoint& point, std::vector<std::string>* cells);

// Throws io::InputError if the sweep has more than 1e8 points, or more than runs_limit and
// `allow_over_limit` is false.
void CheckPointCount(const SweepSpec& spec, bool allow_over_limit = false);

// Point `index` (< CountPoints) decoded from its index alone: mixed radix over the axes for grid
// (the last axis varies fastest), the index itself for zip. O(axes) time and memory, so a sweep of
// any size is planned without holding its points.
SweepPoint PointAt(const SweepSpec& spec, std::size_t index);
// PointAt without the overrides (index, case, axis point, replicate, value indices), into `point`
// reusing its storage: what a summary row needs, without copying a key or value string.
void LocatePoint(const SweepSpec& spec, std::size_t index, SweepPoint* point);

// Every point in run order (PointAt for each index), after CheckPointCount. For small sweeps and
// tests only: the engine never holds the points.
std::vector<SweepPoint> ExpandPoints(const SweepSpec& spec, bool allow_over_limit = false);

// The axis values of a range, exactly as listed in the summary and passed to the runs.
std::vector<double> RangeValues(double from, double to, int count, bool log_scale);

// Loads the base scenario with every point's overrides, so that a bad value fails before any run
// starts; returns the resolved scenario text of each point. A bad point is an InputError naming the
// sweep file, the axis line, the key, the value and the point, followed by the scenario's message.
std::vector<std::string> ResolvePoints(const SweepSpec& spec,
                                       const std::vector<SweepPoint>& points);

// The resolved scenario text of one point; throws the InputError described at ResolvePoints.
std::string ResolvePoint(const SweepSpec& spec, const SweepPoint& point);

// The up-front check, independent of the number of points: the base scenario with the sweep's
// `set`, then each case once (the base, `set` and the case's overrides; a rejection names the
// case's line and key), then each axis value once (the base, `set` and that one override), so an
// axis of V values costs V loads, not the product. Throws the InputError of the first bad value; returns the
// resolved text of the base with `set` (its digest goes into sweep.resolved.yaml). A combination
// that is invalid only together (a cross-field constraint) is found when that point is resolved,
// just before it runs.
std::string ValidateAxes(const SweepSpec& spec);

// The cases and replicates in the plan record (sweep.resolved.yaml), so that a resumed sweep with
// other cases or replicates is refused: `cases: [{name: N, set: ["k=v", ...]}, ...]`,
// `replicates: R` and `first_seed: S`, each written only when present (a sweep without them has the
// record it had before they existed). `ReadPlanCases` reads them back into `was` (the record's
// node); `SamePlanCases` compares two plans' cases and replicates.
void EmitPlanCases(YAML::Emitter& e, const SweepSpec& spec);
void ReadPlanCases(const YAML::Node& record, SweepSpec& was);
bool SamePlanCases(const SweepSpec& a, const SweepSpec& b);

}  // namespace refshape::experiments
