#include "refshape/experiments/analysis/plot.h"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <type_traits>

#include <yaml-cpp/yaml.h>

#include "refshape/experiments/analysis/plot_python.h"
#include "refshape/experiments/analysis/run_set.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/io/key_range_lister.h"
#include "refshape/io/output_path.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/schema.h"
#include "refshape/sim/scenario.h"

#include <Eigen/Geometry>

namespace refshape::experiments {
namespace fs = std::filesystem;

namespace {

using io::InputError;

// ---- JSON text (the spec for scripts/refshape_plot.py)

std::string Str(const std::string& s) { return run_folder::JsonString(s); }

std::string Num(double v) { return std::isfinite(v) ? ShortestNumberText(v) : "null"; }

std::string StrList(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Str(v[i]);
  return out + "]";
}

std::string NumList(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Num(v[i]);
  return out + "]";
}

std::string Join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// "name [unit]", without brackets for a dimensionless or unknown unit.
std::string AxisLabel(const std::string& name, const std::string& unit) {
  return unit.empty() || unit == "1" ? name : name + " [" + unit + "]";
}

// The unit of a scenario key as its range declares it ("m/s" for trajectory.contact_velocity,
// "N*s/m" for strategy.shaper.k, "" for a dimensionless one or a key that is not a number), with
// `*` written as the middle dot.
std::string ScenarioKeyUnit(const std::string& key) {
  static const std::map<std::string, std::string> units = [] {
    // Every number key with the unit its range declares (key_range_lister.h): the units of a
    // sweep's axes, from the one place each key is declared.
    std::map<std::string, std::string> out;
    sim::Scenario s;
    io::ListKeyRanges(s, [&](const std::string& key, const io::Range& r, bool) { out[key] = std::string(r.unit); });
    return out;
  }();
  const auto it = units.find(key);
  if (it == units.end()) return {};
  std::string u;
  for (char c : it->second) u += c == '*' ? std::string("\xc2\xb7") : std::string(1, c);
  return u;
}

// The label of a sweep axis: "trajectory.contact_velocity [m/s]"; `case` as it is.
std::string KeyAxisLabel(const std::string& key) { return AxisLabel(key, ScenarioKeyUnit(key)); }

// The schema's label and unit (schema.h): the same words as reproduce's figures and report.md.
std::string MetricLabel(const std::string& metric) { return run_folder::MetricLabel(metric); }

// The output file: .png or .svg, its folder created.
void CheckOut(const std::string& out) {
  if (out.empty()) throw InputError({}, "--out is required; allowed: a file name ending in .png or .svg");
  io::CheckOutputExtension("--out", out, {".png", ".svg"}, "a figure format refshape plot writes");
  std::error_code ec;
  if (fs::is_directory(out, ec))
    throw InputError({out, 0}, "is a folder; allowed: a file name ending in .png or .svg");
  const fs::path parent = fs::path(out).parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec || !fs::is_directory(parent))
      throw InputError({parent.string(), 0}, "cannot be created (" +
                                                 (ec ? ec.message() : std::string("not a folder")) +
                                                 "); allowed: a folder in a writable location");
  }
}

// ---- traces of runs

struct Series {
  std::string name;
  std::vector<std::string> columns;
  bool norm = false;
};
struct Panel {
  std::string y_label;
  std::vector<Series> series;
};

const run_folder::Column* FindColumn(const std::vector<run_folder::Column>& columns, const std::string& name) {
  for (const run_folder::Column& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

// The vectors of a run: names V with V_x, V_y, V_z all columns, in column order.
std::vector<std::string> Vectors(const std::vector<run_folder::Column>& columns) {
  std::vector<std::string> out;
  for (const run_folder::Column& c : columns) {
    if (c.name.size() < 3 || c.name.compare(c.name.size() - 2, 2, "_x") != 0) continue;
    const std::string v = c.name.substr(0, c.name.size() - 2);
    if (FindColumn(columns, v + "_y") && FindColumn(columns, v + "_z")) out.push_back(v);
  }
  return out;
}

std::string AllowedQuantities(const std::vector<run_folder::Column>& columns) {
  std::vector<std::string> names;
  for (const run_folder::Column& c : columns) names.push_back(c.name);
  const std::vector<std::string> vectors = Vectors(columns);
  std::vector<std::string> norms;
  for (const std::string& v : vectors) norms.push_back(v + "_norm");
  return "a column of columns.json (" + Join(names) + "), a vector (" + Join(vectors) +
         ") or a vector's norm (" + Join(norms) + ")";
}

// The panels of one quantity: a column, each component of a vector (one panel each: components of
// a position differ by far more than they vary), or a vector's norm.
std::vector<Panel> ResolveQuantity(const std::string& q, const AnalysedRun& run) {
  const std::vector<run_folder::Column>& cols = run.columns;
  if (const run_folder::Column* c = FindColumn(cols, q)) return {{AxisLabel(q, c->unit), {{q, {q}, false}}}};
  const std::vector<std::string> vectors = Vectors(cols);
  auto is_vector = [&](const std::string& v) {
    return std::find(vectors.begin(), vectors.end(), v) != vectors.end();
  };
  const std::vector<std::string> axes = {q + "_x", q + "_y", q + "_z"};
  if (is_vector(q)) {
    std::vector<Panel> panels;
    for (const std::string& a : axes) panels.push_back({AxisLabel(a, FindColumn(cols, a)->unit), {{a, {a}, false}}});
    return panels;
  }
  if (q.size() > 5 && q.compare(q.size() - 5, 5, "_norm") == 0) {
    const std::string v = q.substr(0, q.size() - 5);
    if (is_vector(v)) {
      const std::string name = "|" + v + "|";
      return {{AxisLabel(name, FindColumn(cols, v + "_x")->unit), {{name, {v + "_x", v + "_y", v + "_z"}, true}}}};
    }
  }
  throw InputError({}, "--y", q, "is not a quantity of " + (run.dir / "timeseries.csv").string(),
                   AllowedQuantities(cols));
}

// ---- marks: first touch, detection and the obstacle's surface

// A metric of a run as a number (nullopt: absent or null).
std::optional<double> RunMetric(const AnalysedRun& run, const std::string& name) {
  for (const auto& [n, value] : run.metrics.values)
    if (n == name) return io::ParseFiniteNumber(value);
  return std::nullopt;
}

// A key of the flattened scenario ("" if absent).
std::string ScenarioValue(const AnalysedRun& run, const std::string& key) {
  for (const auto& [k, v] : run.scenario)
    if (k == key) return v;
  return {};
}

// "[a, b, c]" as three numbers (nullopt if it is not).
std::optional<Eigen::Vector3d> FlowVector3(const std::string& text) {
  if (text.size() < 2 || text.front() != '[' || text.back() != ']') return std::nullopt;
  Eigen::Vector3d v;
  std::size_t at = 1;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = text.find_first_of(i < 2 ? "," : "]", at);
    if (end == std::string::npos) return std::nullopt;
    const std::optional<double> x = io::ParseFiniteNumber(text.substr(at, end - at));
    if (!x) return std::nullopt;
    v[i] = *x;
    at = end + 1;
  }
  return v;
}

Eigen::Matrix3d RotationRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The obstacle's surface along world axis `a` (0, 1, 2) on the side the motion starts from, as an
// offset from the obstacle's origin (timeseries column obstacle_<a>): the box's face when the box is
// axis-aligned on that axis, the forearm capsule's skin across its axis (its radius) or at its end
// along it; nullopt when the surface is not a plane or a point along that axis (a tilted box or
// capsule), when the motion's start (trajectory.start) is within the obstacle's extent along that
// axis (it does not approach along it), or there is no obstacle.
std::optional<double> SurfaceOffset(const AnalysedRun& run, int a) {
  const std::string type = ScenarioValue(run, "obstacle.type");
  const std::optional<Eigen::Vector3d> start = FlowVector3(ScenarioValue(run, "trajectory.start"));
  const std::optional<Eigen::Vector3d> center = FlowVector3(ScenarioValue(run, "obstacle." + type + ".center"));
  const std::optional<Eigen::Vector3d> rpy = FlowVector3(ScenarioValue(run, "obstacle." + type + ".rpy"));
  if ((type != "box" && type != "forearm") || !start || !center || !rpy) return std::nullopt;
  const double gap = (*start)[a] - (*center)[a];
  const double side = gap >= 0 ? 1.0 : -1.0;
  const Eigen::Vector3d local = RotationRpy(*rpy).transpose().col(a);  // world axis a in the body frame
  constexpr double kAligned = 1e-6;
  std::optional<double> half;  // the obstacle's half extent along world axis a
  if (type == "box") {
    const std::optional<Eigen::Vector3d> size = FlowVector3(ScenarioValue(run, "obstacle.box.size"));
    for (int i = 0; size && i < 3; ++i)
      if (std::abs(std::abs(local[i]) - 1.0) < kAligned) half = (*size)[i] / 2;
  } else {
    const std::optional<double> radius = io::ParseFiniteNumber(ScenarioValue(run, "obstacle.forearm.radius"));
    const std::optional<double> length = io::ParseFiniteNumber(ScenarioValue(run, "obstacle.forearm.length"));
    if (radius && length && std::abs(local.z()) < kAligned) half = *radius;  // across the capsule's axis
    if (radius && length && std::abs(std::abs(local.z()) - 1.0) < kAligned) half = *length / 2;  // its end
  }
  // Only the axis the motion approaches along: one where the start lies beyond the obstacle (along
  // the others the face's edge says nothing about the touch).
  if (!half || std::abs(gap) <= *half) return std::nullopt;
  return side * *half;
}

// The surface of a panel: for a panel of one component of s, sn or sd, {column, offset}; else "null".
std::string SurfaceJson(const Panel& p, const AnalysedRun& run) {
  if (p.series.size() != 1 || p.series[0].norm || p.series[0].columns.size() != 1) return "null";
  const std::string& c = p.series[0].columns[0];
  const std::size_t us = c.rfind('_');
  if (us == std::string::npos || us + 2 != c.size()) return "null";
  const std::string vector = c.substr(0, us);
  const int a = c.back() - 'x';
  if ((vector != "s" && vector != "sn" && vector != "sd") || a < 0 || a > 2) return "null";
  const std::string column = std::string("obstacle_") + c.back();
  if (!FindColumn(run.columns, column)) return "null";
  const std::optional<double> offset = SurfaceOffset(run, a);
  return offset ? "{\"column\": " + Str(column) + ", \"offset\": " + Num(*offset) + "}" : "null";
}

std::string TracesSpec(const PlotOptions& o, std::string* summary) {
  for (const std::string& in : o.inputs)
    if (IsSweepFolder(in))
      throw InputError({in, 0}, "is a sweep folder; allowed: one SWEEP_DIR alone, or run folders");
  if (!o.hue.empty()) throw InputError({}, "--hue", o.hue, "is for a sweep folder", "--hue with one SWEEP_DIR");
  if (!o.where.empty())
    throw InputError({}, "--where", o.where[0], "is for a sweep folder", "--where with one SWEEP_DIR");
  if (o.x.size() > 1)
    throw InputError({}, "--x", o.x[1], "is given twice for run folders",
                     "one --x: t, t_since_contact or a column");
  std::vector<std::string> keys;
  const std::vector<AnalysedRun> runs = LoadRuns(o.inputs, &keys);
  // A run that recorded only its metrics has no time series to draw: refused (exit 2), not four
  // empty panels.
  for (const AnalysedRun& run : runs)
    for (const auto& [key, value] : run.scenario)
      if (key == "record.level" && value == "metrics")
        throw InputError({run.dir.string(), 0},
                         "recorded only its metrics (record.level: metrics in scenario.resolved.yaml): "
                         "there is no time series to plot; allowed: a run recorded with record.level: full "
                         "(refshape run " + (run.dir / "scenario.resolved.yaml").string() +
                             " --set record.level=full), or `refshape compare` for its metrics");
  const std::string x = o.x.empty() ? "t" : o.x[0];
  const std::vector<std::string> quantities =
      o.y.empty() ? std::vector<std::string>{"ft_norm", "s"} : o.y;

  // Every quantity in every run (the panels are those of the first).
  std::vector<Panel> panels;
  for (const std::string& q : quantities) {
    for (Panel& p : ResolveQuantity(q, runs[0])) panels.push_back(std::move(p));
    for (std::size_t i = 1; i < runs.size(); ++i) ResolveQuantity(q, runs[i]);
  }
  // The x axis: t, the time since the run's first contact, or a column.
  std::string x_column = x, x_label;
  std::vector<double> offsets(runs.size(), 0.0);
  if (x == "t_since_contact") {
    x_column = "t";
    x_label = "time since first contact [s]";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      double tc = NAN;
      for (const auto& [name, value] : runs[i].metrics.values)
        if (name == "t_contact") tc = io::ParseFiniteNumber(value).value_or(NAN);
      if (!std::isfinite(tc))
        throw InputError({(runs[i].dir / "metrics.json").string(), 0}, "--x", x,
                         "is undefined: the run has no contact (t_contact is null)",
                         "--x t, or runs that touch the obstacle");
      offsets[i] = tc;
    }
  } else {
    for (const AnalysedRun& r : runs) {
      const run_folder::Column* c = FindColumn(r.columns, x);
      if (!c) {
        std::vector<std::string> names = {"t_since_contact"};
        for (const run_folder::Column& col : r.columns) names.push_back(col.name);
        throw InputError({}, "--x", x, "is not a column of " + (r.dir / "timeseries.csv").string(),
                         "t (default), " + Join(names));
      }
      x_label = AxisLabel(x, c->unit);
    }
  }

  if (o.from && o.to && !(*o.from < *o.to))
    throw InputError({}, "--to", ShortestNumberText(*o.to), "is not after --from " + ShortestNumberText(*o.from),
                     "--from < --to");
  std::string spec = "{\n  \"kind\": \"traces\",\n  \"out\": " + Str(o.out) + ",\n  \"x_label\": " +
                     Str(x_label) + ",\n  \"x_from\": " + (o.from ? Num(*o.from) : "null") +
                     ",\n  \"x_to\": " + (o.to ? Num(*o.to) : "null") +
                     ",\n  \"marks\": " + (o.marks ? "true" : "false") + ",\n  \"panels\": [";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    spec += std::string(p ? "," : "") + "\n    {\"y_label\": " + Str(panels[p].y_label) + ", \"series\": [";
    for (std::size_t s = 0; s < panels[p].series.size(); ++s) {
      const Series& se = panels[p].series[s];
      spec += std::string(s ? ", " : "") + "{\"name\": " + Str(se.name) + ", \"columns\": " +
              StrList(se.columns) + ", \"norm\": " + (se.norm ? "true" : "false") + "}";
    }
    spec += "]}";
  }
  spec += "\n  ],\n  \"runs\": [";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    spec += std::string(i ? "," : "") + "\n    {\"label\": " + Str(runs[i].label) + ", \"csv\": " +
            Str((runs[i].dir / "timeseries.csv").string()) + ", \"x_column\": " + Str(x_column) +
            ", \"x_offset\": " + Num(offsets[i]);
    if (o.marks) {
      const std::optional<double> tc = RunMetric(runs[i], "t_contact"), td = RunMetric(runs[i], "t_detect");
      spec += ", \"t_contact\": " + (tc ? Num(*tc) : "null") + ", \"t_detect\": " + (td ? Num(*td) : "null") +
              ", \"surfaces\": [";
      for (std::size_t p = 0; p < panels.size(); ++p) spec += (p ? ", " : "") + SurfaceJson(panels[p], runs[i]);
      spec += "]";
    }
    spec += "}";
  }
  spec += "\n  ]\n}\n";
  if (summary)
    *summary = std::to_string(runs.size()) + (runs.size() == 1 ? " run, " : " runs, ") +
               std::to_string(panels.size()) + (panels.size() == 1 ? " panel" : " panels") +
               (keys.empty() ? std::string(", labelled by folder name")
                             : ", labelled by " + Join(keys)) +
               " -> " + o.out;
  return spec;
}

// ---- a metric of a sweep against its axes

struct SweepTable {
  io::CsvText csv;
  std::vector<std::string> keys;     // the axes (and `case`), as columns of summary.csv
  std::vector<std::string> metrics;  // every other column but index, run, status
  std::optional<io::CsvText> stats;  // summary_stats.csv (a sweep with replicates), if present
};

SweepTable ReadSweep(const fs::path& dir) {
  SweepTable t;
  t.csv = io::ReadCsvText(dir / "summary.csv");
  std::error_code stats_ec;
  if (fs::is_regular_file(dir / "summary_stats.csv", stats_ec)) t.stats = io::ReadCsvText(dir / "summary_stats.csv");
  const fs::path resolved = dir / "sweep.resolved.yaml";
  std::error_code ec;
  if (!fs::exists(resolved, ec))
    throw InputError({resolved.string(), 0}, "does not exist; allowed: a folder written by `refshape sweep`");
  const YAML::Node root = io::LoadYamlFile(resolved);
  const YAML::Node axes = root.IsMap() ? root["axes"] : YAML::Node();
  if (!axes || !axes.IsSequence())
    throw InputError({resolved.string(), 0}, "has no 'axes' list; allowed: as `refshape sweep` writes it");
  // An axis is {key, values} (refshape-sweep-2) or its key alone (refshape-sweep-1).
  for (const YAML::Node& a : axes) {
    const YAML::Node key = a.IsMap() ? a["key"] : a;
    if (key && key.IsScalar() && t.csv.Column(key.Scalar()) >= 0) t.keys.push_back(key.Scalar());
  }
  if (t.csv.Column("case") >= 0 && std::find(t.keys.begin(), t.keys.end(), "case") == t.keys.end())
    t.keys.push_back("case");
  // With replicates, `replicate` numbers the runs of a point (averaged like any rows of one point):
  // neither an axis nor a metric.
  const bool replicates = root.IsMap() && root["replicates"];
  for (const std::string& h : t.csv.header)
    if (h != "index" && h != "run" && h != "status" && !(replicates && h == "replicate") &&
        std::find(t.keys.begin(), t.keys.end(), h) == t.keys.end())
      t.metrics.push_back(h);
  return t;
}

// The distinct values of a column over `rows`, numeric ones in increasing order, others in order
// of first appearance; `numeric` says which.
std::vector<std::string> Levels(const SweepTable& t, const std::vector<std::size_t>& rows,
                                const std::string& key, bool* numeric) {
  std::vector<std::string> levels;
  for (std::size_t r : rows) {
    const std::string v = NormalizedValueText(t.csv.Text(r, key));
    if (std::find(levels.begin(), levels.end(), v) == levels.end()) levels.push_back(v);
  }
  *numeric = std::all_of(levels.begin(), levels.end(),
                         [](const std::string& v) { return io::ParseFiniteNumber(v).has_value(); });
  if (*numeric)
    std::sort(levels.begin(), levels.end(), [](const std::string& a, const std::string& b) {
      return *io::ParseFiniteNumber(a) < *io::ParseFiniteNumber(b);
    });
  return levels;
}

// Throws unless `key` is an axis of the sweep; `option` names the option that gave it.
void CheckAxis(const SweepTable& t, const std::string& csv_name, const char* option, const std::string& key) {
  if (std::find(t.keys.begin(), t.keys.end(), key) == t.keys.end())
    throw InputError({}, option, key, "is not an axis of " + csv_name, Join(t.keys));
}

// --x (one, or two for a heatmap), --hue and --y checked against the sweep's axes and metrics.
void CheckSweepOptions(const PlotOptions& o, const SweepTable& t, const std::string& csv_name) {
  if (o.x.empty())
    throw InputError({}, "--x is required for a sweep; allowed: " + Join(t.keys) +
                             " (twice for a heatmap)");
  if (o.x.size() > 2)
    throw InputError({}, "--x", o.x[2], "is a third --x", "one --x (lines) or two (a heatmap)");
  for (const std::string& k : o.x) CheckAxis(t, csv_name, "--x", k);
  if (o.x.size() == 2 && o.x[0] == o.x[1])
    throw InputError({}, "--x", o.x[1], "is given twice", "two different axes for a heatmap");
  if (!o.hue.empty()) {
    CheckAxis(t, csv_name, "--hue", o.hue);
    if (o.x.size() == 2)
      throw InputError({}, "--hue", o.hue, "is not used by a heatmap", "--hue with one --x");
    if (o.hue == o.x[0]) throw InputError({}, "--hue", o.hue, "is also --x", "another axis");
  }
  if (o.y.empty())
    throw InputError({}, "--y METRIC is required for a sweep; allowed: " + Join(t.metrics));
  for (const std::string& m : o.y)
    if (std::find(t.metrics.begin(), t.metrics.end(), m) == t.metrics.end())
      throw InputError({}, "--y", m, "is not a metric of " + csv_name, Join(t.metrics));
}

// The rows plotted: those with status ok that match every --where.
struct SweepRows {
  std::vector<std::size_t> rows;
  std::size_t not_ok = 0;          // rows left out for their status
  std::vector<std::string> fixed;  // the axes fixed by --where, in the order given
};

SweepRows OkRows(const SweepTable& t) {
  SweepRows s;
  for (std::size_t r = 0; r < t.csv.rows.size(); ++r) {
    if (t.csv.Text(r, "status") == "ok") {
      s.rows.push_back(r);
    } else {
      ++s.not_ok;
    }
  }
  return s;
}

// Keeps the rows where KEY equals VALUE; each --where must leave at least one row.
void ApplyWhere(const PlotOptions& o, const SweepTable& t, const std::string& csv_name, SweepRows* s) {
  for (const std::string& w : o.where) {
    const std::size_t eq = w.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError({}, "--where", w, "is not of the form KEY=VALUE", "an axis (" + Join(t.keys) + ")=a value");
    const std::string key = w.substr(0, eq);
    const std::string value = NormalizedValueText(w.substr(eq + 1));
    CheckAxis(t, csv_name, "--where", key);
    bool numeric = false;
    const std::vector<std::string> levels = Levels(t, s->rows, key, &numeric);
    std::vector<std::size_t> kept;
    for (std::size_t r : s->rows)
      if (NormalizedValueText(t.csv.Text(r, key)) == value) kept.push_back(r);
    if (kept.empty())
      throw InputError({}, "--where", w, "matches no ok row of " + csv_name, key + "=" + Join(levels, ", " + key + "="));
    s->rows = std::move(kept);
    s->fixed.push_back(key);
  }
  if (s->rows.empty())
    throw InputError({csv_name, 0}, "has no ok row to plot (" + std::to_string(s->not_ok) +
                                        " not ok); allowed: a sweep with finished runs");
}

// Every axis not shown must be constant in the rows plotted: a line through points that differ in
// an axis not shown would mix them.
void CheckHiddenAxesConstant(const PlotOptions& o, const SweepTable& t, const std::string& csv_name,
                             const std::vector<std::size_t>& rows) {
  for (const std::string& k : t.keys) {
    if (std::find(o.x.begin(), o.x.end(), k) != o.x.end() || k == o.hue) continue;
    bool numeric = false;
    const std::vector<std::string> levels = Levels(t, rows, k, &numeric);
    if (levels.size() > 1)
      throw InputError({}, "axis '" + k + "' of " + csv_name + " takes " + std::to_string(levels.size()) +
                               " values (" + Join(levels) + ") in the rows plotted; allowed: show it (" +
                               (o.x.size() == 1 ? "--hue " + k + " or a second --x " + k
                                                : std::string("one --x and --hue ") + k) +
                               ") or fix it (--where " + k + "=" + levels[0] + ")");
  }
}

// The grid of a sweep plot: x levels (the first --x) by z levels (the second --x or --hue; one
// empty level if neither), over the rows plotted.
struct SweepGrid {
  const SweepTable* t = nullptr;
  const std::vector<std::size_t>* rows = nullptr;
  std::string x;       // the first --x
  std::string second;  // the second --x, or --hue, or empty
  std::vector<std::string> xs, zs;
  bool x_numeric = false;
  std::vector<double> x_positions;       // the x levels as numbers, or their indices
  std::vector<std::string> short_names;  // ShortKeyNames of the table's keys
  std::string title;                     // the axes fixed by --where, with their values

  const std::string& ShortName(const std::string& key) const {
    return short_names[static_cast<std::size_t>(std::find(t->keys.begin(), t->keys.end(), key) - t->keys.begin())];
  }
};

SweepGrid MakeSweepGrid(const PlotOptions& o, const SweepTable& t, const SweepRows& s) {
  SweepGrid g;
  g.t = &t;
  g.rows = &s.rows;
  g.x = o.x[0];
  bool z_numeric = false;
  g.xs = Levels(t, s.rows, g.x, &g.x_numeric);
  g.second = o.x.size() == 2 ? o.x[1] : o.hue;
  g.zs = g.second.empty() ? std::vector<std::string>{""} : Levels(t, s.rows, g.second, &z_numeric);
  for (std::size_t i = 0; i < g.xs.size(); ++i)
    g.x_positions.push_back(g.x_numeric ? *io::ParseFiniteNumber(g.xs[i]) : static_cast<double>(i));
  g.short_names = ShortKeyNames(t.keys);
  for (const std::string& k : s.fixed) {
    bool n = false;
    g.title += (g.title.empty() ? "" : ", ") + g.ShortName(k) + "=" + Levels(t, s.rows, k, &n)[0];
  }
  return g;
}

// mean[z index][x index]: the mean of the metric's finite values over the rows of that point (NaN
// for none); `most` grows to the largest number of rows at one point.
std::vector<std::vector<double>> CellMeans(const SweepGrid& g, const std::string& metric, std::size_t* most) {
  const SweepTable& t = *g.t;
  std::vector<std::vector<double>> mean(g.zs.size(), std::vector<double>(g.xs.size(), NAN));
  std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> at;
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> count;
  auto index = [&](const std::vector<std::string>& levels, std::size_t r, const std::string& key) {
    return static_cast<std::size_t>(
        std::find(levels.begin(), levels.end(), NormalizedValueText(t.csv.Text(r, key))) - levels.begin());
  };
  for (std::size_t r : *g.rows) {
    const std::size_t xi = index(g.xs, r, g.x);
    const std::size_t zi = g.second.empty() ? 0 : index(g.zs, r, g.second);
    *most = std::max(*most, ++count[{xi, zi}]);
    const double v = t.csv.Number(r, metric);
    if (std::isfinite(v)) at[{xi, zi}].push_back(v);
  }
  for (const auto& [xz, v] : at) {
    double sum = 0;
    for (double d : v) sum += d;
    mean[xz.second][xz.first] = sum / static_cast<double>(v.size());
  }
  return mean;
}

// The 95 % interval of each cell's mean from summary_stats.csv (low[z][x], high[z][x]; NaN where
// the sweep has no statistics or the point fewer than 2 finite values); `n_min`/`n_max` the
// replicate counts behind the intervals drawn.
struct CellIntervals {
  std::vector<std::vector<double>> low, high;
  std::size_t n_min = 0, n_max = 0;
};
CellIntervals IntervalsOf(const SweepGrid& g, const std::string& metric) {
  const SweepTable& t = *g.t;
  CellIntervals c;
  c.low.assign(g.zs.size(), std::vector<double>(g.xs.size(), NAN));
  c.high = c.low;
  if (!t.stats || t.stats->Column("metric") < 0 || t.stats->Column("ci95_low") < 0) return c;
  const io::CsvText& st = *t.stats;
  std::vector<std::string> keys;  // the point's columns both files have
  for (const std::string& k : t.keys)
    if (st.Column(k) >= 0) keys.push_back(k);
  auto index = [&](const std::vector<std::string>& levels, const std::string& v) {
    return static_cast<std::size_t>(std::find(levels.begin(), levels.end(), v) - levels.begin());
  };
  std::set<std::pair<std::size_t, std::size_t>> done;
  for (std::size_t r : *g.rows) {
    const std::size_t xi = index(g.xs, NormalizedValueText(t.csv.Text(r, g.x)));
    const std::size_t zi = g.second.empty() ? 0 : index(g.zs, NormalizedValueText(t.csv.Text(r, g.second)));
    if (!done.insert({xi, zi}).second) continue;
    for (std::size_t s = 0; s < st.rows.size(); ++s) {
      if (st.Text(s, "metric") != metric) continue;
      bool same = true;
      for (const std::string& k : keys)
        same = same && NormalizedValueText(st.Text(s, k)) == NormalizedValueText(t.csv.Text(r, k));
      if (!same) continue;
      const double lo = st.Number(s, "ci95_low"), hi = st.Number(s, "ci95_high"), n = st.Number(s, "n");
      if (std::isfinite(lo) && std::isfinite(hi)) {
        c.low[zi][xi] = lo;
        c.high[zi][xi] = hi;
        const auto count = static_cast<std::size_t>(n);
        c.n_min = c.n_min == 0 ? count : std::min(c.n_min, count);
        c.n_max = std::max(c.n_max, count);
      }
      break;
    }
  }
  return c;
}

std::string HeatmapSpec(const PlotOptions& o, const SweepGrid& g, std::size_t* most) {
  std::string spec = "{\n  \"kind\": \"heatmap\",\n  \"out\": " + Str(o.out) + ",\n  \"title\": " +
                     Str(g.title) + ",\n  \"x_label\": " + Str(KeyAxisLabel(o.x[0])) + ",\n  \"y_label\": " + Str(KeyAxisLabel(o.x[1])) +
                     ",\n  \"x_ticks\": " + StrList(g.xs) + ",\n  \"y_ticks\": " + StrList(g.zs) +
                     ",\n  \"panels\": [";
  for (std::size_t p = 0; p < o.y.size(); ++p) {
    const std::vector<std::vector<double>> m = CellMeans(g, o.y[p], most);
    spec += std::string(p ? "," : "") + "\n    {\"label\": " + Str(MetricLabel(o.y[p])) + ", \"values\": [";
    for (std::size_t z = 0; z < m.size(); ++z) spec += (z ? ", " : "") + NumList(m[z]);
    spec += "]}";
  }
  return spec + "\n  ]\n}\n";
}

std::string LinesSpec(const PlotOptions& o, const SweepGrid& g, std::size_t* most) {
  std::string panels;
  std::size_t n_min = 0, n_max = 0;
  for (std::size_t p = 0; p < o.y.size(); ++p) {
    const std::vector<std::vector<double>> m = CellMeans(g, o.y[p], most);
    const CellIntervals ci = IntervalsOf(g, o.y[p]);
    if (ci.n_max > 0) {
      n_min = n_min == 0 ? ci.n_min : std::min(n_min, ci.n_min);
      n_max = std::max(n_max, ci.n_max);
    }
    panels += std::string(p ? "," : "") + "\n    {\"y_label\": " + Str(MetricLabel(o.y[p])) + ", \"lines\": [";
    for (std::size_t z = 0; z < g.zs.size(); ++z)
      panels += std::string(z ? ", " : "") + "{\"label\": " +
                Str(g.second.empty() ? "" : g.ShortName(g.second) + "=" + g.zs[z]) + ", \"x\": " +
                NumList(g.x_positions) + ", \"y\": " + NumList(m[z]) + ", \"low\": " + NumList(ci.low[z]) +
                ", \"high\": " + NumList(ci.high[z]) + "}";
    panels += "]}";
  }
  // What the error bars are (summary_stats.csv: the Student-t interval of the replicates' mean).
  const std::string interval =
      n_max == 0 ? std::string("null")
                 : Str("95 % CI of the mean (Student t, n = " +
                       (n_min == n_max ? std::to_string(n_max) : std::to_string(n_min) + "-" + std::to_string(n_max)) +
                       " replicates)");
  return "{\n  \"kind\": \"lines\",\n  \"out\": " + Str(o.out) + ",\n  \"title\": " + Str(g.title) +
         ",\n  \"x_label\": " + Str(KeyAxisLabel(o.x[0])) + ",\n  \"log_x\": " + (o.log_x ? "true" : "false") +
         ",\n  \"x_categories\": " + (g.x_numeric ? std::string("null") : StrList(g.xs)) +
         ",\n  \"interval\": " + interval + ",\n  \"panels\": [" + panels + "\n  ]\n}\n";
}

// --log-x: lines only, over an axis of positive numbers.
void CheckLogX(const PlotOptions& o, const SweepGrid& g) {
  if (o.log_x && o.x.size() == 2)
    throw InputError({}, "--log-x is not used by a heatmap; allowed: --log-x with one --x");
  if (o.log_x &&
      (!g.x_numeric || std::any_of(g.x_positions.begin(), g.x_positions.end(), [](double v) { return v <= 0; })))
    throw InputError({}, "--x", o.x[0], "has values that are not all positive numbers (" + Join(g.xs) + ")",
                     "--log-x only for an axis of positive numbers");
}

std::string SweepSummary(const PlotOptions& o, const std::string& csv_name, const SweepRows& s,
                         std::size_t most) {
  return std::to_string(s.rows.size()) + " rows of " + csv_name +
         (s.not_ok ? " (" + std::to_string(s.not_ok) + " not ok, left out)" : std::string()) + ", " +
         (o.x.size() == 2 ? "a heatmap over " + o.x[0] + " x " + o.x[1]
                          : Join(o.y) + " against " + o.x[0] + (o.hue.empty() ? std::string() : " by " + o.hue)) +
         (most > 1 ? ", the mean of up to " + std::to_string(most) + " rows per point" : std::string()) + " -> " +
         o.out;
}

std::string SweepPlotSpec(const PlotOptions& o, std::string* summary) {
  const fs::path dir = o.inputs[0];
  const SweepTable t = ReadSweep(dir);
  const std::string csv_name = (dir / "summary.csv").string();
  CheckSweepOptions(o, t, csv_name);
  SweepRows s = OkRows(t);
  ApplyWhere(o, t, csv_name, &s);
  CheckHiddenAxesConstant(o, t, csv_name, s.rows);
  const SweepGrid g = MakeSweepGrid(o, t, s);
  std::size_t most = 0;
  const std::string spec = o.x.size() == 2 ? HeatmapSpec(o, g, &most) : LinesSpec(o, g, &most);
  CheckLogX(o, g);
  if (summary) *summary = SweepSummary(o, csv_name, s, most);
  return spec;
}

// A temporary folder removed on every way out.
class TempFolder {
 public:
  TempFolder() {
    std::string pattern = (fs::temp_directory_path() / "refshape-plot-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error(pattern + ": cannot create a temporary folder");
    path_ = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

bool IsSweepFolder(const fs::path& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir / "summary.csv", ec) && !fs::exists(dir / "manifest.json", ec);
}

std::string PlotSpecJson(const PlotOptions& o, std::string* summary) {
  if (o.inputs.empty()) throw InputError({}, "no folder given; allowed: RUN_DIR... or one SWEEP_DIR");
  CheckOut(o.out);
  if (o.inputs.size() == 1 && IsSweepFolder(o.inputs[0])) {
    if (o.from || o.to)
      throw InputError({}, "--from/--to are for run folders; allowed: --from/--to with RUN_DIR...");
    if (o.marks) throw InputError({}, "--marks is for run folders; allowed: --marks with RUN_DIR...");
    return SweepPlotSpec(o, summary);
  }
  if (o.log_x) throw InputError({}, "--log-x is for a sweep folder; allowed: --log-x with one SWEEP_DIR");
  if (o.marks && !o.x.empty() && o.x[0] != "t" && o.x[0] != "t_since_contact")
    throw InputError({}, "--marks", o.x[0], "places first touch and detection in time",
                     "--marks with --x t or t_since_contact");
  return TracesSpec(o, summary);
}

std::string Plot(const PlotOptions& o) {
  std::string summary;
  const std::string spec = PlotSpecJson(o, &summary);
  std::string tried;
  const std::string python = FindPlotPython(&tried);
  if (python.empty()) throw std::runtime_error(MissingMatplotlibMessage(tried));
  const fs::path script = PlotScript("refshape_plot.py");
  std::error_code ec;
  if (!fs::is_regular_file(script, ec)) throw std::runtime_error(script.string() + ": does not exist (a broken installation?)");
  TempFolder tmp;
  const fs::path spec_file = tmp.path() / "spec.json";
  io::WriteFileAtomically(spec_file, spec);
  const int rc = RunPython(python, script, {spec_file.string()});
  if (rc != 0)
    throw std::runtime_error(script.string() + " failed (" +
                             (rc < 0 ? std::string("did not run to its end") : "exit code " + std::to_string(rc)) +
                             "); no figure was written");
  return summary;
}

}  // namespace refshape::experiments
