#include "refshape/experiments/sweep/sweep_spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "refshape/experiments/names.h"
#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/yaml_archive.h"
#include "refshape/io/yaml_reader.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;
using io::InputLocation;

namespace {

// For an integer key (sim::FindIntegerKey) the values of a range must be whole numbers. A linear
// range's arithmetic is exact for whole ends (below 2^53), so a value lands on a whole number
// exactly when it should; a log range goes through pow(), so a value within kWholeUlps ulps of a
// whole number is taken as that number. Anything else is refused, naming the axis and the value.
constexpr double kWholeUlps = 4.0;

// The values of an axis' range as the texts the runs are given; `at` the line of its `from`.
std::vector<std::string> RangeTexts(const SweepRangeFile& r, const InputLocation& at, const std::string& axis_key,
                                    const std::string& axis_path) {
  const bool log_scale = r.scale == RangeScale::kLog;
  const std::vector<double> values = RangeValues(r.from, r.to, r.count, log_scale);
  const std::optional<sim::IntegerKey> integer = sim::FindIntegerKey(axis_key);
  std::vector<std::string> out;
  out.reserve(values.size());
  for (std::size_t j = 0; j < values.size(); ++j) {
    double v = values[j];
    if (integer) {
      const double whole = std::round(v);
      const double ulp = std::nextafter(std::abs(whole), HUGE_VAL) - std::abs(whole);
      if (v != whole && !(log_scale && std::abs(v - whole) <= kWholeUlps * ulp))
        throw InputError(at, "axis '" + axis_key + "' (" + axis_path + ".range): value " + std::to_string(j) +
                                 " of " + std::to_string(r.count) + " is " + io::NumberText(v) +
                                 ", not a whole number, but '" + axis_key +
                                 "' takes whole numbers; allowed: a range that lands on whole numbers "
                                 "(linear: whole from and to, and (to - from) / (count - 1) whole), or "
                                 "a list of values");
      v = whole;
    }
    out.push_back(integer && std::abs(v) < 0x1p53 ? WholeNumberText(v) : io::NumberText(v));
  }
  return out;
}

// A listed value (or `set` or case value, `text` as written) for an integer key must be a whole
// number as `refshape run --set` reads one: refused here, at its line, before any point is resolved.
void CheckWholeValue(const std::string& key, const std::string& text, const InputLocation& where,
                     const std::string& what) {
  const std::optional<sim::IntegerKey> integer = sim::FindIntegerKey(key);
  if (!integer || io::ParseWholeNumber(text)) return;
  throw InputError(where, what, text, "is not a whole number",
                   "a whole number in [" + std::to_string(integer->lo) + ", " + std::to_string(integer->hi) +
                       "] ('" + key + "' takes whole numbers)");
}

// Case names go into summary.csv and messages: kept to a plain identifier.
constexpr std::size_t kMaxCaseName = 64;

// `cases: {NAME: {KEY: VALUE, ...}, ...}`, after `set` (whose keys they may not set again) and
// before the axes (which may not vary a key a case fixes). Duplicate names (and duplicate keys in a
// case) are refused by the YAML reader (io::LoadYamlFile), naming both lines.
void CheckCases(const SweepFile& f, const std::string& file, const std::set<std::string>& set_keys, SweepSpec& s,
                std::map<std::string, std::pair<std::string, int>>& case_keys) {
  if (!f.lines.Given("cases")) return;
  if (f.cases.empty())
    throw InputError({file, f.lines.Of("cases")}, "key 'cases'", f.lines.Text("cases"), "is empty",
                     "a mapping of case names to overrides, e.g. {stop: {strategy.type: stop}}");
  for (const auto& [name, body] : f.cases) {
    SweepCase c;
    c.name = name;
    const std::string path = "cases." + name;
    c.line = f.lines.KeyOf(path);
    if (!IsPlainName(c.name, "-.", kMaxCaseName))
      throw InputError({file, c.line}, "key 'cases'", c.name, "is not a case name",
                       "1 to 64 letters, digits, '_', '-' or '.'");
    if (body.set.empty())
      throw InputError({file, c.line}, "key '" + path + "'", f.lines.Text(path), "is empty",
                       "at least one override, e.g. {strategy.type: stop}");
    for (const auto& [key, value] : body.set) {
      const InputLocation at{file, f.lines.KeyOf(path + "." + key)};
      const std::string entry = "key '" + path + "." + key + "'";
      CheckKeyPath(key, at, "key '" + path + "'");
      if (set_keys.count(key))
        throw InputError(at, entry, value, "sets a key that 'set' sets too", "a key of 'set' or of the cases, not both");
      if (key == "seed" && s.replicates > 1)
        throw InputError(at, entry, value, "sets the seed while replicates derives it",
                         "replicates: 1, or no seed in the cases (set it in 'set')");
      CheckWholeValue(key, value, {file, f.lines.Of(path + "." + key)}, entry);
      c.overrides.push_back({key, value});
      c.lines.push_back(at.line);
      case_keys.try_emplace(key, c.name, at.line);
    }
    s.cases.push_back(std::move(c));
  }
}

// One axis: its key once across `set`, the cases and the other axes; exactly one of its values
// and range; whole numbers for an integer key.
SweepAxis CheckSweepAxis(const SweepAxisFile& ax, std::size_t a, const std::string& file, const SweepSpec& s,
                    std::set<std::string>& keys, const std::map<std::string, std::pair<std::string, int>>& case_keys) {
  const std::string path = "axes[" + std::to_string(a) + "]";
  SweepAxis axis;
  axis.line = ax.lines.line;
  axis.key = ax.key;
  const InputLocation at_key{file, ax.lines.Of("key")};
  const std::string what = "key '" + path + ".key'";
  if (axis.key.empty()) throw InputError({file, axis.line}, what, "", "is empty", "a scenario key path");
  CheckKeyPath(axis.key, at_key, what);
  if (!keys.insert(axis.key).second)
    throw InputError(at_key, what, axis.key, "is already set by another axis or by 'set'", "each key path once");
  if (const auto c = case_keys.find(axis.key); c != case_keys.end())
    throw InputError(at_key, what, axis.key,
                     "is also set by case '" + c->second.first + "' (line " + std::to_string(c->second.second) + ")",
                     "a key no case sets (a case's keys are fixed for its points: vary them with more cases)");
  if (axis.key == "seed" && s.replicates > 1)
    throw InputError(at_key, what, axis.key,
                     "is an axis while replicates = " + std::to_string(s.replicates) + " derives the seed",
                     "replicates: 1 with a seed axis, or replicates without one");
  // Given: in the file (even empty), or, for a struct built in code, holding values.
  const bool has_values = ax.lines.Given("values") || !ax.values.empty();
  if (has_values == ax.range.has_value())
    throw InputError({file, axis.line},
                     "axis '" + axis.key + "' (" + path + ") must have exactly one of 'values' and 'range'");
  if (ax.range) {
    axis.values = RangeTexts(*ax.range, {file, ax.lines.Of("range.from")}, axis.key, path);
    return axis;
  }
  if (ax.values.empty())
    throw InputError({file, ax.lines.Of("values")}, "key '" + path + ".values'", ax.lines.Text("values"),
                     "is not a non-empty list", std::string(kAxisValuesAllowed));
  for (std::size_t i = 0; i < ax.values.size(); ++i)
    CheckWholeValue(axis.key, ax.values[i], {file, ax.lines.Of("values[" + std::to_string(i) + "]")},
                    "axis '" + axis.key + "' (" + path + ".values[" + std::to_string(i) + "])");
  axis.values = ax.values;
  return axis;
}

sim::Scenario BaseScenario(const SweepSpec& spec);

}  // namespace

std::vector<double> RangeValues(double from, double to, int count, bool log_scale) {
  if (count < 2) return {from};
  std::vector<double> v(static_cast<std::size_t>(count));
  const double n = static_cast<double>(count - 1);
  const double span = to - from;
  for (int j = 0; j < count; ++j) {
    if (log_scale) {
      v[static_cast<std::size_t>(j)] = from * std::pow(to / from, j / n);
    } else {
      // Multiply before dividing, as documented: (to - from) j is exact for whole ends, so a range
      // of whole numbers lands on whole numbers (1..200 in 200 values: 14, not 14.000000000000002).
      // Only if the span or the product overflows (ends near the largest double) are the ends
      // weighted instead.
      const double scaled = span * j;
      v[static_cast<std::size_t>(j)] =
          std::isfinite(scaled) ? from + scaled / n : from * ((n - j) / n) + to * (j / n);
    }
  }
  v[0] = from;  // both ends exactly as written
  v[static_cast<std::size_t>(count - 1)] = to;
  return v;
}

SweepSpec LoadSweepSpec(const fs::path& file) {
  SweepFile f;
  io::LoadYamlConfig(file, {}, &f);
  return CheckSweepFile(f, file);
}

SweepSpec CheckSweepFile(const SweepFile& f, const fs::path& file) {
  const std::string name = file.string();
  SweepSpec s;
  s.file = file;
  if (f.base.empty())
    throw InputError({name, f.lines.Given("base") ? f.lines.Of("base") : 0},
                     "key 'base' is missing or empty; allowed: the base scenario file, relative to "
                     "the sweep file");
  s.base = fs::path(f.base).is_absolute() ? fs::path(f.base) : file.parent_path() / f.base;
  {
    std::error_code ec;
    if (!fs::is_regular_file(s.base, ec))
      throw InputError({name, f.lines.Of("base")}, "key 'base'", f.base, "does not name an existing file",
                       "a scenario file, relative to the sweep file");
  }
  s.mode = f.mode;
  s.runs_limit = static_cast<std::size_t>(f.runs_limit);
  s.run_timeout = f.timeout;

  std::set<std::string> keys;
  for (const auto& [key, value] : f.set) {
    const InputLocation where{name, f.lines.KeyOf("set." + key)};
    CheckKeyPath(key, where, "key 'set'");
    if (!keys.insert(key).second)
      throw InputError(where, "key 'set." + key + "' is given twice; allowed: each key path once");
    CheckWholeValue(key, value, {name, f.lines.Of("set." + key)}, "key 'set." + key + "'");
    s.set.push_back({key, value});
  }

  s.replicates = f.replicates;
  std::map<std::string, std::pair<std::string, int>> case_keys;  // key -> (first case, its line)
  CheckCases(f, name, keys, s, case_keys);

  const bool axes_optional = !s.cases.empty() && !f.lines.Given("axes");
  if (!axes_optional && f.axes.empty()) {
    if (!f.lines.Given("axes")) throw InputError({name, 0}, "key 'axes' is missing; allowed: " + std::string(kAxesAllowed));
    throw InputError({name, f.lines.Of("axes")}, "key 'axes'", f.lines.Text("axes"), "is not a non-empty list",
                     std::string(kAxesAllowed));
  }
  for (std::size_t a = 0; a < f.axes.size(); ++a) s.axes.push_back(CheckSweepAxis(f.axes[a], a, name, s, keys, case_keys));

  if (s.mode == SweepMode::kZip) {
    for (const SweepAxis& a : s.axes)
      if (a.values.size() != s.axes.front().values.size())
        throw InputError({name, a.line},
                         "axis '" + a.key + "' has " + std::to_string(a.values.size()) +
                             " values but axis '" + s.axes.front().key + "' has " +
                             std::to_string(s.axes.front().values.size()) +
                             "; allowed: in mode zip every axis has the same number of values");
  }
  if (s.replicates > 1) {
    // Replicate r runs with seed S + r, S the seed of the base with `set`: read here, so that a
    // point is known from its index alone. A bad base is the InputError ValidateAxes would give.
    const std::uint64_t seed = BaseScenario(s).seed;
    const std::uint64_t last = seed + static_cast<std::uint64_t>(s.replicates - 1);
    const std::optional<sim::IntegerKey> range = sim::FindIntegerKey("seed");
    if (range && last > static_cast<std::uint64_t>(range->hi))
      throw InputError({name, f.lines.Of("replicates")}, "key 'replicates'", std::to_string(s.replicates),
                       "takes the seed past " + std::to_string(range->hi) + " (the base seed is " +
                           std::to_string(seed) + ")",
                       "at most " + std::to_string(static_cast<std::uint64_t>(range->hi) - seed + 1) +
                           " replicates, or a smaller base seed");
    s.first_seed = seed;
  }
  return s;
}

std::size_t AxisPoints(const SweepSpec& spec) {
  if (spec.axes.empty()) return 1;
  if (spec.mode == SweepMode::kZip) return spec.axes.front().values.size();
  std::size_t n = 1;
  for (const SweepAxis& a : spec.axes) {
    if (a.values.size() != 0 && n > std::numeric_limits<std::size_t>::max() / a.values.size())
      return std::numeric_limits<std::size_t>::max();
    n *= a.values.size();
  }
  return n;
}

std::size_t CountPoints(const SweepSpec& spec) {
  constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max();
  std::size_t n = AxisPoints(spec);
  for (const std::size_t f : {std::max<std::size_t>(spec.cases.size(), 1),
                              static_cast<std::size_t>(std::max(spec.replicates, 1))}) {
    if (n > kMax / f) return kMax;
    n *= f;
  }
  return n;
}

void CheckPointCount(const SweepSpec& spec, bool allow_over_limit) {
  const std::size_t n = CountPoints(spec);
  constexpr std::size_t kHardLimit = 100000000;  // 1e8 points: beyond any sweep that can finish
  if (n > kHardLimit)
    throw InputError({spec.file.string(), 0},
                     "the sweep has " +
                         (n == std::numeric_limits<std::size_t>::max() ? std::string("over 1.8e19")
                                                                       : std::to_string(n)) +
                         " runs, more than can be run (1e8); allowed: fewer "
                         "axis values");
  if (n > spec.runs_limit && !allow_over_limit)
    throw InputError({spec.file.string(), 0},
                     "the sweep has " + std::to_string(n) +
                         " runs, more than runs_limit = " + std::to_string(spec.runs_limit) +
                         "; allowed: raise runs_limit in the sweep file, or confirm with --yes");
}

void LocatePoint(const SweepSpec& spec, std::size_t index, SweepPoint* point) {
  SweepPoint& p = *point;
  p.index = index;
  // i = (c P + j) R + r: the replicate fastest, then the axis point, the case slowest.
  const std::size_t replicates = static_cast<std::size_t>(std::max(spec.replicates, 1));
  p.replicate = static_cast<int>(index % replicates);
  const std::size_t rest_r = index / replicates;
  const std::size_t np = AxisPoints(spec);
  p.axis_point = rest_r % np;
  p.case_index = spec.cases.empty() ? 0 : rest_r / np;
  p.value_index.resize(spec.axes.size());
  std::size_t rest = p.axis_point;
  // Grid: the last axis varies fastest, so peel the axes from the back.
  for (std::size_t a = spec.axes.size(); a-- > 0;) {
    const std::size_t na = spec.axes[a].values.size();
    if (spec.mode == SweepMode::kZip) {
      p.value_index[a] = p.axis_point;
    } else {
      p.value_index[a] = rest % na;
      rest /= na;
    }
  }
}

SweepPoint PointAt(const SweepSpec& spec, std::size_t index) {
  SweepPoint p;
  LocatePoint(spec, index, &p);
  p.overrides = spec.set;
  if (!spec.cases.empty())
    p.overrides.insert(p.overrides.end(), spec.cases[p.case_index].overrides.begin(),
                       spec.cases[p.case_index].overrides.end());
  for (std::size_t a = 0; a < spec.axes.size(); ++a)
    p.overrides.push_back({spec.axes[a].key, spec.axes[a].values[p.value_index[a]]});
  if (spec.replicates > 1)
    p.overrides.push_back(
        {"seed", std::to_string(spec.first_seed + static_cast<std::uint64_t>(p.replicate))});
  return p;
}

std::vector<std::string> SummaryKeys(const SweepSpec& spec) {
  std::vector<std::string> keys;
  if (!spec.cases.empty()) keys.push_back("case");
  for (const SweepAxis& a : spec.axes) keys.push_back(a.key);
  if (spec.replicates > 1) keys.push_back("replicate");
  return keys;
}

std::vector<std::string> SummaryValues(const SweepSpec& spec, const SweepPoint& p) {
  std::vector<std::string> v;
  SummaryValuesInto(spec, p, &v);
  return v;
}

void SummaryValuesInto(const SweepSpec& spec, const SweepPoint& p, std::vector<std::string>* cells) {
  std::vector<std::string>& v = *cells;
  v.resize((spec.cases.empty() ? 0 : 1) + spec.axes.size() + (spec.replicates > 1 ? 1 : 0));
  std::size_t k = 0;
  if (!spec.cases.empty()) v[k++] = spec.cases[p.case_index].name;  // assign: reuses the capacity
  for (std::size_t a = 0; a < spec.axes.size(); ++a) v[k++] = spec.axes[a].values[p.value_index[a]];
  if (spec.replicates > 1) v[k++] = std::to_string(p.replicate);
}

std::vector<SweepPoint> ExpandPoints(const SweepSpec& spec, bool allow_over_limit) {
  CheckPointCount(spec, allow_over_limit);
  const std::size_t n = CountPoints(spec);
  std::vector<SweepPoint> points;
  points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) points.push_back(PointAt(spec, i));
  return points;
}

namespace {

// Loads the base with `overrides`; a rejection is an InputError naming the sweep file, the axis
// line (or the `set` entry, or the case's entry), and `point_text` (what was being loaded).
// `case_index`: the case whose overrides are among `overrides`, or SIZE_MAX for none.
sim::Scenario Load(const SweepSpec& spec, const std::vector<sim::Override>& overrides,
                   const std::string& point_text, std::size_t case_index) {
  try {
    return sim::LoadScenario(spec.base, overrides);
  } catch (const InputError& e) {
    // Name the axis (or the `set` entry, or the case) whose value the scenario rejected, when it
    // says which.
    const std::string origin = e.where().file;
    std::string detail = e.what();
    const std::string prefix = io::LocationPrefix(e.where());
    std::string culprit;
    int line = 0;
    for (const sim::Override& o : overrides)
      for (const SweepAxis& a : spec.axes)
        if (o.path == a.key && origin == "--set " + a.key) {
          culprit = "axis '" + a.key + "' value '" + o.value + "'";
          line = a.line;
        }
    if (case_index < spec.cases.size()) {
      const SweepCase& c = spec.cases[case_index];
      for (std::size_t k = 0; k < c.overrides.size(); ++k)
        if (origin == "--set " + c.overrides[k].path) {
          culprit = "case '" + c.name + "' key '" + c.overrides[k].path + "' value '" +
                    c.overrides[k].value + "'";
          line = c.lines[k];
        }
    }
    for (const sim::Override& o : spec.set)
      if (origin == "--set " + o.path) culprit = "set '" + o.path + "' value '" + o.value + "'";
    if (!culprit.empty() && detail.rfind(prefix, 0) == 0) detail = detail.substr(prefix.size());
    throw InputError({spec.file.string(), line},
                     (culprit.empty() ? std::string() : culprit + ": ") + point_text +
                         " is not a valid scenario: " + detail);
  }
}

std::string Resolve(const SweepSpec& spec, const std::vector<sim::Override>& overrides,
                    const std::string& point_text, std::size_t case_index = SIZE_MAX) {
  return sim::ResolvedScenarioYaml(Load(spec, overrides, point_text, case_index));
}

sim::Scenario BaseScenario(const SweepSpec& spec) {
  return Load(spec, spec.set, "the base scenario with 'set'", SIZE_MAX);
}

}  // namespace

std::string ResolvePoint(const SweepSpec& spec, const SweepPoint& p) {
  std::string point;
  if (!spec.cases.empty()) point = "case " + spec.cases[p.case_index].name;
  for (std::size_t a = 0; a < spec.axes.size(); ++a)
    point += (point.empty() ? "" : ", ") + spec.axes[a].key + "=" +
             spec.axes[a].values[p.value_index[a]];
  if (spec.replicates > 1)
    point += (point.empty() ? "" : ", ") + std::string("replicate ") +
             std::to_string(p.replicate) + " (seed " +
             std::to_string(spec.first_seed + static_cast<std::uint64_t>(p.replicate)) + ")";
  return Resolve(spec, p.overrides, "point " + std::to_string(p.index) + " (" + point + ")",
                 spec.cases.empty() ? SIZE_MAX : p.case_index);
}

std::vector<std::string> ResolvePoints(const SweepSpec& spec,
                                       const std::vector<SweepPoint>& points) {
  std::vector<std::string> out;
  out.reserve(points.size());
  for (const SweepPoint& p : points) out.push_back(ResolvePoint(spec, p));
  return out;
}

std::string ValidateAxes(const SweepSpec& spec) {
  const std::string base = Resolve(spec, spec.set, "the base scenario with 'set'");
  // Each case once (the base, `set` and the case), then each axis value once (the base, `set`
  // and that one value): the sum of their numbers, not the product.
  // Loaded and checked, not resolved to text: writing a scenario's resolved YAML cost more than
  // loading it (yaml-cpp's emitter), and only the base's text is needed.
  for (std::size_t c = 0; c < spec.cases.size(); ++c) {
    std::vector<sim::Override> o = spec.set;
    o.insert(o.end(), spec.cases[c].overrides.begin(), spec.cases[c].overrides.end());
    Load(spec, o, "case '" + spec.cases[c].name + "' (the other keys as in the base)", c);
  }
  for (const SweepAxis& a : spec.axes)
    for (std::size_t j = 0; j < a.values.size(); ++j) {
      std::vector<sim::Override> o = spec.set;
      o.push_back({a.key, a.values[j]});
      Load(spec, o,
           "value " + std::to_string(j) + " of axis '" + a.key + "' (" + a.key + "=" + a.values[j] +
               ", the other keys as in the base)",
           SIZE_MAX);
    }
  return base;
}

// ---- the plan record

void EmitPlanCases(YAML::Emitter& e, const SweepSpec& spec) {
  if (!spec.cases.empty()) {
    e << YAML::Key << "cases" << YAML::Value << YAML::BeginSeq;
    for (const SweepCase& c : spec.cases) {
      e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << c.name;
      e << YAML::Key << "set" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const sim::Override& o : c.overrides) e << YAML::DoubleQuoted << (o.path + "=" + o.value);
      e << YAML::EndSeq << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  if (spec.replicates > 1) {
    e << YAML::Key << "replicates" << YAML::Value << spec.replicates;
    e << YAML::Key << "first_seed" << YAML::Value << spec.first_seed;
  }
}

void ReadPlanCases(const YAML::Node& record, SweepSpec& was) {
  was.cases.clear();
  if (const YAML::Node cases = record["cases"]; cases && cases.IsSequence())
    for (const YAML::Node& c : cases) {
      SweepCase sc;
      sc.name = c["name"].as<std::string>("");
      for (const YAML::Node& o : c["set"]) {
        const std::string t = o.as<std::string>("");
        const std::size_t eq = t.find('=');
        sc.overrides.push_back({t.substr(0, eq), eq == std::string::npos ? "" : t.substr(eq + 1)});
        sc.lines.push_back(0);
      }
      was.cases.push_back(std::move(sc));
    }
  was.replicates = std::clamp(record["replicates"].as<int>(1), 1, kMaxReplicates);
  was.first_seed = record["first_seed"].as<std::uint64_t>(0);
}

bool SamePlanCases(const SweepSpec& a, const SweepSpec& b) {
  if (a.cases.size() != b.cases.size() || a.replicates != b.replicates) return false;
  if (a.replicates > 1 && a.first_seed != b.first_seed) return false;
  for (std::size_t c = 0; c < a.cases.size(); ++c) {
    if (a.cases[c].name != b.cases[c].name ||
        a.cases[c].overrides.size() != b.cases[c].overrides.size())
      return false;
    for (std::size_t k = 0; k < a.cases[c].overrides.size(); ++k)
      if (a.cases[c].overrides[k].path != b.cases[c].overrides[k].path ||
          a.cases[c].overrides[k].value != b.cases[c].overrides[k].value)
        return false;
  }
  return true;
}

}  // namespace refshape::experiments
