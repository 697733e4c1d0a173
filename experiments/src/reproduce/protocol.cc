// LoadProtocol (protocol.h): the reproduction protocol read through its Serialize (ProtocolFile,
// io's archive), then checked across fields and files. Every check names the file, the line, the
// key, the value and what is allowed; the stages' sweep files are loaded with the sweep loader so
// that a claim's axes and values are checked against what will actually run.
#include "refshape/experiments/reproduce/protocol.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "refshape/experiments/names.h"
#include "refshape/experiments/sweep/sweep_spec.h"
#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/yaml_archive.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/schema.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;
using io::InputLocation;

const char* ClaimRoleName(ClaimRole r) {
  // The names are string literals: their views end in a NUL.
  return io::ChoiceName<ClaimRole>(kClaimRoleNames, r).data();
}

const ProtocolStage* Protocol::FindStage(const std::string& name) const {
  for (const ProtocolStage& s : stages)
    if (s.name == name) return &s;
  return nullptr;
}

const ProtocolClaim* Protocol::FindClaim(const std::string& id) const {
  for (const ProtocolClaim& c : claims)
    if (c.id == id) return &c;
  return nullptr;
}

std::vector<const ProtocolClaim*> BehaviourClaimsAt(const Protocol& p, const std::string& stage,
                                                    const std::vector<KeyValue>& point) {
  std::vector<const ProtocolClaim*> out;
  for (const ProtocolClaim& c : p.claims) {
    if (c.role != ClaimRole::kBehaviour || c.stage != stage) continue;
    bool applies = true;
    for (const KeyValue& w : c.where)
      for (const KeyValue& v : point)
        if (w.first == v.first && std::abs(w.second - v.second) > 1e-9 * std::max(1.0, std::abs(w.second)))
          applies = false;
    if (applies) out.push_back(&c);
  }
  return out;
}

std::string BehaviourFailure(const std::vector<const ProtocolClaim*>& claims,
                             const std::function<double(const std::string&)>& metric) {
  for (const ProtocolClaim* c : claims)
    for (const Reading& r : c->readings) {
      if (!r.primary) continue;
      double v = metric(r.metric);
      if (r.magnitude) v = std::abs(v);
      if (BoundOf(r).Holds(v)) continue;
      std::string bound;
      if (r.at_least) bound = ">= " + io::FormatNumber(*r.at_least);
      if (r.at_most) bound += (bound.empty() ? "<= " : " and <= ") + io::FormatNumber(*r.at_most);
      return c->id + ": " + r.metric + " = " + (std::isnan(v) ? std::string("null") : io::FormatNumber(v)) +
             " (allowed: " + bound + ")";
    }
  return "";
}

namespace {

std::string Quoted(const std::string& key) { return "key '" + key + "'"; }

// The value of an axis that equals `v` (to 1e-9 relative: a range's values are computed), or -1.
int FindAxisValue(const SweepAxis& axis, double v) {
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    const std::optional<double> x = io::ParseFiniteNumber(axis.values[i]);
    if (x && std::abs(*x - v) <= 1e-9 * std::max(1.0, std::abs(v))) return static_cast<int>(i);
  }
  return -1;
}

const SweepAxis* FindAxis(const SweepSpec& spec, const std::string& key) {
  for (const SweepAxis& a : spec.axes)
    if (a.key == key) return &a;
  return nullptr;
}

std::string AxisKeys(const SweepSpec& spec) {
  std::string s;
  for (const SweepAxis& a : spec.axes) s += (s.empty() ? "" : ", ") + a.key;
  return s.empty() ? "(none)" : s;
}

std::string AxisValues(const SweepAxis& a) {
  std::string s;
  for (const std::string& v : a.values) s += (s.empty() ? "" : ", ") + v;
  return "one of the values of axis '" + a.key + "': " + s;
}

// One entry of the protocol being checked (a stage, an unknown, a claim, a reading, the
// calibration): its key path, where it is, and the failures of its keys, each an InputError
// naming the file, the line of the key (the entry's when the key is absent), the key and the value.
struct ProtocolEntry {
  const std::string& file;
  std::string path;  // "stages[0]", "calibration", "claims[1].readings[0]"
  const io::SourceLines& lines;

  std::string Key(const std::string& key) const { return Quoted(path + "." + key); }
  InputLocation At(const std::string& key) const { return {file, lines.Of(key)}; }
  InputLocation AtKey(const std::string& key) const { return {file, lines.KeyOf(key)}; }
  [[noreturn]] void Fail(const std::string& key, const std::string& value, const std::string& problem,
                         const std::string& allowed) const {
    throw InputError(At(key), Key(key), value, problem, allowed);
  }
  // A key without a default that the entry lacks (or, for a text, gives empty).
  [[noreturn]] void Missing(const std::string& key, const std::string& allowed) const {
    if (lines.Given(key)) Fail(key, "", "is empty", allowed);
    throw InputError(At(key), Key(key) + " is missing; allowed: " + allowed);
  }
  void RequireText(const std::string& key, const std::string& value, const std::string& allowed) const {
    if (value.empty()) Missing(key, allowed);
  }
  // Each of `names` (the list at `key`) a plain name with `extra` characters.
  void RequireNames(const std::string& key, const std::vector<std::string>& names, const std::string& allowed,
                    std::string_view extra = "") const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (!IsPlainName(names[i], extra))
        throw InputError({file, lines.Of(key + "[" + std::to_string(i) + "]")}, Key(key), names[i], "is not a name",
                         allowed);
  }
  // The list of numbers at `key` (given, non-empty), each a value of `axis` of `stage`.
  void RequireAxisValues(const std::string& key, const std::vector<double>& v, const SweepAxis& axis,
                         const std::string& stage) const {
    if (!lines.Given(key)) Missing(key, AxisValues(axis));
    if (v.empty()) Fail(key, lines.Text(key), "is not a non-empty list", AxisValues(axis));
    for (std::size_t i = 0; i < v.size(); ++i)
      if (FindAxisValue(axis, v[i]) < 0)
        throw InputError({file, lines.Of(key + "[" + std::to_string(i) + "]")}, Key(key), io::FormatNumber(v[i]),
                         "is not a value stage '" + stage + "' runs", AxisValues(axis));
  }
  // Each entry of the mapping at `key` (`where`, `pareto.point`) fixes an axis of `spec` at one of
  // its values.
  void RequireOnAxes(const std::string& key, const io::OrderedMap<double>& kv, const SweepSpec& spec,
                     const std::string& stage) const {
    for (const auto& [axis_key, v] : kv) {
      const InputLocation at = AtKey(key + "." + axis_key);
      const SweepAxis* axis = FindAxis(spec, axis_key);
      if (!axis)
        throw InputError(at, Key(key + "." + axis_key), axis_key,
                         "is not an axis of stage '" + stage + "' (" + spec.file.string() + ")",
                         "one of its axes: " + AxisKeys(spec));
      if (FindAxisValue(*axis, v) < 0)
        throw InputError(at, Key(key + "." + axis_key), io::FormatNumber(v), "is not a value stage '" + stage + "' runs",
                         AxisValues(*axis));
    }
  }
  // The sweep file at `sweep`, relative to the protocol's folder `dir`: absolute and normal.
  fs::path SweepFile(const std::string& given, const fs::path& dir) const {
    const std::string allowed = "a sweep file, relative to the protocol";
    if (given.empty()) Missing("sweep", allowed);
    const fs::path p = fs::path(given).is_absolute() ? fs::path(given) : dir / given;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) Fail("sweep", given, "does not name an existing file", allowed);
    return fs::absolute(p).lexically_normal();
  }
};

std::string Indexed(const char* list, std::size_t i) { return std::string(list) + "[" + std::to_string(i) + "]"; }

ProtocolStage CheckStage(const ProtocolStageFile& sf, const ProtocolEntry& e, const fs::path& dir, const Protocol& p,
                         SweepSpec* spec) {
  ProtocolStage st;
  st.line = sf.lines.line;
  st.name = sf.name;
  if (!IsPlainName(st.name))
    e.Fail("name", st.name, "is not a stage name", "letters, digits and '_' (the stage's folder name)");
  if (st.name == "stages" || st.name == "calibration" || p.FindStage(st.name))
    e.Fail("name", st.name, p.FindStage(st.name) ? "is given twice" : "is a name reproduce uses itself",
           "a stage name used once, not 'stages' or 'calibration'");
  st.sweep = e.SweepFile(sf.sweep, dir);
  *spec = LoadSweepSpec(st.sweep);
  if (!spec->cases.empty() || spec->replicates != 1)
    e.Fail("sweep", st.sweep.string(), "has its own cases or replicates",
           "a sweep file without 'cases' and 'replicates' (the protocol sets them: replicates, band)");
  st.replicates = sf.replicates;
  st.full_replicates = sf.lines.Given("full_replicates") ? sf.full_replicates : sf.replicates;
  if (st.full_replicates < st.replicates)
    e.Fail("full_replicates", std::to_string(st.full_replicates), "is less than replicates",
           "a whole number >= replicates (" + std::to_string(st.replicates) + ")");
  st.calibrated = sf.calibrated;
  st.band = sf.lines.Given("band");
  if (st.band && !sf.band.empty() && spec->mode != SweepMode::kGrid)
    e.Fail("band", sf.lines.Text("band"), "restricts the axes of a zip sweep", "{} (every point) for a zip sweep");
  for (const auto& [key, values] : sf.band) {
    const SweepAxis* axis = FindAxis(*spec, key);
    if (!axis)
      throw InputError(e.AtKey("band." + key), e.Key("band." + key), key, "is not an axis of stage '" + st.name + "'",
                       "one of its axes: " + AxisKeys(*spec));
    e.RequireAxisValues("band." + key, values, *axis, st.name);
    st.band_axes.emplace_back(key, values);
  }
  return st;
}

// A numeric unknown: nominal, low and high, low <= nominal <= high, low < high.
void CheckNumericUnknown(const ProtocolUnknownFile& uf, const ProtocolEntry& e, ProtocolUnknown* un) {
  const std::string number = io::Range::Any().Describe();
  for (const char* key : {"nominal", "low", "high"})
    if (!uf.lines.Given(key)) e.Missing(key, number);
  const std::optional<double> nominal = io::ParseFiniteNumber(uf.nominal);
  if (!nominal) e.Fail("nominal", uf.nominal, "is not a finite number", number);
  un->nominal = *nominal;
  un->low = uf.low;
  un->high = uf.high;
  if (un->low > un->nominal)
    e.Fail("low", io::FormatNumber(un->low), "is above the nominal " + io::FormatNumber(un->nominal),
           "low <= nominal <= high");
  if (un->high < un->nominal)
    e.Fail("high", io::FormatNumber(un->high), "is below the nominal " + io::FormatNumber(un->nominal),
           "low <= nominal <= high");
  if (un->low == un->high) e.Fail("high", io::FormatNumber(un->high), "equals low", "a range: low < high");
}

// A categorical unknown: `values: [..]` (names or numbers as written, each once) with `nominal:` one
// of them (the scenario's value), and no low/high; the band runs every other value.
void CheckCategoricalUnknown(const ProtocolUnknownFile& uf, const ProtocolEntry& e, ProtocolUnknown* un) {
  const std::string allowed = "a list of at least two values (letters, digits, '_', '-', '.'), the nominal among them";
  if (uf.values.empty()) e.Fail("values", uf.lines.Text("values"), "is not a non-empty list", allowed);
  e.RequireNames("values", uf.values, allowed, "-.");
  for (std::size_t i = 0; i < uf.values.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (uf.values[i] == uf.values[k])
        throw InputError(e.At("values"), e.Key("values[" + std::to_string(i) + "]"), uf.values[i],
                         "is also values[" + std::to_string(k) + "]", "each value once");
  for (const char* end : {"low", "high"})
    if (uf.lines.Given(end))
      e.Fail(end, uf.lines.Text(end), "is given with 'values'",
             "either low and high (a numeric range) or values (a list), not both");
  if (!uf.lines.Given("nominal")) e.Missing("nominal", "the scenario's value, one of the values");
  if (std::find(uf.values.begin(), uf.values.end(), uf.nominal) == uf.values.end()) {
    std::string list;
    for (const std::string& v : uf.values) list += (list.empty() ? "" : ", ") + v;
    e.Fail("nominal", uf.nominal, "is not one of the values", "the scenario's value, one of " + list);
  }
  if (uf.values.size() < 2) e.Fail("values", uf.lines.Text("values"), "has no value besides the nominal", allowed);
  un->values = uf.values;
  un->nominal_text = uf.nominal;
  for (const std::string& v : un->values)
    if (un->name.size() + 1 + v.size() > 64)
      e.Fail("values", v, "makes a band case name longer than 64 characters",
             "shorter values (the case is named NAME.VALUE)");
}

ProtocolUnknown CheckUnknown(const ProtocolUnknownFile& uf, const ProtocolEntry& e, const Protocol& p,
                             const std::map<std::string, SweepSpec>& specs) {
  ProtocolUnknown un;
  un.line = uf.lines.line;
  un.name = uf.name;
  if (!IsPlainName(un.name)) e.Fail("name", un.name, "is not an unknown's name", "letters, digits and '_'");
  for (const ProtocolUnknown& o : p.unknowns)
    if (o.name == un.name) e.Fail("name", un.name, "is given twice (line " + std::to_string(o.line) + ")", "each unknown once");
  un.key = uf.key;
  if (!IsKeyPath(un.key)) e.Fail("key", un.key, "is not a key path", "a scenario key path such as sensor.delay");
  if (uf.lines.Given("values")) {
    CheckCategoricalUnknown(uf, e, &un);
  } else {
    CheckNumericUnknown(uf, e, &un);
  }
  for (const auto& [key, value] : uf.with) {
    if (!IsKeyPath(key) || key == un.key)
      throw InputError(e.AtKey("with." + key), e.Key("with"), key,
                       key == un.key ? "is the unknown's own key" : "is not a key path",
                       "other scenario key paths with values");
    un.with.push_back({key, value});
  }
  const std::string stages_allowed = "a non-empty list of the protocol's stage names";
  e.RequireNames("stages", uf.stages, stages_allowed);
  un.stages = uf.stages;
  for (const std::string& sn : un.stages) {
    if (!p.FindStage(sn)) e.Fail("stages", sn, "is not a stage of the protocol", "the names under 'stages'");
    // A band case sets the unknown's keys: an axis of the stage cannot also vary them.
    std::vector<std::string> keys{un.key};
    for (const io::Override& o : un.with) keys.push_back(o.path);
    for (const std::string& k : keys)
      if (FindAxis(specs.at(sn), k))
        e.Fail("stages", sn, "sweeps '" + k + "', which this unknown sets", "stages that do not sweep the unknown's keys");
  }
  un.in_default = uf.in_default;
  un.source = uf.source;
  e.RequireText("source", un.source, "why this range (docs/models.md, a datasheet, an estimate)");
  return un;
}

// The paper's number and tolerance of a value claim (calibration, prediction): both given, a
// non-zero number, every axis of the stage fixed, no trend test.
void CheckValueClaim(const ProtocolClaimFile& cf, const ProtocolEntry& e, const std::string& role, const SweepSpec& spec,
                     ProtocolClaim* cl) {
  for (const char* key : {"paper", "tolerance"})
    if (!cf.lines.Given(key))
      e.Missing(key, "a " + role + " claim has the paper's number and a two-sided relative tolerance");
  if (cf.paper == 0) e.Fail("paper", "0", "is zero", "a non-zero number (errors are relative to it)");
  cl->paper = cf.paper;
  cl->tolerance = cf.tolerance;
  // A value is read at one point: every axis of the stage fixed.
  for (const SweepAxis& a : spec.axes) {
    bool fixed = false;
    for (const KeyValue& kv : cl->where) fixed = fixed || kv.first == a.key;
    if (!fixed)
      e.Fail("where", cf.lines.Text("where"), "does not fix axis '" + a.key + "' of stage '" + cl->stage + "'",
             "a value for every axis of the stage: " + AxisKeys(spec));
  }
  for (const char* key : {"trend", "pareto"})
    if (cf.lines.Given(key)) e.Fail(key, "", "is given for a " + role + " claim", "trend/pareto for role trend only");
}

// A trend claim: exactly one of its tests, no paper number or tolerance.
void CheckTrendClaim(const ProtocolClaimFile& cf, const ProtocolEntry& e, const SweepSpec& spec, ProtocolClaim* cl) {
  for (const char* key : {"paper", "tolerance"})
    if (cf.lines.Given(key))
      e.Fail(key, cf.lines.Text(key), "is given for a trend claim",
             "no paper number or tolerance for role trend (its test is 'trend' or 'pareto')");
  if (cf.trend.has_value() == cf.pareto.has_value())
    throw InputError({e.file, cl->line}, e.Key("trend") + (cf.trend ? ": value '' is given with 'pareto'" : " is missing") +
                                             "; allowed: exactly one of 'trend' and 'pareto' for role trend");
  if (cf.trend) {
    const ProtocolTrendFile& t = *cf.trend;
    const ProtocolEntry te{e.file, e.path + ".trend", t.lines};
    TrendTest tt;
    tt.axis = t.axis;
    const SweepAxis* axis = FindAxis(spec, tt.axis);
    if (!axis) te.Fail("axis", tt.axis, "is not an axis of stage '" + cl->stage + "'", "one of its axes: " + AxisKeys(spec));
    for (const KeyValue& kv : cl->where)
      if (kv.first == tt.axis)
        throw InputError(e.At("where"), e.Key("where." + tt.axis), io::FormatNumber(kv.second), "fixes the trend's axis",
                         "the other axes of the stage");
    te.RequireAxisValues("low_end", t.low_end, *axis, cl->stage);
    te.RequireAxisValues("plateau", t.plateau, *axis, cl->stage);
    tt.low_end = t.low_end;
    tt.plateau = t.plateau;
    tt.direction = t.direction;
    if (tt.direction == 0)
      te.Fail("direction", t.lines.Text("direction"), "is missing or zero", "1 (larger on the plateau) or -1 (smaller)");
    tt.min_effect = t.min_effect;
    cl->trend = std::move(tt);
    return;
  }
  const ProtocolParetoFile& pt = *cf.pareto;
  const ProtocolEntry pe{e.file, e.path + ".pareto", pt.lines};
  ParetoTest pa;
  if (pt.point.empty()) pe.Missing("point", "the point's axis values, e.g. {strategy.shaper.k: 50}");
  pe.RequireOnAxes("point", pt.point, spec, cl->stage);
  pa.point.assign(pt.point.begin(), pt.point.end());
  for (auto [field, key, value] : {std::tuple{&pa.force_metric, "force_metric", &pt.force_metric},
                                   {&pa.displacement_metric, "displacement_metric", &pt.displacement_metric}}) {
    *field = *value;
    if (!run_folder::FindMetric(*field))
      pe.Fail(key, *field, "is not a metric", "a metric of run_folder/schema.h (a summary.csv column)");
  }
  pa.max_distance = pt.max_distance;
  cl->pareto = std::move(pa);
}

// The readings of a claim: each a metric of the schema; exactly one primary, argued; bounds on the
// readings of a behaviour claim (every one has one), on no other's.
void CheckReadings(const ProtocolClaimFile& cf, const ProtocolEntry& e, const std::string& role, ProtocolClaim* cl) {
  int primaries = 0;
  for (std::size_t r = 0; r < cf.readings.size(); ++r) {
    const ProtocolReadingFile& rf = cf.readings[r];
    const ProtocolEntry re{e.file, e.path + "." + Indexed("readings", r), rf.lines};
    Reading rd;
    rd.metric = rf.metric;
    if (!run_folder::FindMetric(rd.metric))
      re.Fail("metric", rd.metric, "is not a metric", "a metric of run_folder/schema.h (a summary.csv column)");
    rd.primary = rf.primary;
    rd.argument = rf.argument;
    rd.magnitude = rf.magnitude;
    for (auto [bound, key, value] : {std::tuple{&rd.at_most, "at_most", rf.at_most}, {&rd.at_least, "at_least", rf.at_least}}) {
      if (!rf.lines.Given(key)) continue;
      if (cl->role != ClaimRole::kBehaviour)
        re.Fail(key, rf.lines.Text(key), "is given for a " + role + " claim", "at_most / at_least for role behaviour only");
      *bound = value;
    }
    if (cl->role == ClaimRole::kBehaviour && !rd.at_most && !rd.at_least)
      throw InputError(re.At("metric"), re.Key("at_most") +
                                            " is missing; allowed: a bound for every reading of a behaviour claim: "
                                            "at_most and/or at_least (the metric's SI unit)");
    if (rd.at_most && rd.at_least && *rd.at_least > *rd.at_most)
      re.Fail("at_least", io::FormatNumber(*rd.at_least), "is above at_most " + io::FormatNumber(*rd.at_most),
              "at_least <= at_most");
    if (rd.primary) {
      if (++primaries > 1) re.Fail("primary", "true", "is a second primary reading", "exactly one primary reading per claim");
      re.RequireText("argument", rd.argument, "the primary reading's argument from the paper's words");
    }
    cl->readings.push_back(std::move(rd));
  }
  if (primaries == 0)
    e.Fail("readings", "", "has no primary reading", "exactly one reading with primary: true");
}

ProtocolClaim CheckClaim(const ProtocolClaimFile& cf, const ProtocolEntry& e, const Protocol& p,
                         const std::map<std::string, SweepSpec>& specs) {
  ProtocolClaim cl;
  cl.line = cf.lines.line;
  cl.id = cf.id;
  if (!IsPlainName(cl.id, ".-")) e.Fail("id", cl.id, "is not a claim id", "letters, digits, '_', '.', '-'");
  if (const ProtocolClaim* o = p.FindClaim(cl.id))
    e.Fail("id", cl.id, "is given twice (line " + std::to_string(o->line) + ")", "each claim id once");
  for (auto [field, key, value] : {std::tuple{&cl.figure, "figure", &cf.figure}, {&cl.claim, "claim", &cf.claim},
                                   {&cl.quantity, "quantity", &cf.quantity}}) {
    *field = *value;
    e.RequireText(key, *field, "text");
  }
  cl.role = cf.role;
  const std::string role = ClaimRoleName(cl.role);
  cl.stage = cf.stage;
  if (!p.FindStage(cl.stage)) {
    std::string names;
    for (const ProtocolStage& s : p.stages) names += (names.empty() ? "" : ", ") + s.name;
    e.Fail("stage", cl.stage, "is not a stage of the protocol", "one of " + names);
  }
  const SweepSpec& spec = specs.at(cl.stage);
  e.RequireOnAxes("where", cf.where, spec, cl.stage);
  cl.where.assign(cf.where.begin(), cf.where.end());
  if (cl.role == ClaimRole::kBehaviour) {
    // Judged by the bounds of its readings over every run at its point(s): no paper number, no
    // tolerance, no trend test; `where` may leave axes free (every value of them is judged).
    for (const char* key : {"paper", "tolerance", "trend", "pareto"})
      if (cf.lines.Given(key))
        e.Fail(key, cf.lines.Text(key), "is given for a behaviour claim",
               "no paper number, tolerance, trend or pareto for role behaviour (each reading has at_most and/or "
               "at_least)");
  } else if (cl.role == ClaimRole::kCalibration || cl.role == ClaimRole::kPrediction) {
    CheckValueClaim(cf, e, role, spec, &cl);
  } else {
    CheckTrendClaim(cf, e, spec, &cl);
  }
  CheckReadings(cf, e, role, &cl);
  return cl;
}

// The calibration (after the claims: its targets are claim ids).
ProtocolCalibration CheckCalibration(const ProtocolCalibrationFile& cf, const ProtocolEntry& e, const fs::path& dir,
                                     const Protocol& p, const std::map<std::string, SweepSpec>& specs) {
  ProtocolCalibration cal;
  cal.line = cf.lines.line;
  cal.sweep = e.SweepFile(cf.sweep, dir);
  const SweepSpec spec = LoadSweepSpec(cal.sweep);
  if (!spec.cases.empty() || spec.replicates != 1)
    e.Fail("sweep", cal.sweep.string(), "has cases or replicates", "a grid of the parameters (axes only; one run per point)");
  for (const SweepAxis& a : spec.axes)
    for (const std::string& v : a.values)
      if (!io::ParseFiniteNumber(v))
        throw InputError({cal.sweep.string(), a.line}, Quoted("axes." + a.key), v, "is not a number",
                         "numeric parameter values (the chosen ones are set in the calibrated stages)");
  const std::string targets = "the ids of the claims with role calibration";
  e.RequireNames("targets", cf.targets, targets, ".-");
  cal.targets = cf.targets;
  for (const std::string& t : cal.targets) {
    const ProtocolClaim* cl = p.FindClaim(t);
    if (!cl || cl->role != ClaimRole::kCalibration)
      e.Fail("targets", t, cl ? "is a claim whose role is not calibration" : "is not a claim of the protocol", targets);
  }
  for (const ProtocolClaim& cl : p.claims)
    if (cl.role == ClaimRole::kCalibration && std::find(cal.targets.begin(), cal.targets.end(), cl.id) == cal.targets.end())
      e.Fail("targets", cf.lines.Text("targets"),
             "leaves out calibration claim '" + cl.id + "' (line " + std::to_string(cl.line) + ")",
             "every claim with role calibration");
  cal.objective = io::ChoiceName<CalibrationObjective>(kObjectiveNames, cf.objective);
  const std::string admissible = "the ids of claims with role behaviour";
  e.RequireNames("admissible", cf.admissible, admissible, ".-");
  cal.admissible = cf.admissible;
  for (const std::string& t : cal.admissible) {
    const ProtocolClaim* cl = p.FindClaim(t);
    if (!cl || cl->role != ClaimRole::kBehaviour)
      e.Fail("admissible", t, cl ? "is a claim whose role is not behaviour" : "is not a claim of the protocol", admissible);
  }
  e.RequireNames("applies_to", cf.applies_to, "the names of the calibrated stages");
  cal.applies_to = cf.applies_to;
  for (const std::string& sn : cal.applies_to) {
    const ProtocolStage* st = p.FindStage(sn);
    if (!st || !st->calibrated)
      e.Fail("applies_to", sn, st ? "is a stage without 'calibrated: true'" : "is not a stage of the protocol",
             "the stages with calibrated: true");
    // The chosen values go into the stage's `set`: the stage may not sweep or set them itself.
    const SweepSpec& ss = specs.at(sn);
    for (const SweepAxis& a : spec.axes) {
      bool taken = FindAxis(ss, a.key) != nullptr;
      for (const io::Override& o : ss.set) taken = taken || o.path == a.key;
      if (taken)
        e.Fail("applies_to", sn, "sweeps or sets '" + a.key + "', a calibration parameter",
               "stages that leave the calibration's parameters to it");
    }
  }
  // A parameter the calibration fits is not a declared unknown of a stage that takes its value
  // (the band would replace the fitted value, and the unknown's nominal would not be what ran).
  for (const ProtocolUnknown& u : p.unknowns)
    for (const SweepAxis& a : spec.axes)
      for (const std::string& sn : u.stages)
        if (a.key == u.key && std::find(cal.applies_to.begin(), cal.applies_to.end(), sn) != cal.applies_to.end())
          throw InputError({e.file, u.line}, Quoted("unknowns." + u.name + ".key"), u.key,
                           "is a parameter the calibration fits for stage '" + sn + "'",
                           "an unknown the calibration does not fit, or a stage it does not apply to");
  return cal;
}

}  // namespace

Protocol LoadProtocol(const fs::path& file) {
  ProtocolFile f;
  io::LoadYamlConfig(file, {}, &f);
  return CheckProtocolFile(f, file);
}

Protocol CheckProtocolFile(const ProtocolFile& f, const fs::path& file) {
  const std::string name = file.string();
  const fs::path dir = file.parent_path();
  Protocol p;
  p.file = file;
  std::map<std::string, SweepSpec> specs;  // stage -> its sweep
  for (std::size_t i = 0; i < f.stages.size(); ++i) {
    SweepSpec spec;
    ProtocolStage st = CheckStage(f.stages[i], {name, Indexed("stages", i), f.stages[i].lines}, dir, p, &spec);
    specs.emplace(st.name, std::move(spec));
    p.stages.push_back(std::move(st));
  }
  for (std::size_t i = 0; i < f.unknowns.size(); ++i)
    p.unknowns.push_back(CheckUnknown(f.unknowns[i], {name, Indexed("unknowns", i), f.unknowns[i].lines}, p, specs));
  for (std::size_t i = 0; i < f.claims.size(); ++i)
    p.claims.push_back(CheckClaim(f.claims[i], {name, Indexed("claims", i), f.claims[i].lines}, p, specs));
  if (f.calibration)
    p.calibration = CheckCalibration(*f.calibration, {name, "calibration", f.calibration->lines}, dir, p, specs);
  for (const ProtocolStage& st : p.stages)
    if (st.calibrated &&
        (!p.calibration || std::find(p.calibration->applies_to.begin(), p.calibration->applies_to.end(),
                                     st.name) == p.calibration->applies_to.end()))
      throw InputError({name, st.line}, Quoted("stages." + st.name + ".calibrated"), "true",
                       "but the calibration does not apply to it",
                       "calibrated: true exactly for the stages in calibration.applies_to");
  for (const ProtocolClaim& cl : p.claims)
    if (cl.role == ClaimRole::kCalibration && !p.calibration)
      throw InputError({name, cl.line}, Quoted("claims." + cl.id + ".role"), "calibration",
                       "but the protocol has no calibration", "a 'calibration' section naming it as a target");
  return p;
}

std::string ScenarioValueText(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return WholeNumberText(v);
  return io::NumberText(v);
}

std::vector<UnknownCase> BandCases(const ProtocolUnknown& u) {
  std::vector<UnknownCase> cases;
  if (u.values.empty()) {
    cases.push_back({u.name + ".low", ScenarioValueText(u.low)});
    cases.push_back({u.name + ".high", ScenarioValueText(u.high)});
  }
  for (const std::string& v : u.values)
    if (v != u.nominal_text) cases.push_back({u.name + "." + v, v});
  return cases;
}

}  // namespace refshape::experiments
