// A set of run folders to compare or plot (`refshape plot`, `refshape compare`): each verified, its
// columns (columns.json), metrics (metrics.json) and scenario (scenario.resolved.yaml) read, and
// each labelled by the scenario keys in which the runs differ ("shaper.k=20, shaper.ko=50").
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "refshape/run_folder/schema.h"
#include "refshape/experiments/sweep/run_summary.h"

namespace refshape::experiments {

// A scenario flattened to key paths: "strategy.shaper.k" -> "20". Numbers are written in their
// shortest round-trip form (0.1, not 0.10000000000000001), lists in flow style ([-0.852, 0.094]).
using FlatScenario = std::vector<std::pair<std::string, std::string>>;
// Throws io::InputError naming `origin` if the text is not YAML.
FlatScenario FlattenScenarioText(const std::string& yaml_text, const std::string& origin);

// The shortest decimal text that reads back as exactly `v` ("nan", "inf", "-inf" for those).
std::string ShortestNumberText(double v);
// `text` with a number in it rewritten by ShortestNumberText; any other text unchanged.
std::string NormalizedValueText(const std::string& text);

struct AnalysedRun {
  std::filesystem::path dir;                // as the user named it
  std::vector<run_folder::Column> columns;  // of timeseries.csv
  FlatMetrics metrics;                      // metrics.json, flattened as summary.csv has it
  FlatScenario scenario;                    // scenario.resolved.yaml, flattened
  std::string label;                        // set by LoadRuns
};

// The key paths whose values are not the same in every scenario (a key missing from some counts
// as differing), in the order of their first appearance.
std::vector<std::string> DifferingKeys(const std::vector<FlatScenario>& scenarios);
// Short names of key paths for labels: the last two components ("shaper.k" for
// "strategy.shaper.k"; a one-component key as it is), lengthened until no two are equal.
std::vector<std::string> ShortKeyNames(const std::vector<std::string>& keys);
// One label per scenario: "shaper.k=20, shaper.ko=50" over the differing keys; when none differ
// (or more than `max_keys` do), the given fallback names. Returns the keys used (empty if none).
std::vector<std::string> LabelByDifferingKeys(const std::vector<FlatScenario>& scenarios,
                                              const std::vector<std::string>& fallback,
                                              std::vector<std::string>* labels,
                                              std::size_t max_keys = 4);

// The case of a run folder that is RUN in SWEEP/runs/ of a sweep with cases (SWEEP/summary.csv's
// `case` in the row whose `run` is runs/RUN), or "" for any other folder.
std::string SweepCaseOf(const std::filesystem::path& run_dir);

// Verifies each folder (run_folder::CheckRunFolder; throws io::InputError naming the folder and the
// reason), reads it and labels the runs: when every run is of a sweep with cases, by its case's
// name and the keys that vary within a case ("shaper_k20, seed=2"), else by the differing keys. `labelled_by` (optional) receives the keys in the labels.
std::vector<AnalysedRun> LoadRuns(const std::vector<std::string>& dirs,
                                  std::vector<std::string>* labelled_by = nullptr);

}  // namespace refshape::experiments
