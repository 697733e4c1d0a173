// The pieces of `refshape plot` and `refshape compare` (experiments/analysis/): scenarios flattened
// to key paths, the keys in which runs differ and the labels made of them, the comparison table in
// its three formats, and the metric schema covering every metric the writer writes.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "refshape/experiments/analysis/compare.h"
#include "refshape/experiments/analysis/run_set.h"
#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/run_folder/schema.h"
#include "refshape/run_folder/writer.h"

namespace refshape::experiments {
namespace {

std::string ValueOf(const FlatScenario& s, const std::string& key) {
  for (const auto& [k, v] : s)
    if (k == key) return v;
  return "(absent)";
}

TEST(FlattenScenario, GivesKeyPathsWithShortestNumbersAndFlowLists) {
  const FlatScenario s = FlattenScenarioText(
      "seed: 1\nduration: 0.29999999999999999\ntrajectory:\n  start: [-0.85199999999999998, 0.094, 5e-1]\n"
      "strategy:\n  type: shaper\n  shaper: {k: 50, switching: quintic}\n",
      "test");
  ASSERT_EQ(s.size(), 6u);
  EXPECT_EQ(s[0].first, "seed");
  EXPECT_EQ(ValueOf(s, "duration"), "0.3");
  EXPECT_EQ(ValueOf(s, "trajectory.start"), "[-0.852, 0.094, 0.5]");
  EXPECT_EQ(ValueOf(s, "strategy.type"), "shaper");
  EXPECT_EQ(ValueOf(s, "strategy.shaper.k"), "50");
  EXPECT_EQ(ValueOf(s, "strategy.shaper.switching"), "quintic");
  EXPECT_THROW(FlattenScenarioText("a: [1, 2", "bad.yaml"), io::InputError);
}

TEST(ShortestNumber, RoundTripsWithTheFewestDigits) {
  EXPECT_EQ(ShortestNumberText(0.1), "0.1");
  EXPECT_EQ(ShortestNumberText(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(ShortestNumberText(50), "50");
  EXPECT_EQ(ShortestNumberText(-1e-300), "-1e-300");
  EXPECT_EQ(ShortestNumberText(std::numeric_limits<double>::quiet_NaN()), "nan");
  for (double v : {1.0 / 3.0, 2.0 / 7.0, 123456.789e10, 4.6405815438329652e-06})
    EXPECT_EQ(std::stod(ShortestNumberText(v)), v);
  EXPECT_EQ(NormalizedValueText("0.10000000000000001"), "0.1");
  EXPECT_EQ(NormalizedValueText("shaper"), "shaper");
}

TEST(DifferingKeys, AreTheKeysWhoseValuesAreNotAllEqual) {
  const FlatScenario a = {{"seed", "1"}, {"strategy.shaper.k", "20"}, {"strategy.shaper.ko", "50"}};
  const FlatScenario b = {{"seed", "1"}, {"strategy.shaper.k", "50"}, {"strategy.shaper.ko", "50"}};
  const FlatScenario c = {{"seed", "1"}, {"strategy.shaper.k", "20"}, {"strategy.shaper.ko", "20"},
                          {"extra", "x"}};
  EXPECT_EQ(DifferingKeys({a, b}), std::vector<std::string>{"strategy.shaper.k"});
  EXPECT_EQ(DifferingKeys({a, b, c}),
            (std::vector<std::string>{"strategy.shaper.k", "strategy.shaper.ko", "extra"}));
  EXPECT_EQ(DifferingKeys({a, a}), std::vector<std::string>{});
  EXPECT_EQ(DifferingKeys({a}), std::vector<std::string>{});
}

TEST(ShortKeyNames, KeepTwoComponentsAndGrowUntilDistinct) {
  EXPECT_EQ(ShortKeyNames({"strategy.shaper.k", "seed", "trajectory.contact_velocity"}),
            (std::vector<std::string>{"shaper.k", "seed", "trajectory.contact_velocity"}));
  EXPECT_EQ(ShortKeyNames({"obstacle.box.center", "obstacle.forearm.center"}),
            (std::vector<std::string>{"box.center", "forearm.center"}));
  EXPECT_EQ(ShortKeyNames({"a.x.k", "b.x.k"}), (std::vector<std::string>{"a.x.k", "b.x.k"}));
}

TEST(Labels, AreTheDifferingKeysOrTheFallbackNames) {
  const FlatScenario a = {{"strategy.type", "shaper"}, {"strategy.shaper.k", "20"}};
  const FlatScenario b = {{"strategy.type", "stop"}, {"strategy.shaper.k", "20"}};
  std::vector<std::string> labels;
  EXPECT_EQ(LabelByDifferingKeys({a, b}, {"runA", "runB"}, &labels),
            std::vector<std::string>{"strategy.type"});
  EXPECT_EQ(labels, (std::vector<std::string>{"strategy.type=shaper", "strategy.type=stop"}));
  EXPECT_TRUE(LabelByDifferingKeys({a, a}, {"runA", "runB"}, &labels).empty());
  EXPECT_EQ(labels, (std::vector<std::string>{"runA", "runB"}));
  // More differing keys than a label can hold: the folder names.
  FlatScenario c = {{"k1", "1"}, {"k2", "1"}, {"k3", "1"}}, d = {{"k1", "2"}, {"k2", "2"}, {"k3", "2"}};
  EXPECT_TRUE(LabelByDifferingKeys({c, d}, {"c", "d"}, &labels, 2).empty());
  EXPECT_EQ(labels, (std::vector<std::string>{"c", "d"}));
}

std::vector<AnalysedRun> TwoRuns() {
  AnalysedRun a, b;
  a.dir = "runs/a";
  b.dir = "runs/b";
  a.label = "shaper.k=20, x|y";
  b.label = "shaper.k=50";
  a.metrics.status = "ok";
  b.metrics.status = "diverged: joint a1";
  a.metrics.values = {{"peak_force_measured", "8.9361404022422356"}, {"t_contact", "2.02"}, {"recontacts", "0"}};
  b.metrics.values = {{"peak_force_measured", "11.476480402242236"}, {"t_contact", ""}};
  return {a, b};
}

TEST(CompareTable, CsvHasShortestRoundTripNumbersAndEmptyCellsForMissingValues) {
  const io::CsvText t = io::ParseCsvText(CompareTable(TwoRuns(), TableFormat::kCsv));
  ASSERT_EQ(t.header, (std::vector<std::string>{"metric", "unit", "shaper.k=20, x|y", "shaper.k=50"}));
  ASSERT_EQ(t.rows.size(), 5u);  // run, status, peak_force_measured, t_contact, recontacts
  EXPECT_EQ(t.rows[0], (std::vector<std::string>{"run", "", "runs/a", "runs/b"}));
  EXPECT_EQ(t.rows[1], (std::vector<std::string>{"status", "", "ok", "diverged: joint a1"}));
  EXPECT_EQ(t.rows[2], (std::vector<std::string>{"peak_force_measured", "N", "8.936140402242236", "11.476480402242236"}));
  EXPECT_EQ(std::stod(t.rows[2][2]), 8.9361404022422356);
  EXPECT_EQ(t.rows[3], (std::vector<std::string>{"t_contact", "s", "2.02", ""}));
  EXPECT_EQ(t.rows[4], (std::vector<std::string>{"recontacts", "-", "0", ""}));
}

TEST(CompareTable, TextAndMarkdownShowSixDigitsAndNa) {
  const std::string text = CompareTable(TwoRuns(), TableFormat::kText);
  // Each column as wide as its widest cell ("diverged: joint a1"), values right-aligned.
  EXPECT_EQ(text.substr(0, text.find('\n')), "metric               unit  shaper.k=20, x|y         shaper.k=50");
  EXPECT_NE(text.find("\nstatus                                   ok  diverged: joint a1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\npeak_force_measured  N              8.93614             11.4765\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nt_contact            s                 2.02                 n/a\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nrecontacts           -                    0                 n/a\n"), std::string::npos) << text;
  const std::string md = CompareTable(TwoRuns(), TableFormat::kMarkdown);
  EXPECT_EQ(md.substr(0, md.find('\n')), "| metric | unit | shaper.k=20, x\\|y | shaper.k=50 |");
  EXPECT_NE(md.find("\n|---|---|---:|---:|\n"), std::string::npos) << md;
  EXPECT_NE(md.find("\n| peak_force_measured | N | 8.93614 | 11.4765 |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("\n| t_contact | s | 2.02 | n/a |\n"), std::string::npos) << md;
}

TEST(CompareTable, AStalledLatchIsShownInItsOwnRowUnderTheStatus) {
  std::vector<AnalysedRun> runs = TwoRuns();
  runs[0].metrics.values.push_back({"latch_progress_max", "1"});
  runs[0].metrics.values.push_back({"latch_stall_time", "1.905"});
  runs[0].metrics.values.push_back({"latch_stalled", "1"});
  runs[1].metrics.values.push_back({"latch_progress_max", "1"});
  runs[1].metrics.values.push_back({"latch_stall_time", "0"});
  runs[1].metrics.values.push_back({"latch_stalled", "0"});
  AnalysedRun other;  // another strategy: no latch
  other.dir = "runs/c";
  other.label = "stop";
  other.metrics.status = "ok";
  other.metrics.values = {{"latch_stalled", ""}};
  runs.push_back(other);
  const io::CsvText t = io::ParseCsvText(CompareTable(runs, TableFormat::kCsv));
  ASSERT_GE(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[2], (std::vector<std::string>{"latch", "", "stalled 1.905 s", "complete", ""}));
  const std::string text = CompareTable(runs, TableFormat::kText);
  EXPECT_NE(text.find("\nlatch  "), std::string::npos) << text;
  EXPECT_NE(text.find("stalled 1.905 s"), std::string::npos) << text;
  // Detected, never complete and never stopped (the run ended first).
  runs[1].metrics.values[2].second = "0.4";  // latch_progress_max
  EXPECT_NE(CompareTable(runs, TableFormat::kText).find("incomplete"), std::string::npos);
  // No run with a latch: no row (as before these metrics existed).
  EXPECT_EQ(CompareTable(TwoRuns(), TableFormat::kText).find("latch"), std::string::npos);
}

TEST(CompareTable, AnUnknownFormatIsAnInputErrorNamingTheAllowedOnes) {
  EXPECT_EQ(ParseTableFormat("markdown"), TableFormat::kMarkdown);
  try {
    ParseTableFormat("html");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--format: value 'html' is not a table format; allowed: text, markdown, csv");
  }
}

TEST(MetricSchema, DescribesEveryMetricTheWriterWrites) {
  // Every metric of metrics.json, flattened as summary.csv and compare flatten it, has a unit: a
  // metric added to the writer without one fails here.
  run_folder::RunMetrics m{};
  const std::string json = run_folder::MetricsJson(m, run_folder::RunInfo{});
  const YAML::Node root = YAML::Load(json);
  std::vector<std::string> names;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (it->second.IsSequence()) {
      for (const char* a : {"_x", "_y", "_z"}) names.push_back(key + a);
    } else if (it->second.IsMap()) {
      for (auto f = it->second.begin(); f != it->second.end(); ++f) names.push_back(key + "." + f->first.Scalar());
    } else {
      names.push_back(key);
    }
  }
  EXPECT_GT(names.size(), 25u);
  for (const std::string& n : names) {
    const run_folder::MetricInfo* info = run_folder::FindMetric(n);
    ASSERT_NE(info, nullptr) << n << " has no entry in run_folder/src/schema.cc kMetrics";
    EXPECT_FALSE(info->meaning.empty()) << n;
  }
  EXPECT_EQ(run_folder::FindMetric("peak_force_true_sensors")->unit, "N");
  EXPECT_EQ(run_folder::MetricLabel("disp_3d_from_detect"), "displacement 3-D from detection [m]");
  EXPECT_EQ(run_folder::MetricLabel("recontacts"), "re-contacts");  // dimensionless: no unit
  EXPECT_EQ(run_folder::MetricLabel("no_such_metric"), "no_such_metric");
  EXPECT_EQ(run_folder::FindMetric("impulse")->unit, "N·s");
  EXPECT_EQ(run_folder::FindMetric("no_such_metric"), nullptr);
}

}  // namespace
}  // namespace refshape::experiments
