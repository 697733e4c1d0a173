// summary_stats.csv (experiments/sweep/summary_stats.h): Student's t quantile, the sample
// statistics, and the table over the replicates of each point, against hand-computed values.
#include "refshape/experiments/sweep/summary_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "refshape/experiments/sweep/sweep_spec.h"
#include "sweep_test_util.h"

namespace refshape::experiments {
namespace {

TEST(StudentT, TheQuantileMatchesClosedFormsAndTables) {
  // dof 1: t = tan(pi (0.975 - 1/2)); dof 2: t = (2p - 1) / sqrt(2 p (1 - p)), p = 0.975.
  EXPECT_NEAR(StudentT975(1), std::tan(0.475 * std::numbers::pi), 1e-10);
  EXPECT_NEAR(StudentT975(2), 0.95 / std::sqrt(2 * 0.975 * 0.025), 1e-12);
  // Tabulated values (to the table's 6 decimals).
  EXPECT_NEAR(StudentT975(3), 3.182446, 1e-6);
  EXPECT_NEAR(StudentT975(4), 2.776445, 1e-6);
  EXPECT_NEAR(StudentT975(9), 2.262157, 1e-6);
  EXPECT_NEAR(StudentT975(10), 2.228139, 1e-6);
  EXPECT_NEAR(StudentT975(29), 2.045230, 1e-6);
  EXPECT_NEAR(StudentT975(120), 1.979930, 1e-6);
  EXPECT_NEAR(StudentT975(999), 1.962341, 1e-6);
  // Falls towards the normal quantile 1.959964 as dof grows.
  for (int dof = 1; dof < 200; ++dof) EXPECT_GT(StudentT975(dof), StudentT975(dof + 1)) << dof;
  EXPECT_GT(StudentT975(999), 1.959964);
}

TEST(SampleStats, MeanSampleSdAndTheStudentInterval) {
  // {2, 4, 9}: mean 5, squared deviations 9 + 1 + 16 = 26, sd = sqrt(26 / 2) = sqrt(13),
  // interval 5 -+ t_2 sqrt(13) / sqrt(3).
  const SampleStats s = DescribeSample({2, 4, 9});
  EXPECT_EQ(s.n, 3u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(13.0));
  EXPECT_NEAR(s.ci95_low, -3.9566858950296027, 1e-9);
  EXPECT_NEAR(s.ci95_high, 13.956685895029603, 1e-9);
  // Equal values: sd 0, the interval is the mean.
  const SampleStats c = DescribeSample({0.5, 0.5});
  EXPECT_EQ(c.sd, 0.0);
  EXPECT_EQ(c.ci95_low, 0.5);
  EXPECT_EQ(c.ci95_high, 0.5);
  // Far from zero: two passes keep the deviations exact (1e9 + {1, 2, 3}: sd 1).
  EXPECT_DOUBLE_EQ(DescribeSample({1e9 + 1, 1e9 + 2, 1e9 + 3}).sd, 1.0);
  EXPECT_EQ(DescribeSample({7}).n, 1u);
  EXPECT_EQ(DescribeSample({7}).mean, 7.0);
  EXPECT_EQ(DescribeSample({}).n, 0u);
}

// Two cases x one axis value x 3 replicates, rows given by hand: only ok runs enter, the others
// are counted; a null metric is left out of n; the point's keys are case and axis (not replicate
// and seed).
TEST(SummaryStatsCsv, OneRowPerPointAndMetricOverTheOkReplicates) {
  SweepSpec spec;
  spec.cases = {{"a", {{"strategy.type", "stop"}}, {3}, 3}, {"b", {{"strategy.type", "none"}}, {4}, 4}};
  spec.axes = {{"duration", {"2"}, 6}};
  spec.replicates = 3;
  spec.first_seed = 10;
  ASSERT_EQ(CountPoints(spec), 6u);
  auto row = [](const std::string& status, std::vector<std::pair<std::string, std::string>> m) {
    SummaryRow r;
    r.status = status;
    r.metrics.status = status;
    r.metrics.values = std::move(m);
    return r;
  };
  std::vector<SummaryRow> rows = {
      row("ok", {{"f", "2"}, {"g", "1"}, {"seed", "10"}, {"wall_time", "0.3"}}),  // not statistics
      row("ok", {{"f", "4"}, {"g", ""}}),  // g null: not counted
      row("ok", {{"f", "9"}, {"g", "1"}}),
      row("ok", {{"f", "1.5"}, {"g", "0"}}),
      row("diverged: boom", {{"f", "1000"}, {"g", "5"}}),  // a broken run: not averaged
      row("failed: exit code 3", {}),
  };
  for (std::size_t i = 0; i < rows.size(); ++i)
    rows[i].axis_values = SummaryValues(spec, PointAt(spec, i));
  rows[5].status = "pending";  // and one not run yet, instead
  std::vector<const SummaryRow*> with;
  for (const SummaryRow& r : rows)
    if (!r.metrics.values.empty()) with.push_back(&r);
  std::ostringstream out;
  WriteSummaryStatsCsv(out, spec, [&](std::size_t i) -> const SummaryRow& { return rows[i]; }, with);
  std::istringstream in(out.str());
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 5u) << out.str();
  EXPECT_EQ(lines[0], "case,duration,metric,n,mean,sd,ci95_low,ci95_high,ok,diverged,failed,pending");
  // f over {2, 4, 9}: as in MeanSampleSdAndTheStudentInterval.
  EXPECT_EQ(lines[1].substr(0, lines[1].find(",3.6")), "a,2,f,3,5") << lines[1];
  std::istringstream cells(lines[1]);
  std::vector<std::string> c;
  for (std::string x; std::getline(cells, x, ',');) c.push_back(x);
  ASSERT_EQ(c.size(), 12u);
  EXPECT_DOUBLE_EQ(std::stod(c[5]), std::sqrt(13.0));
  EXPECT_NEAR(std::stod(c[6]), -3.9566858950296027, 1e-9);
  EXPECT_NEAR(std::stod(c[7]), 13.956685895029603, 1e-9);
  EXPECT_EQ(c[8] + c[9] + c[10] + c[11], "3000");
  // g over {1, 1}: sd 0; the interval is the mean.
  EXPECT_EQ(lines[2], "a,2,g,2,1,0,1,1,3,0,0,0");
  // Case b: one ok run (n = 1: no sd, no interval), one diverged, one pending.
  EXPECT_EQ(lines[3], "b,2,f,1,1.5,,,,1,1,0,1");
  EXPECT_EQ(lines[4], "b,2,g,1,0,,,,1,1,0,1");

  // Before any run has metrics: the header alone.
  std::ostringstream empty;
  SummaryRow pending;
  pending.status = "pending";
  WriteSummaryStatsCsv(empty, spec, [&](std::size_t) -> const SummaryRow& { return pending; }, {});
  EXPECT_EQ(empty.str(), "case,duration,metric,n,mean,sd,ci95_low,ci95_high,ok,diverged,failed,pending\n");
}

}  // namespace
}  // namespace refshape::experiments
