#include "refshape/experiments/analysis/run_set.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "refshape/io/csv.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/manifest.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

namespace {

std::string ValueText(const YAML::Node& n) {
  if (n.IsScalar()) return NormalizedValueText(n.Scalar());
  if (n.IsNull()) return "null";
  if (n.IsSequence()) {
    std::string out = "[";
    for (std::size_t i = 0; i < n.size(); ++i) out += (i ? ", " : "") + ValueText(n[i]);
    return out + "]";
  }
  return io::NodeText(n);
}

void Flatten(const YAML::Node& n, const std::string& path, FlatScenario& out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : io::NodeText(it->first);
      Flatten(it->second, path.empty() ? key : path + "." + key, out);
    }
    return;
  }
  out.emplace_back(path, ValueText(n));
}

std::vector<std::string> Split(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  return parts;
}

std::string LastComponents(const std::vector<std::string>& parts, std::size_t n) {
  std::string out;
  for (std::size_t i = parts.size() - std::min(n, parts.size()); i < parts.size(); ++i)
    out += (out.empty() ? "" : ".") + parts[i];
  return out;
}

// The name of a folder as given ("runs/a/" -> "a", "." -> the current folder's name).
std::string FolderName(const fs::path& dir) {
  fs::path p = dir.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  if (p.empty() || p == ".") {
    std::error_code ec;
    p = fs::absolute(dir, ec).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
  }
  return p.filename().string();
}

}  // namespace

std::string ShortestNumberText(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string NormalizedValueText(const std::string& text) {
  if (const std::optional<double> v = io::ParseFiniteNumber(text)) return ShortestNumberText(*v);
  return text;
}

FlatScenario FlattenScenarioText(const std::string& yaml_text, const std::string& origin) {
  const YAML::Node root = io::ParseYamlText(yaml_text, origin);
  FlatScenario out;
  Flatten(root, "", out);
  return out;
}

std::vector<std::string> DifferingKeys(const std::vector<FlatScenario>& scenarios) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const std::string*>> values;  // key -> value in each scenario
  for (std::size_t s = 0; s < scenarios.size(); ++s)
    for (const auto& [key, value] : scenarios[s]) {
      auto [it, inserted] = values.try_emplace(key, scenarios.size(), nullptr);
      if (inserted) order.push_back(key);
      it->second[s] = &value;
    }
  std::vector<std::string> out;
  for (const std::string& key : order) {
    const std::vector<const std::string*>& v = values[key];
    const bool same = std::all_of(v.begin(), v.end(), [&](const std::string* x) {
      return x && v[0] && *x == *v[0];
    });
    if (!same) out.push_back(key);
  }
  return out;
}

std::vector<std::string> ShortKeyNames(const std::vector<std::string>& keys) {
  std::vector<std::vector<std::string>> parts;
  for (const std::string& k : keys) parts.push_back(Split(k));
  std::vector<std::size_t> n(keys.size(), 2);
  std::vector<std::string> names(keys.size());
  for (bool clash = true; clash;) {
    for (std::size_t i = 0; i < keys.size(); ++i) names[i] = LastComponents(parts[i], n[i]);
    clash = false;
    for (std::size_t i = 0; i < keys.size(); ++i)
      for (std::size_t j = i + 1; j < keys.size(); ++j)
        if (names[i] == names[j] && keys[i] != keys[j]) {
          for (std::size_t k : {i, j})
            if (n[k] < parts[k].size()) {
              ++n[k];
              clash = true;
            }
        }
  }
  return names;
}

std::vector<std::string> LabelByDifferingKeys(const std::vector<FlatScenario>& scenarios,
                                              const std::vector<std::string>& fallback,
                                              std::vector<std::string>* labels, std::size_t max_keys) {
  const std::vector<std::string> keys = DifferingKeys(scenarios);
  labels->assign(fallback.begin(), fallback.end());
  if (keys.empty() || keys.size() > max_keys) return {};
  const std::vector<std::string> names = ShortKeyNames(keys);
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    std::string label;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      auto it = std::find_if(scenarios[s].begin(), scenarios[s].end(),
                             [&](const auto& kv) { return kv.first == keys[k]; });
      label += (label.empty() ? "" : ", ") + names[k] + "=" +
               (it == scenarios[s].end() ? std::string("(none)")
                                         : it->second.empty() ? std::string("\"\"") : it->second);
    }
    (*labels)[s] = label;
  }
  return keys;
}

std::string SweepCaseOf(const fs::path& run_dir) {
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(fs::absolute(run_dir, ec), ec);
  if (ec || dir.parent_path().filename() != "runs") return {};
  const fs::path summary = dir.parent_path().parent_path() / "summary.csv";
  if (!fs::is_regular_file(summary, ec)) return {};
  try {
    const io::CsvText csv = io::ReadCsvText(summary);
    if (csv.Column("case") < 0 || csv.Column("run") < 0) return {};
    const std::string run = "runs/" + dir.filename().string();
    for (std::size_t r = 0; r < csv.rows.size(); ++r)
      if (csv.Text(r, "run") == run) return csv.Text(r, "case");
  } catch (const io::InputError&) {
    return {};  // an unreadable summary: the run is labelled by its keys
  }
  return {};
}

std::vector<AnalysedRun> LoadRuns(const std::vector<std::string>& dirs,
                                  std::vector<std::string>* labelled_by) {
  std::vector<AnalysedRun> runs;
  for (const std::string& d : dirs) {
    AnalysedRun r;
    r.dir = d;
    run_folder::CheckRunFolder(r.dir);
    r.columns = run_folder::LoadColumns(r.dir);
    try {
      r.metrics = ReadFlatMetrics(r.dir / "metrics.json");
    } catch (const std::runtime_error& e) {
      throw io::InputError({}, std::string(e.what()) + "; allowed: a run folder as `refshape run` writes it");
    }
    const fs::path scenario = r.dir / "scenario.resolved.yaml";
    r.scenario = FlattenScenarioText(io::ReadFileIfReadable(scenario).value_or(std::string()), scenario.string());
    runs.push_back(std::move(r));
  }
  // Fallback labels: the folder names, or the paths as given when two folders share a name.
  std::vector<std::string> fallback;
  std::set<std::string> seen;
  bool unique = true;
  for (const AnalysedRun& r : runs) {
    fallback.push_back(FolderName(r.dir));
    unique = seen.insert(fallback.back()).second && unique;
  }
  if (!unique)
    for (std::size_t i = 0; i < runs.size(); ++i) fallback[i] = runs[i].dir.string();
  std::vector<FlatScenario> scenarios;
  for (const AnalysedRun& r : runs) scenarios.push_back(r.scenario);
  std::vector<std::string> labels;
  std::vector<std::string> keys;
  std::vector<std::string> cases;
  for (const AnalysedRun& r : runs) cases.push_back(SweepCaseOf(r.dir));
  if (std::all_of(cases.begin(), cases.end(), [](const std::string& c) { return !c.empty(); })) {
    // Runs of sweeps with cases: the case's name, then the keys that vary within a case (its axes,
    // the seed); the keys a case sets are what its name stands for.
    std::vector<std::string> within;
    for (const std::string& key : DifferingKeys(scenarios)) {
      std::map<std::string, std::string> value_of_case;
      bool fixed_by_case = true;
      for (std::size_t i = 0; i < runs.size() && fixed_by_case; ++i) {
        std::string v = "(none)";
        for (const auto& [k, value] : scenarios[i])
          if (k == key) v = value;
        const auto [it, inserted] = value_of_case.try_emplace(cases[i], v);
        fixed_by_case = inserted || it->second == v;
      }
      if (!fixed_by_case) within.push_back(key);
    }
    std::vector<FlatScenario> reduced(scenarios.size());
    for (std::size_t i = 0; i < scenarios.size(); ++i)
      for (const auto& kv : scenarios[i])
        if (std::find(within.begin(), within.end(), kv.first) != within.end()) reduced[i].push_back(kv);
    std::vector<std::string> rest;
    keys = LabelByDifferingKeys(reduced, std::vector<std::string>(runs.size()), &rest);
    for (std::size_t i = 0; i < runs.size(); ++i)
      labels.push_back(cases[i] + (rest[i].empty() ? "" : ", " + rest[i]));
    keys.insert(keys.begin(), "case");
  } else {
    keys = LabelByDifferingKeys(scenarios, fallback, &labels);
  }
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].label = labels[i];
  if (labelled_by) *labelled_by = keys;
  return runs;
}

}  // namespace refshape::experiments
