// Flattening a run's metrics.json and writing the summary table (experiments/sweep/run_summary.h), and
// the last-line helper that gives a failed run its reason.
#include "refshape/experiments/sweep/run_summary.h"

#include <gtest/gtest.h>

#include <sstream>

#include <csignal>

#include "refshape/experiments/sweep/child_process.h"
#include "sweep_test_util.h"

namespace refshape::experiments {
namespace {
namespace fs = std::filesystem;

class RunSummaryTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::FreshDir(); }
  void TearDown() override { testing::RemoveIfPassed(dir_); }
  fs::path dir_;
};

TEST_F(RunSummaryTest, MetricsAreFlattenedInFileOrder) {
  testing::WriteText(dir_ / "metrics.json",
                     "{\n  \"status\": \"diverged: joint 3 speed 41 rad/s\",\n"
                     "  \"strategy\": \"shaper\",\n  \"seed\": 7,\n  \"t_detect\": null,\n"
                     "  \"peak_force_axis\": [0.5, -1e-3, null],\n  \"q_max\": [1, 2, 3, 4],\n"
                     "  \"iso15066\": {\"region\": \"lower_arm\", \"transient_limit\": 320, "
                     "\"pass\": false}\n}\n");
  const FlatMetrics m = ReadFlatMetrics(dir_ / "metrics.json");
  EXPECT_EQ(m.status, "diverged: joint 3 speed 41 rad/s");
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"seed", "7"},
      {"t_detect", ""},
      {"peak_force_axis_x", "0.5"},
      {"peak_force_axis_y", "-1e-3"},
      {"peak_force_axis_z", ""},
      {"q_max_0", "1"},
      {"q_max_1", "2"},
      {"q_max_2", "3"},
      {"q_max_3", "4"},
      {"iso15066.transient_limit", "320"},
      {"iso15066.pass", "0"}};
  EXPECT_EQ(m.values, expected);  // strings (strategy, region) are not numeric metrics
}

TEST_F(RunSummaryTest, UnreadableMetricsAreAnErrorNamingTheFile) {
  testing::WriteText(dir_ / "metrics.json", "{\"status\": ");
  try {
    ReadFlatMetrics(dir_ / "metrics.json");
    FAIL() << "a truncated file was read";
  } catch (const std::runtime_error& e) {
    // The file and the line where the parser gave up, and what it probably means.
    EXPECT_NE(std::string(e.what()).find("metrics.json:1: is not valid JSON ("), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("; truncated or corrupt?)"), std::string::npos) << e.what();
  }
  testing::WriteText(dir_ / "metrics.json", "");
  try {
    ReadFlatMetrics(dir_ / "metrics.json");
    FAIL() << "an empty file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.json: is not a JSON object (empty;"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReadFlatMetrics(dir_ / "absent.json"), std::runtime_error);
}

TEST_F(RunSummaryTest, EveryRowHasEveryColumnAndCellsAreQuotedWhenNeeded) {
  std::vector<SummaryRow> rows(3);
  rows[0] = {"runs/0000", "failed: exit code 3: bad \"thing\", really", {"5", "[1, 2, 3]"}, {}};
  rows[1] = {"runs/0001", "ok", {"10", "[1, 2, 4]"}, {"ok", {{"peak_force", "1.5"}}}};
  rows[2] = {
      "runs/0002", "ok", {"20", "[1, 2, 5]"}, {"ok", {{"impulse", "0.25"}, {"peak_force", "2.5"}}}};
  const std::string csv = SummaryCsv({"strategy.shaper.k", "trajectory.end"}, rows);
  EXPECT_EQ(csv,
            "index,run,status,strategy.shaper.k,trajectory.end,peak_force,impulse\n"
            "0,runs/0000,\"failed: exit code 3: bad \"\"thing\"\", really\",5,\"[1, 2, 3]\",,\n"
            "1,runs/0001,ok,10,\"[1, 2, 4]\",1.5,\n"
            "2,runs/0002,ok,20,\"[1, 2, 5]\",2.5,0.25\n");
}

TEST_F(RunSummaryTest, LastLineSkipsTrailingBlankLines) {
  testing::WriteText(dir_ / "a.log", "first\nrefshape: error: the last one\n\n  \n");
  EXPECT_EQ(LastLine(dir_ / "a.log"), "refshape: error: the last one");
  testing::WriteText(dir_ / "b.log", "only line, no newline");
  EXPECT_EQ(LastLine(dir_ / "b.log"), "only line, no newline");
  testing::WriteText(dir_ / "c.log", "");
  EXPECT_EQ(LastLine(dir_ / "c.log"), "");
  EXPECT_EQ(LastLine(dir_ / "absent.log"), "");
  EXPECT_EQ(SignalName(SIGSEGV), "SIGSEGV");
  EXPECT_EQ(SignalName(SIGTERM), "SIGTERM");
}


TEST_F(RunSummaryTest, NumbersAreWrittenShortestAndTimingGoesToItsOwnTable) {
  EXPECT_EQ(ShortestNumberText("-1e-3"), "-0.001");
  EXPECT_EQ(ShortestNumberText("0.020000000000000001"), "0.02");
  EXPECT_EQ(ShortestNumberText("0.30000000000000004"), "0.30000000000000004");  // another double
  EXPECT_EQ(ShortestNumberText("1.50"), "1.5");
  EXPECT_EQ(ShortestNumberText("+2.5e2"), "250");
  EXPECT_EQ(ShortestNumberText("18446744073709551615"), "18446744073709551615");  // a seed, whole
  EXPECT_EQ(ShortestNumberText(""), "");
  std::vector<SummaryRow> rows(2);
  rows[0] = {"runs/0000", "ok", {"5"},
             {"ok", {{"peak_force", "1.2500000000000000"}, {"wall_time", "0.731"},
                     {"real_time_factor", "8.2"}}}};
  rows[1] = {"runs/0001", "pending", {"10"}, {}};
  EXPECT_EQ(SummaryCsv({"k"}, rows), "index,run,status,k,peak_force\n0,runs/0000,ok,5,1.25\n1,runs/0001,pending,10,\n");
  std::ostringstream timing;
  rows.push_back({"runs/0002", "diverged: x", {"20"}, {"diverged: x", {{"peak_force", "3"}}}});
  WriteTimingCsv(timing, {{0, &rows[0]}, {2, &rows[2]}});  // the rows with results
  EXPECT_EQ(timing.str(), "index,run,wall_time,real_time_factor\n0,runs/0000,0.731,8.2\n2,runs/0002,,\n");
}

// A `seed` axis and the `seed` every metrics.json echoes: one column (the axis's), in every row,
// and the metrics after it keep their own columns.
TEST(RunSummary, AMetricNamedAsAnAxisIsTheAxissColumnNotASecondOne) {
  std::vector<SummaryRow> rows(2);
  rows[0] = {"runs/0000", "ok", {"5", "1"}, {"ok", {{"seed", "1"}, {"impulse", "0.25"}}}};
  rows[1] = {"runs/0001", "ok", {"5", "2"}, {"ok", {{"seed", "2"}, {"impulse", "0.5"}}}};
  EXPECT_EQ(SummaryCsv({"k", "seed"}, rows),
            "index,run,status,k,seed,impulse\n0,runs/0000,ok,5,1,0.25\n1,runs/0001,ok,5,2,0.5\n");
  // Without a seed axis the metric keeps its column.
  rows[0].axis_values = {"5"};
  rows[1].axis_values = {"5"};
  EXPECT_EQ(SummaryCsv({"k"}, rows),
            "index,run,status,k,seed,impulse\n0,runs/0000,ok,5,1,0.25\n1,runs/0001,ok,5,2,0.5\n");
}

}  // namespace
}  // namespace refshape::experiments
