// LoadProtocol (protocol.h): the reproduction protocol read strictly. Every check names the file,
// the line, the key, the value and what is allowed; the stages' sweep files are loaded with the
// sweep loader so that a claim's axes and values are checked against what will actually run.
#include "refshape/experiments/reproduce/protocol.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <map>
#include <set>

#include "refshape/io/input_error.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/schema.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;
using io::InputLocation;
using io::NodeLine;
using io::NodeText;
using io::YamlMap;

const char* ClaimRoleName(ClaimRole r) {
  switch (r) {
    case ClaimRole::kCalibration: return "calibration";
    case ClaimRole::kPrediction: return "prediction";
    case ClaimRole::kTrend: return "trend";
    case ClaimRole::kBehaviour: return "behaviour";
  }
  return "?";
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

// A name of the protocol: letters, digits, '_' (and `extra` characters).
bool IsName(const std::string& s, const std::string& extra = "") {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || extra.find(c) != std::string::npos))
      return false;
  return true;
}

std::string Quoted(const std::string& key) { return "key '" + key + "'"; }

// Where m[key] is, or (an absent key) the line of the entry that lacks it.
InputLocation At(const YamlMap& m, const std::string& key, int entry_line) {
  const int line = m.LineOf(key);
  return {m.file(), line > 0 ? line : entry_line};
}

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

// A list of names (a YAML sequence of scalars) at m[key]; `required` refuses absent or empty.
std::vector<std::string> NameList(YamlMap& m, const std::string& key, int entry_line, bool required,
                                  const std::string& allowed, const std::string& extra = "") {
  std::vector<std::string> names;
  if (!m.Has(key)) {
    if (required) throw InputError(At(m, key, entry_line), Quoted(m.KeyPath(key)), "", "is missing", allowed);
    return names;
  }
  const YAML::Node n = m.Raw(key);
  if (!n.IsSequence() || (required && n.size() == 0))
    throw InputError(m.Where(key), Quoted(m.KeyPath(key)), NodeText(n), "is not a non-empty list", allowed);
  for (const YAML::Node& v : n) {
    if (!v.IsScalar() || !IsName(v.Scalar(), extra))
      throw InputError({m.file(), NodeLine(v)}, Quoted(m.KeyPath(key)), NodeText(v), "is not a name", allowed);
    names.push_back(v.Scalar());
  }
  return names;
}

// A mapping of key paths to numbers at m[key] (`where`, `point`), in file order, with the line of
// each key.
std::vector<std::pair<KeyValue, int>> KeyNumbers(YamlMap& m, const std::string& key) {
  std::vector<std::pair<KeyValue, int>> out;
  if (!m.Has(key)) return out;
  const YAML::Node n = m.Raw(key);
  if (n.IsNull()) return out;
  if (!n.IsMap())
    throw InputError(m.Where(key), Quoted(m.KeyPath(key)), NodeText(n), "is not a mapping",
                     "axis key paths with values, e.g. {trajectory.contact_velocity: 0.1}");
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string k = it->first.Scalar();
    const std::string path = m.KeyPath(key) + "." + k;
    const double v = YamlMap::ScalarNumber(it->second, {m.file(), NodeLine(it->second)}, path, io::Range::Any());
    out.push_back({{k, v}, NodeLine(it->first)});
  }
  return out;
}

// Each entry of `kv` fixes an axis of `spec` at one of its values.
void CheckOnAxes(const std::vector<std::pair<KeyValue, int>>& kv, const SweepSpec& spec,
                 const std::string& file, const std::string& path, const std::string& stage) {
  for (const auto& [entry, line] : kv) {
    const SweepAxis* axis = FindAxis(spec, entry.first);
    if (!axis)
      throw InputError({file, line}, Quoted(path + "." + entry.first), entry.first,
                       "is not an axis of stage '" + stage + "' (" + spec.file.string() + ")",
                       "one of its axes: " + AxisKeys(spec));
    if (FindAxisValue(*axis, entry.second) < 0)
      throw InputError({file, line}, Quoted(path + "." + entry.first), io::FormatNumber(entry.second),
                       "is not a value stage '" + stage + "' runs", AxisValues(*axis));
  }
}

// Numbers at m[key] that must each be a value of `axis`.
std::vector<double> AxisNumberList(YamlMap& m, const std::string& key, const SweepAxis& axis,
                                   const std::string& stage, int entry_line) {
  if (!m.Has(key))
    throw InputError(At(m, key, entry_line), Quoted(m.KeyPath(key)), "", "is missing", AxisValues(axis));
  const YAML::Node n = m.Raw(key);
  if (!n.IsSequence() || n.size() == 0)
    throw InputError(m.Where(key), Quoted(m.KeyPath(key)), NodeText(n), "is not a non-empty list",
                     AxisValues(axis));
  std::vector<double> out;
  for (const YAML::Node& v : n) {
    const InputLocation at{m.file(), NodeLine(v)};
    const double x = YamlMap::ScalarNumber(v, at, m.KeyPath(key), io::Range::Any());
    if (FindAxisValue(axis, x) < 0)
      throw InputError(at, Quoted(m.KeyPath(key)), io::FormatNumber(x),
                       "is not a value stage '" + stage + "' runs", AxisValues(axis));
    out.push_back(x);
  }
  return out;
}

fs::path SweepFile(YamlMap& m, const fs::path& dir, int entry_line) {
  const std::string given = m.String("sweep", "");
  if (given.empty())
    throw InputError(At(m, "sweep", entry_line), Quoted(m.KeyPath("sweep")), "", m.LineOf("sweep") ? "is empty" : "is missing",
                     "a sweep file, relative to the protocol");
  fs::path p = fs::path(given).is_absolute() ? fs::path(given) : dir / given;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw InputError(m.Where("sweep"), Quoted(m.KeyPath("sweep")), given, "does not name an existing file",
                     "a sweep file, relative to the protocol");
  return fs::absolute(p).lexically_normal();
}

YAML::Node Sequence(YamlMap& m, const std::string& key, bool required, const std::string& allowed) {
  if (!m.Has(key)) {
    if (required) throw InputError(m.Where(key), Quoted(key), "", "is missing", allowed);
    return YAML::Node(YAML::NodeType::Sequence);
  }
  const YAML::Node n = m.Raw(key);
  if (!n.IsSequence() || (required && n.size() == 0))
    throw InputError(m.Where(key), Quoted(key), NodeText(n), "is not a non-empty list", allowed);
  return n;
}

}  // namespace

namespace {

// A categorical unknown: `values: [..]` (names or numbers as written, each once) with `nominal:` one of
// them (the scenario's value), and no low/high; the band runs every other value.
void ReadUnknownValues(YamlMap& u, ProtocolUnknown* un) {
  const std::string allowed = "a list of at least two values (letters, digits, '_', '-', '.'), the nominal among them";
  un->values = NameList(u, "values", un->line, true, allowed, "-.");
  for (std::size_t i = 0; i < un->values.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (un->values[i] == un->values[k])
        throw InputError(u.Where("values"), Quoted(u.KeyPath("values[" + std::to_string(i) + "]")), un->values[i],
                         "is also values[" + std::to_string(k) + "]", "each value once");
  for (const char* end : {"low", "high"})
    if (u.Has(end))
      throw InputError(u.Where(end), Quoted(u.KeyPath(end)), NodeText(u.Raw(end)), "is given with 'values'",
                       "either low and high (a numeric range) or values (a list), not both");
  const YAML::Node nominal = u.Raw("nominal");
  if (!nominal.IsDefined())
    throw InputError(At(u, "nominal", un->line), Quoted(u.KeyPath("nominal")), "", "is missing",
                     "the scenario's value, one of the values");
  const std::string text = NodeText(nominal);
  if (!nominal.IsScalar() ||
      std::find(un->values.begin(), un->values.end(), text) == un->values.end()) {
    std::string list;
    for (const std::string& v : un->values) list += (list.empty() ? "" : ", ") + v;
    throw InputError(u.Where("nominal"), Quoted(u.KeyPath("nominal")), text, "is not one of the values",
                     "the scenario's value, one of " + list);
  }
  if (un->values.size() < 2)
    throw InputError(u.Where("values"), Quoted(u.KeyPath("values")), NodeText(u.Raw("values")),
                     "has no value besides the nominal", allowed);
  un->nominal_text = text;
  for (const std::string& v : un->values)
    if (un->name.size() + 1 + v.size() > 64)
      throw InputError(u.Where("values"), Quoted(u.KeyPath("values")), v, "makes a band case name longer than 64 characters",
                       "shorter values (the case is named NAME.VALUE)");
}

}  // namespace

Protocol LoadProtocol(const fs::path& file) {
  const YAML::Node root = io::LoadYamlFile(file);
  const std::string name = file.string();
  const fs::path dir = file.parent_path();
  YamlMap m(root, name, "");
  Protocol p;
  p.file = file;
  std::map<std::string, SweepSpec> specs;  // stage -> its sweep

  // ---- stages
  const YAML::Node stages = Sequence(m, "stages", true, "a list of {name, sweep, ...}");
  for (std::size_t i = 0; i < stages.size(); ++i) {
    YamlMap s(stages[i], name, "stages[" + std::to_string(i) + "]");
    ProtocolStage st;
    st.line = NodeLine(stages[i]);
    st.name = s.String("name", "");
    if (!IsName(st.name))
      throw InputError(At(s, "name", st.line), Quoted(s.KeyPath("name")), st.name, "is not a stage name",
                       "letters, digits and '_' (the stage's folder name)");
    if (st.name == "stages" || st.name == "calibration" || p.FindStage(st.name))
      throw InputError(s.Where("name"), Quoted(s.KeyPath("name")), st.name,
                       p.FindStage(st.name) ? "is given twice" : "is a name reproduce uses itself",
                       "a stage name used once, not 'stages' or 'calibration'");
    st.sweep = SweepFile(s, dir, st.line);
    SweepSpec spec = LoadSweepSpec(st.sweep);
    if (!spec.cases.empty() || spec.replicates != 1)
      throw InputError(s.Where("sweep"), Quoted(s.KeyPath("sweep")), st.sweep.string(),
                       "has its own cases or replicates",
                       "a sweep file without 'cases' and 'replicates' (the protocol sets them: "
                       "replicates, band)");
    st.replicates = s.Integer("replicates", 1, 1, kMaxReplicates);
    st.full_replicates = s.Integer("full_replicates", st.replicates, 1, kMaxReplicates);
    if (st.full_replicates < st.replicates)
      throw InputError(s.Where("full_replicates"), Quoted(s.KeyPath("full_replicates")),
                       std::to_string(st.full_replicates), "is less than replicates",
                       "a whole number >= replicates (" + std::to_string(st.replicates) + ")");
    st.calibrated = s.Boolean("calibrated", false);
    if (s.Has("band")) {
      st.band = true;
      const YAML::Node band = s.Raw("band");
      if (!band.IsNull() && !band.IsMap())
        throw InputError(s.Where("band"), Quoted(s.KeyPath("band")), NodeText(band), "is not a mapping",
                         "axis key paths with the values the default band runs, or {} (every point)");
      if (band.IsMap() && band.size() > 0 && spec.mode != SweepMode::kGrid)
        throw InputError(s.Where("band"), Quoted(s.KeyPath("band")), NodeText(band),
                         "restricts the axes of a zip sweep", "{} (every point) for a zip sweep");
      YamlMap b(band, name, s.KeyPath("band"));
      for (auto it = band.begin(); band.IsMap() && it != band.end(); ++it) {
        const std::string key = it->first.Scalar();
        const SweepAxis* axis = FindAxis(spec, key);
        if (!axis)
          throw InputError({name, NodeLine(it->first)}, Quoted(b.KeyPath(key)), key,
                           "is not an axis of stage '" + st.name + "'", "one of its axes: " + AxisKeys(spec));
        st.band_axes.emplace_back(key, AxisNumberList(b, key, *axis, st.name, st.line));
      }
      b.Finish();
    }
    s.Finish();
    specs.emplace(st.name, std::move(spec));
    p.stages.push_back(std::move(st));
  }

  // ---- unknowns
  const YAML::Node unknowns = Sequence(m, "unknowns", false, "a list of {name, key, nominal, low, high, stages, source}");
  for (std::size_t i = 0; i < unknowns.size(); ++i) {
    YamlMap u(unknowns[i], name, "unknowns[" + std::to_string(i) + "]");
    ProtocolUnknown un;
    un.line = NodeLine(unknowns[i]);
    un.name = u.String("name", "");
    if (!IsName(un.name))
      throw InputError(At(u, "name", un.line), Quoted(u.KeyPath("name")), un.name, "is not an unknown's name",
                       "letters, digits and '_'");
    for (const ProtocolUnknown& o : p.unknowns)
      if (o.name == un.name)
        throw InputError(u.Where("name"), Quoted(u.KeyPath("name")), un.name,
                         "is given twice (line " + std::to_string(o.line) + ")", "each unknown once");
    un.key = u.String("key", "");
    if (!IsName(un.key, "."))
      throw InputError(At(u, "key", un.line), Quoted(u.KeyPath("key")), un.key, "is not a key path",
                       "a scenario key path such as sensor.delay");
    if (u.Has("values")) {
      ReadUnknownValues(u, &un);
    } else {
    un.nominal = u.RequiredNumber("nominal", io::Range::Any());
    un.low = u.RequiredNumber("low", io::Range::Any());
    un.high = u.RequiredNumber("high", io::Range::Any());
    if (un.low > un.nominal)
      throw InputError(u.Where("low"), Quoted(u.KeyPath("low")), io::FormatNumber(un.low),
                       "is above the nominal " + io::FormatNumber(un.nominal),
                       "low <= nominal <= high");
    if (un.high < un.nominal)
      throw InputError(u.Where("high"), Quoted(u.KeyPath("high")), io::FormatNumber(un.high),
                       "is below the nominal " + io::FormatNumber(un.nominal),
                       "low <= nominal <= high");
    if (un.low == un.high)
      throw InputError(u.Where("high"), Quoted(u.KeyPath("high")), io::FormatNumber(un.high),
                       "equals low", "a range: low < high");
    }
    if (u.Has("with")) {
      const YAML::Node with = u.Raw("with");
      if (!with.IsMap())
        throw InputError(u.Where("with"), Quoted(u.KeyPath("with")), NodeText(with), "is not a mapping",
                         "key paths with values, e.g. {hand.fingers: compliant}");
      for (auto it = with.begin(); it != with.end(); ++it) {
        const std::string key = it->first.Scalar();
        if (!IsName(key, ".") || key == un.key)
          throw InputError({name, NodeLine(it->first)}, Quoted(u.KeyPath("with")), key,
                           key == un.key ? "is the unknown's own key" : "is not a key path",
                           "other scenario key paths with values");
        if (!it->second.IsScalar() && !it->second.IsSequence())
          throw InputError({name, NodeLine(it->second)}, Quoted(u.KeyPath("with." + key)), NodeText(it->second),
                           "is not a value", "a YAML value");
        un.with.push_back({key, NodeText(it->second)});
      }
    }
    un.stages = NameList(u, "stages", un.line, true, "a non-empty list of the protocol's stage names");
    for (const std::string& sn : un.stages) {
      if (!p.FindStage(sn))
        throw InputError(u.Where("stages"), Quoted(u.KeyPath("stages")), sn, "is not a stage of the protocol",
                         "the names under 'stages'");
      // A band case sets the unknown's keys: an axis of the stage cannot also vary them.
      const SweepSpec& spec = specs.at(sn);
      for (const std::string& k : [&] {
             std::vector<std::string> ks{un.key};
             for (const io::Override& o : un.with) ks.push_back(o.path);
             return ks;
           }())
        if (FindAxis(spec, k))
          throw InputError(u.Where("stages"), Quoted(u.KeyPath("stages")), sn,
                           "sweeps '" + k + "', which this unknown sets",
                           "stages that do not sweep the unknown's keys");
    }
    un.in_default = u.Boolean("in_default", true);
    un.source = u.String("source", "");
    if (un.source.empty())
      throw InputError(At(u, "source", un.line), Quoted(u.KeyPath("source")), "", u.LineOf("source") ? "is empty" : "is missing",
                       "why this range (docs/models.md, a datasheet, an estimate)");
    u.Finish();
    p.unknowns.push_back(std::move(un));
  }

  // ---- claims
  const YAML::Node claims = Sequence(m, "claims", true, "a list of {id, figure, claim, quantity, role, stage, ...}");
  for (std::size_t i = 0; i < claims.size(); ++i) {
    YamlMap c(claims[i], name, "claims[" + std::to_string(i) + "]");
    ProtocolClaim cl;
    cl.line = NodeLine(claims[i]);
    cl.id = c.String("id", "");
    if (!IsName(cl.id, ".-"))
      throw InputError(At(c, "id", cl.line), Quoted(c.KeyPath("id")), cl.id, "is not a claim id",
                       "letters, digits, '_', '.', '-'");
    if (const ProtocolClaim* o = p.FindClaim(cl.id))
      throw InputError(c.Where("id"), Quoted(c.KeyPath("id")), cl.id,
                       "is given twice (line " + std::to_string(o->line) + ")", "each claim id once");
    for (auto [field, key] : {std::pair{&cl.figure, "figure"}, {&cl.claim, "claim"}, {&cl.quantity, "quantity"}}) {
      *field = c.String(key, "");
      if (field->empty())
        throw InputError(At(c, key, cl.line), Quoted(c.KeyPath(key)), "", c.LineOf(key) ? "is empty" : "is missing", "text");
    }
    const std::string role = c.Choice("role", "", {"calibration", "prediction", "trend", "behaviour"});
    if (role.empty())
      throw InputError(At(c, "role", cl.line), Quoted(c.KeyPath("role")), "", "is missing",
                       "one of calibration, prediction, trend, behaviour");
    cl.role = role == "calibration" ? ClaimRole::kCalibration
              : role == "prediction" ? ClaimRole::kPrediction
              : role == "trend"      ? ClaimRole::kTrend : ClaimRole::kBehaviour;
    cl.stage = c.String("stage", "");
    if (!p.FindStage(cl.stage)) {
      std::string names;
      for (const ProtocolStage& s : p.stages) names += (names.empty() ? "" : ", ") + s.name;
      throw InputError(At(c, "stage", cl.line), Quoted(c.KeyPath("stage")), cl.stage, "is not a stage of the protocol",
                       "one of " + names);
    }
    const SweepSpec& spec = specs.at(cl.stage);
    const std::vector<std::pair<KeyValue, int>> where = KeyNumbers(c, "where");
    CheckOnAxes(where, spec, name, c.KeyPath("where"), cl.stage);
    for (const auto& [kv, line] : where) cl.where.push_back(kv);
    const bool value_claim = cl.role == ClaimRole::kCalibration || cl.role == ClaimRole::kPrediction;
    if (cl.role == ClaimRole::kBehaviour) {
      // Judged by the bounds of its readings over every run at its point(s): no paper number, no
      // tolerance, no trend test; `where` may leave axes free (every value of them is judged).
      for (const char* key : {"paper", "tolerance", "trend", "pareto"})
        if (c.Has(key))
          throw InputError(c.Where(key), Quoted(c.KeyPath(key)), NodeText(c.Raw(key)), "is given for a behaviour claim",
                           "no paper number, tolerance, trend or pareto for role behaviour (each reading has "
                           "at_most and/or at_least)");
    } else if (value_claim) {
      if (!c.Has("paper") || !c.Has("tolerance"))
        throw InputError(At(c, c.Has("paper") ? "tolerance" : "paper", cl.line),
                         Quoted(c.KeyPath(c.Has("paper") ? "tolerance" : "paper")), "", "is missing",
                         "a " + role + " claim has the paper's number and a two-sided relative tolerance");
      cl.paper = c.RequiredNumber("paper", io::Range::Any());
      if (*cl.paper == 0)
        throw InputError(c.Where("paper"), Quoted(c.KeyPath("paper")), "0", "is zero",
                         "a non-zero number (errors are relative to it)");
      cl.tolerance = c.RequiredNumber("tolerance", io::Range::Positive());
      // A value is read at one point: every axis of the stage fixed.
      for (const SweepAxis& a : spec.axes) {
        bool fixed = false;
        for (const KeyValue& kv : cl.where) fixed = fixed || kv.first == a.key;
        if (!fixed)
          throw InputError(At(c, "where", cl.line), Quoted(c.KeyPath("where")), NodeText(c.Raw("where")),
                           "does not fix axis '" + a.key + "' of stage '" + cl.stage + "'",
                           "a value for every axis of the stage: " + AxisKeys(spec));
      }
      if (c.Has("trend") || c.Has("pareto"))
        throw InputError(c.Where(c.Has("trend") ? "trend" : "pareto"),
                         Quoted(c.KeyPath(c.Has("trend") ? "trend" : "pareto")), "", "is given for a " + role + " claim",
                         "trend/pareto for role trend only");
    } else {
      if (c.Has("paper") || c.Has("tolerance"))
        throw InputError(c.Where(c.Has("paper") ? "paper" : "tolerance"),
                         Quoted(c.KeyPath(c.Has("paper") ? "paper" : "tolerance")),
                         NodeText(c.Raw(c.Has("paper") ? "paper" : "tolerance")), "is given for a trend claim",
                         "no paper number or tolerance for role trend (its test is 'trend' or 'pareto')");
      if (c.Has("trend") == c.Has("pareto"))
        throw InputError({name, cl.line}, Quoted(c.KeyPath("trend")), "",
                         c.Has("trend") ? "is given with 'pareto'" : "is missing",
                         "exactly one of 'trend' and 'pareto' for role trend");
      if (c.Has("trend")) {
        YamlMap t = c.Child("trend");
        TrendTest tt;
        tt.axis = t.String("axis", "");
        const SweepAxis* axis = FindAxis(spec, tt.axis);
        if (!axis)
          throw InputError(At(t, "axis", cl.line), Quoted(t.KeyPath("axis")), tt.axis,
                           "is not an axis of stage '" + cl.stage + "'", "one of its axes: " + AxisKeys(spec));
        for (const KeyValue& kv : cl.where)
          if (kv.first == tt.axis)
            throw InputError(c.Where("where"), Quoted(c.KeyPath("where." + tt.axis)), io::FormatNumber(kv.second),
                             "fixes the trend's axis", "the other axes of the stage");
        tt.low_end = AxisNumberList(t, "low_end", *axis, cl.stage, cl.line);
        tt.plateau = AxisNumberList(t, "plateau", *axis, cl.stage, cl.line);
        tt.direction = t.Integer("direction", 0, -1, 1);
        if (tt.direction == 0)
          throw InputError(At(t, "direction", cl.line), Quoted(t.KeyPath("direction")), NodeText(t.Raw("direction")),
                           "is missing or zero", "1 (larger on the plateau) or -1 (smaller)");
        tt.min_effect = t.Number("min_effect", 0.0, io::Range::NonNegative());
        t.Finish();
        cl.trend = std::move(tt);
      } else {
        YamlMap pt = c.Child("pareto");
        ParetoTest pa;
        const std::vector<std::pair<KeyValue, int>> point = KeyNumbers(pt, "point");
        if (point.empty())
          throw InputError(At(pt, "point", cl.line), Quoted(pt.KeyPath("point")), "", pt.LineOf("point") ? "is empty" : "is missing",
                           "the point's axis values, e.g. {strategy.shaper.k: 50}");
        CheckOnAxes(point, spec, name, pt.KeyPath("point"), cl.stage);
        for (const auto& [kv, line] : point) pa.point.push_back(kv);
        for (auto [field, key] : {std::pair{&pa.force_metric, "force_metric"}, {&pa.displacement_metric, "displacement_metric"}}) {
          *field = pt.String(key, "");
          if (!run_folder::FindMetric(*field))
            throw InputError(At(pt, key, cl.line), Quoted(pt.KeyPath(key)), *field, "is not a metric",
                             "a metric of run_folder/schema.h (a summary.csv column)");
        }
        pa.max_distance = pt.Number("max_distance", 0.1, io::Range::Positive());
        pt.Finish();
        cl.pareto = std::move(pa);
      }
    }
    const YAML::Node readings = c.Raw("readings");
    if (!readings.IsSequence() || readings.size() == 0)
      throw InputError(At(c, "readings", cl.line), Quoted(c.KeyPath("readings")), NodeText(readings),
                       readings.IsDefined() ? "is not a non-empty list" : "is missing",
                       "a list of {metric, primary, argument, magnitude}, exactly one primary");
    int primaries = 0;
    for (std::size_t r = 0; r < readings.size(); ++r) {
      YamlMap rm(readings[r], name, c.KeyPath("readings") + "[" + std::to_string(r) + "]");
      Reading rd;
      rd.metric = rm.String("metric", "");
      if (!run_folder::FindMetric(rd.metric))
        throw InputError(At(rm, "metric", NodeLine(readings[r])), Quoted(rm.KeyPath("metric")), rd.metric, "is not a metric",
                         "a metric of run_folder/schema.h (a summary.csv column)");
      rd.primary = rm.Boolean("primary", false);
      rd.argument = rm.String("argument", "");
      rd.magnitude = rm.Boolean("magnitude", false);
      for (auto [bound, key] : {std::pair{&rd.at_most, "at_most"}, {&rd.at_least, "at_least"}}) {
        if (!rm.Has(key)) continue;
        if (cl.role != ClaimRole::kBehaviour)
          throw InputError(rm.Where(key), Quoted(rm.KeyPath(key)), NodeText(rm.Raw(key)),
                           "is given for a " + role + " claim", "at_most / at_least for role behaviour only");
        *bound = rm.RequiredNumber(key, io::Range::Any());
      }
      if (cl.role == ClaimRole::kBehaviour && !rd.at_most && !rd.at_least)
        throw InputError(At(rm, "metric", NodeLine(readings[r])), Quoted(rm.KeyPath("at_most")), "", "is missing",
                         "a bound for every reading of a behaviour claim: at_most and/or at_least (the metric's "
                         "SI unit)");
      if (rd.at_most && rd.at_least && *rd.at_least > *rd.at_most)
        throw InputError(rm.Where("at_least"), Quoted(rm.KeyPath("at_least")), io::FormatNumber(*rd.at_least),
                         "is above at_most " + io::FormatNumber(*rd.at_most), "at_least <= at_most");
      if (rd.primary) {
        if (++primaries > 1)
          throw InputError(rm.Where("primary"), Quoted(rm.KeyPath("primary")), "true",
                           "is a second primary reading", "exactly one primary reading per claim");
        if (rd.argument.empty())
          throw InputError(At(rm, "argument", NodeLine(readings[r])), Quoted(rm.KeyPath("argument")), "", rm.LineOf("argument") ? "is empty" : "is missing",
                           "the primary reading's argument from the paper's words");
      }
      rm.Finish();
      cl.readings.push_back(std::move(rd));
    }
    if (primaries == 0)
      throw InputError(c.Where("readings"), Quoted(c.KeyPath("readings")), "", "has no primary reading",
                       "exactly one reading with primary: true");
    c.Finish();
    p.claims.push_back(std::move(cl));
  }

  // ---- calibration (after the claims: its targets are claim ids)
  if (m.Has("calibration")) {
    YamlMap cm = m.Child("calibration");
    ProtocolCalibration cal;
    cal.line = m.LineOf("calibration");
    cal.sweep = SweepFile(cm, dir, cal.line);
    const SweepSpec spec = LoadSweepSpec(cal.sweep);
    if (!spec.cases.empty() || spec.replicates != 1)
      throw InputError(cm.Where("sweep"), Quoted(cm.KeyPath("sweep")), cal.sweep.string(),
                       "has cases or replicates", "a grid of the parameters (axes only; one run per point)");
    for (const SweepAxis& a : spec.axes)
      for (const std::string& v : a.values)
        if (!io::ParseFiniteNumber(v))
          throw InputError({cal.sweep.string(), a.line}, Quoted("axes." + a.key), v, "is not a number",
                           "numeric parameter values (the chosen ones are set in the calibrated stages)");
    cal.targets = NameList(cm, "targets", cal.line, true, "the ids of the claims with role calibration", ".-");
    for (const std::string& t : cal.targets) {
      const ProtocolClaim* cl = p.FindClaim(t);
      if (!cl || cl->role != ClaimRole::kCalibration)
        throw InputError(cm.Where("targets"), Quoted(cm.KeyPath("targets")), t,
                         cl ? "is a claim whose role is not calibration" : "is not a claim of the protocol",
                         "the ids of the claims with role calibration");
    }
    for (const ProtocolClaim& cl : p.claims)
      if (cl.role == ClaimRole::kCalibration &&
          std::find(cal.targets.begin(), cal.targets.end(), cl.id) == cal.targets.end())
        throw InputError(cm.Where("targets"), Quoted(cm.KeyPath("targets")), NodeText(cm.Raw("targets")),
                         "leaves out calibration claim '" + cl.id + "' (line " + std::to_string(cl.line) + ")",
                         "every claim with role calibration");
    cal.objective = cm.Choice("objective", "sum_sq_log_error", {"sum_sq_log_error"});
    if (cm.Has("admissible")) {
      cal.admissible = NameList(cm, "admissible", cal.line, false, "the ids of claims with role behaviour", ".-");
      for (const std::string& t : cal.admissible) {
        const ProtocolClaim* cl = p.FindClaim(t);
        if (!cl || cl->role != ClaimRole::kBehaviour)
          throw InputError(cm.Where("admissible"), Quoted(cm.KeyPath("admissible")), t,
                           cl ? "is a claim whose role is not behaviour" : "is not a claim of the protocol",
                           "the ids of claims with role behaviour");
      }
    }
    cal.applies_to = NameList(cm, "applies_to", cal.line, true, "the names of the calibrated stages");
    for (const std::string& sn : cal.applies_to) {
      const ProtocolStage* st = p.FindStage(sn);
      if (!st || !st->calibrated)
        throw InputError(cm.Where("applies_to"), Quoted(cm.KeyPath("applies_to")), sn,
                         st ? "is a stage without 'calibrated: true'" : "is not a stage of the protocol",
                         "the stages with calibrated: true");
      // The chosen values go into the stage's `set`: the stage may not sweep or set them itself.
      const SweepSpec& ss = specs.at(sn);
      for (const SweepAxis& a : spec.axes) {
        bool taken = FindAxis(ss, a.key) != nullptr;
        for (const io::Override& o : ss.set) taken = taken || o.path == a.key;
        if (taken)
          throw InputError(cm.Where("applies_to"), Quoted(cm.KeyPath("applies_to")), sn,
                           "sweeps or sets '" + a.key + "', a calibration parameter",
                           "stages that leave the calibration's parameters to it");
      }
    }
    // A parameter the calibration fits is not a declared unknown of a stage that takes its value
    // (the band would replace the fitted value, and the unknown's nominal would not be what ran).
    for (const ProtocolUnknown& u : p.unknowns)
      for (const SweepAxis& a : spec.axes)
        for (const std::string& sn : u.stages)
          if (a.key == u.key && std::find(cal.applies_to.begin(), cal.applies_to.end(), sn) != cal.applies_to.end())
            throw InputError({name, u.line}, Quoted("unknowns." + u.name + ".key"), u.key,
                             "is a parameter the calibration fits for stage '" + sn + "'",
                             "an unknown the calibration does not fit, or a stage it does not apply to");
    cm.Finish();
    p.calibration = std::move(cal);
  }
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
  m.Finish();
  return p;
}

std::string ScenarioValueText(double v) {
  char buf[40];
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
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
