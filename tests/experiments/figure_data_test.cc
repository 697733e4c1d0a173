// WriteFigureData (experiments/reproduce/figure_data.h) on a synthetic reproduce folder: hand-made
// stage summaries (replicates, a band, a diverged run, R = 1 without summary_stats.csv) and real run
// folders for the Fig. 6 traces.
#include "refshape/experiments/reproduce/figure_data.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/run_folder/metrics.h"
#include "refshape/run_folder/writer.h"
#include "refshape/experiments/sweep/summary_stats.h"

namespace refshape::experiments {
namespace {
namespace fs = std::filesystem;

void WriteText(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

// A stage folder: summary.csv as given and the plan's axes (sweep.resolved.yaml).
void WriteStage(const fs::path& dir, const std::vector<std::string>& axes, const std::string& summary) {
  std::string plan = "format: refshape-sweep-2\naxes:\n";
  for (const std::string& a : axes) plan += "  - key: " + a + "\n    values: [\"1\"]\n";
  WriteText(dir / "sweep.resolved.yaml", plan);
  WriteText(dir / "summary.csv", summary);
}

Reading R(const std::string& metric, bool primary = false, bool magnitude = false) {
  Reading r;
  r.metric = metric;
  r.primary = primary;
  r.magnitude = magnitude;
  return r;
}

ProtocolStage Stage(const std::string& name, bool band) {
  ProtocolStage s;
  s.name = name;
  s.band = band;
  return s;
}

// The row of `t` whose columns equal `values` (as numbers); fails the test if there is none.
std::size_t RowWhere(const io::CsvText& t, const std::vector<std::pair<std::string, double>>& values) {
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    bool all = true;
    for (const auto& [c, v] : values) all = all && std::abs(t.Number(r, c) - v) < 1e-12;
    if (all) return r;
  }
  ADD_FAILURE() << "no row with the values asked for";
  return 0;
}

// A recorded run: approach along -y at 0.1 m/s, first touch at 0.3 s, detection at 0.32 s, 2 mm
// further into the obstacle, then 2.6 mm back, with a sideways drift after the touch; the recorded contact normal (into the robot) is
// `normal_into_robot`; `scale` multiplies the forces and the travel after the touch. Written as a
// real run folder; its metrics are returned.
run_folder::RunMetrics WriteRun(const fs::path& dir, const Eigen::Vector3d& normal_into_robot, double scale = 1.0) {
  run_folder::RunOutput o;
  o.info.strategy = "shaper";
  o.info.tool_version = "test";
  o.resolved_scenario_yaml = "seed: 1\n";
  o.record.joint_names = {"j1"};
  o.record.dt = 1e-3;
  const std::size_t n = 1500;
  o.record.Resize(n);
  double y = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    run_folder::TickSample& k = o.record.ticks[i];
    k.t = 1e-3 * static_cast<double>(i);
    if (k.t < 0.3 - 1e-9) y -= 1e-4;                                         // 0.1 m/s
    else if (k.t < 0.34 - 1e-9) y -= scale * 1e-4 * (0.34 - k.t) / 0.04;            // slows to a stop (~2 mm)
    else if (k.t < 0.6) y += 1e-5;                                          // backs off 2.6 mm
    k.s = {k.t > 0.3 ? 0.002 * std::sin(3 * (k.t - 0.3)) : 0.0, y, 0.5};    // sideways after the touch
    k.sn = k.sd = k.s;
    k.contact = k.t >= 0.3 - 1e-9 && k.t < 0.4;
    k.detected = k.t >= 0.32 - 1e-9;
    if (k.contact) {
      k.contact_normal = normal_into_robot;
      k.f_true = scale * Eigen::Vector3d(0.2, 3.0 * (k.t - 0.29), -0.1);
      k.f_meas = scale * Eigen::Vector3d(-0.3, 2.5 * (k.t - 0.29), 0.05);
    }
    k.penetration = k.contact ? 1e-4 : 0.0;
  }
  o.metrics = run_folder::ComputeMetrics(o.record, {});
  run_folder::WriteRunFolder(dir, o);
  return o.metrics;
}

std::string N(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

class FigureDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() / ("refshape_figure_data_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(out_);
    fs::create_directories(out_);
    in_.out = out_;
    in_.note = [this](const std::string& name) { noted_.push_back(name); };
    const std::string v = "trajectory.contact_velocity", k = "strategy.shaper.k", ko = "strategy.shaper.ko";
    // Fig. 4: 3 replicates; at (0.1, 5) one more run diverged with a huge force, one point all failed.
    WriteStage(out_ / "fig4_k", {v, k},
               "index,run,status," + v + "," + k + ",replicate,seed,peak_force_measured,disp_3d_from_detect\n"
               "0,runs/0000,ok,0.1,5,0,1,1.0,0.010\n"
               "1,runs/0001,ok,0.1,5,1,2,2.0,0.012\n"
               "2,runs/0002,ok,0.1,5,2,3,3.0,\n"
               "3,runs/0003,diverged: NaN in the state,0.1,5,3,4,1000,0.5\n"
               "4,runs/0004,ok,0.1,500,0,1,7.0,0.002\n"
               "5,runs/0005,ok,0.1,500,1,2,9.0,0.004\n"
               "6,runs/0006,\"failed: exit 1, no metrics\",0.1,50,0,1,,\n");
    WriteStage(out_ / "fig4_k.band", {v, k},
               "index,run,status,case," + v + "," + k + ",seed,peak_force_measured,disp_3d_from_detect\n"
               "0,runs/0000,ok,sensor_delay.low,0.1,5,1,0.5,0.011\n"
               "1,runs/0001,ok,sensor_delay.high,0.1,5,1,2.5,0.030\n"
               "2,runs/0002,diverged: x,dome_stiffness.low,0.1,5,1,-40,9\n");
    // Fig. 5: R = 1, no summary_stats.csv, no band.
    WriteStage(out_ / "fig5_ko", {v, ko},
               "index,run,status," + v + "," + ko + ",seed,peak_force_measured,disp_3d_from_detect\n"
               "0,runs/0000,ok,0.1,5,1,4.5,0.003\n"
               "1,runs/0001,ok,0.1,50,1,4.0,0.004\n");
    WriteStage(out_ / "pareto", {k, ko},
               "index,run,status," + k + "," + ko + ",peak_force_measured,disp_3d_from_detect\n"
               "0,runs/0000,ok,5,5,1,0.010\n"
               "1,runs/0001,ok,5,50,2,0.012\n"
               "2,runs/0002,ok,50,5,3,0.006\n"
               "3,runs/0003,ok,50,50,2.5,0.004\n"
               "4,runs/0004,ok,500,5,6,0.003\n"
               "5,runs/0005,ok,500,50,7,0.0035\n");
    WriteStage(out_ / "strategies", {"obstacle.type", v, "strategy.type"},
               "index,run,status,obstacle.type," + v + ",strategy.type,peak_force_true_robot,disp_3d_from_detect\n"
               "0,runs/0000,ok,box,0.1,shaper,10,0.01\n"
               "1,runs/0001,ok,box,0.1,float,3,0.9\n");

    p_.stages = {Stage("fig4_k", true), Stage("fig5_ko", false), Stage("fig6_human", true), Stage("strategies", false),
                 Stage("pareto", false)};
    ProtocolClaim f4;
    f4.id = "fig4.force.v0.1";
    f4.figure = "Fig. 4";
    f4.stage = "fig4_k";
    f4.role = ClaimRole::kTrend;
    f4.readings = {R("peak_force_measured", true), R("disp_3d_from_detect")};
    ProtocolClaim pareto;
    pareto.id = "pareto.k50.ko50";
    pareto.figure = "Figs. 4-5";
    pareto.stage = "pareto";
    pareto.role = ClaimRole::kTrend;
    pareto.pareto = ParetoTest{{{k, 50}, {ko, 50}}, "peak_force_measured", "disp_3d_from_detect", 0.1};
    pareto.readings = {R("peak_force_measured", true)};
    p_.claims = {f4, pareto};
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(out_, ec);
  }
  // Fig. 6: two velocities, 2 replicates at 0.1 (replicate 0 listed second), one at 0.3; a band.
  void WriteHumanStage(const Eigen::Vector3d& normal_into_robot) {
    const fs::path dir = out_ / "fig6_human";
    m1_ = WriteRun(dir / "runs" / "0001", normal_into_robot, 2.0);
    m0_ = WriteRun(dir / "runs" / "0002", normal_into_robot);
    WriteRun(dir / "runs" / "0003", normal_into_robot);
    WriteRun(dir / "runs" / "0004", normal_into_robot);
    const std::string v = "trajectory.contact_velocity";
    auto row = [&](const std::string& i, const std::string& run, const std::string& v_text, int rep,
                   const run_folder::RunMetrics& m, double force) {
      return i + "," + run + ",ok," + v_text + "," + std::to_string(rep) + "," + N(m.t_contact) + "," +
             N(m.t_detect) + "," + N(force) + "," + N(m.disp_3d_from_detect) + "," + N(m.disp_normal_from_detect) +
             "," + N(m.disp_normal_from_touch) + "\n";
    };
    const std::string head = "index,run,status," + v + ",replicate,t_contact,t_detect,peak_force_measured_any_axis,"
                             "disp_3d_from_detect,disp_normal_from_detect,disp_normal_from_touch\n";
    WriteStage(dir, {v},
               head + row("1", "runs/0001", "0.1", 1, m1_, 0.8) + row("0", "runs/0002", "0.1", 0, m0_, 0.7) +
                   "2,runs/0003,ok,0.3,0,0.1,0.12,1.5,0.02,-0.003,-0.005\n"
                   "3,runs/0004,ok,0.3,1,0.1,0.12,1.7,0.03,-0.004,-0.007\n");
    WriteStage(out_ / "fig6_human.band", {v},
               "index,run,status,case," + v + ",peak_force_measured_any_axis,disp_normal_from_touch\n"
               "0,runs/0000,ok,forearm_support.low,0.3,2.0,0.001\n"
               "1,runs/0001,ok,forearm_support.high,0.3,1.2,-0.009\n");
    ProtocolClaim c;
    c.id = "fig6.force.v0.3";
    c.figure = "Fig. 6";
    c.stage = "fig6_human";
    c.role = ClaimRole::kPrediction;
    c.where = {{v, 0.3}};
    c.paper = 1.64;
    c.tolerance = 0.15;
    c.readings = {R("peak_force_measured_any_axis", true), R("disp_normal_from_touch", false, true)};
    p_.claims.push_back(c);
  }

  fs::path out_;
  ReportInputs in_;
  Protocol p_;
  std::vector<std::string> noted_;
  run_folder::RunMetrics m0_{}, m1_{};
};

TEST_F(FigureDataTest, SweepFiguresHoldTheMeanIntervalAndBandOfEveryReadingOverOkRunsOnly) {
  p_.stages.erase(p_.stages.begin() + 2);  // no Fig. 6 stage: that figure is skipped
  WriteFigureData(p_, in_);
  const io::CsvText t = io::ReadCsvText(out_ / "fig4.csv");
  const std::size_t r = RowWhere(t, {{"trajectory.contact_velocity", 0.1}, {"strategy.shaper.k", 5}});
  // The diverged run (force 1000) is counted, not averaged.
  EXPECT_EQ(t.Text(r, "runs"), "4");
  EXPECT_EQ(t.Text(r, "ok"), "3");
  EXPECT_DOUBLE_EQ(t.Number(r, "peak_force_measured_mean"), 2.0);
  const double half = StudentT975(2) * 1.0 / std::sqrt(3.0);  // sd of {1, 2, 3} is 1
  EXPECT_NEAR(t.Number(r, "peak_force_measured_ci95_low"), 2.0 - half, 1e-12);
  EXPECT_NEAR(t.Number(r, "peak_force_measured_ci95_high"), 2.0 + half, 1e-12);
  EXPECT_EQ(t.Text(r, "peak_force_measured_n"), "3");
  // The band: min / max over the nominal mean and the ok band runs at the point (not the diverged -40).
  EXPECT_DOUBLE_EQ(t.Number(r, "peak_force_measured_band_low"), 0.5);
  EXPECT_DOUBLE_EQ(t.Number(r, "peak_force_measured_band_high"), 2.5);
  // A run without the metric is not a zero: the displacement's n is 2.
  EXPECT_EQ(t.Text(r, "disp_3d_from_detect_n"), "2");
  EXPECT_DOUBLE_EQ(t.Number(r, "disp_3d_from_detect_mean"), 0.011);
  EXPECT_DOUBLE_EQ(t.Number(r, "disp_3d_from_detect_band_low"), 0.011);  // the mean is the band's low end
  EXPECT_DOUBLE_EQ(t.Number(r, "disp_3d_from_detect_band_high"), 0.030);
  // No band run at k = 500: no band; the all-failed point: no mean, n = 0.
  const std::size_t r500 = RowWhere(t, {{"strategy.shaper.k", 500}});
  EXPECT_DOUBLE_EQ(t.Number(r500, "peak_force_measured_mean"), 8.0);
  EXPECT_EQ(t.Text(r500, "peak_force_measured_band_low"), "");
  const std::size_t r50 = RowWhere(t, {{"strategy.shaper.k", 50}});
  EXPECT_EQ(t.Text(r50, "ok"), "0");
  EXPECT_EQ(t.Text(r50, "peak_force_measured_mean"), "");
  EXPECT_EQ(t.Text(r50, "peak_force_measured_n"), "0");
  EXPECT_EQ(t.rows.size(), 3u);

  // R = 1 without summary_stats.csv: the run's value, no interval; Fig. 5 shows Fig. 4's readings.
  const io::CsvText f5 = io::ReadCsvText(out_ / "fig5.csv");
  const std::size_t q = RowWhere(f5, {{"strategy.shaper.ko", 5}});
  EXPECT_DOUBLE_EQ(f5.Number(q, "peak_force_measured_mean"), 4.5);
  EXPECT_DOUBLE_EQ(f5.Number(q, "disp_3d_from_detect_mean"), 0.003);
  EXPECT_EQ(f5.Text(q, "peak_force_measured_ci95_low"), "");
  EXPECT_EQ(f5.Text(q, "peak_force_measured_ci95_high"), "");
  EXPECT_EQ(f5.Text(q, "peak_force_measured_n"), "1");
  EXPECT_EQ(f5.Text(q, "peak_force_measured_band_low"), "");

  // Every file noted before it was written, and nothing else in the folder.
  const std::set<std::string> noted(noted_.begin(), noted_.end());
  EXPECT_EQ(noted, (std::set<std::string>{"fig4.csv", "fig5.csv", "strategies.csv", "pareto.csv",
                                          "metrics_schema.json"}));
  for (const auto& e : fs::directory_iterator(out_))
    if (!e.is_directory()) EXPECT_TRUE(noted.count(e.path().filename().string())) << e.path();
}

TEST_F(FigureDataTest, ParetoMarksTheFrontTheKneeItsEdgeAndThePapersPoint) {
  p_.stages.erase(p_.stages.begin() + 2);
  WriteFigureData(p_, in_);
  const io::CsvText t = io::ReadCsvText(out_ / "pareto.csv");
  ASSERT_EQ(t.rows.size(), 6u);
  EXPECT_EQ(t.header[0], "strategy.shaper.k");
  EXPECT_EQ(t.header[1], "strategy.shaper.ko");
  // The front of (force, displacement) minimised: (1, .010), (2.5, .004), (6, .003); (2, .012) is
  // dominated by (1, .010), (3, .006) by (2.5, .004).
  std::set<std::pair<double, double>> front;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (t.Text(r, "on_front") == "1") front.insert({t.Number(r, "strategy.shaper.k"), t.Number(r, "strategy.shaper.ko")});
  EXPECT_EQ(front, (std::set<std::pair<double, double>>{{5, 5}, {50, 50}, {500, 5}}));
  const std::size_t knee = RowWhere(t, {{"strategy.shaper.k", 50}, {"strategy.shaper.ko", 50}});
  EXPECT_EQ(t.Text(knee, "knee"), "1");
  EXPECT_EQ(t.Text(knee, "paper_point"), "1");
  EXPECT_DOUBLE_EQ(t.Number(knee, "peak_force_measured_mean"), 2.5);
  EXPECT_DOUBLE_EQ(t.Number(knee, "disp_3d_from_detect_mean"), 0.004);
  // ko = 50 is the grid's largest ko: the knee is on its edge.
  EXPECT_EQ(t.Text(knee, "knee_on_edge"), "1");
  EXPECT_EQ(t.Text(RowWhere(t, {{"strategy.shaper.k", 5}, {"strategy.shaper.ko", 5}}), "paper_point"), "0");
  // The strategies as the sweep has them, a column the summary lacks left empty.
  const io::CsvText s = io::ReadCsvText(out_ / "strategies.csv");
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_EQ(s.Text(1, "strategy.type"), "float");
  EXPECT_DOUBLE_EQ(s.Number(1, "disp_3d_from_detect"), 0.9);
  EXPECT_EQ(s.Text(1, "peak_force_measured"), "");
}

TEST_F(FigureDataTest, HumanContactTracesAreTheFirstReplicatesAndMatchItsMetrics) {
  WriteHumanStage({0, 1, 0});  // the approach is along -y: the normal into the obstacle is -y
  WriteFigureData(p_, in_);
  const io::CsvText t = io::ReadCsvText(out_ / "fig6_0.1.csv");
  // From 0.1 s before the first touch (0.3 s) to 1 s after, every 1 ms tick.
  ASSERT_EQ(t.rows.size(), 1101u);
  EXPECT_NEAR(t.Number(0, "t_since_contact"), -0.1, 1e-9);
  EXPECT_NEAR(t.Number(t.rows.size() - 1, "t_since_contact"), 1.0, 1e-9);
  double max_any = 0, max_3d = 0, ext_touch = 0, ext_detect = 0, max_lat = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const double fx = t.Number(r, "f_x"), fy = t.Number(r, "f_y"), fz = t.Number(r, "f_z");
    EXPECT_DOUBLE_EQ(t.Number(r, "f_any_axis"), std::max({std::abs(fx), std::abs(fy), std::abs(fz)}));
    EXPECT_NEAR(t.Number(r, "ft_norm"), std::hypot(t.Number(r, "ft_x"), t.Number(r, "ft_y"), t.Number(r, "ft_z")),
                1e-12);
    max_any = std::max(max_any, t.Number(r, "f_any_axis"));
    const double since = t.Number(r, "t_since_contact");
    if (since < 0.02 - 1e-9) {
      EXPECT_EQ(t.Text(r, "disp_3d_from_detect"), "") << since;  // before detection
    } else {
      max_3d = std::max(max_3d, t.Number(r, "disp_3d_from_detect"));
      const double d = t.Number(r, "disp_normal_from_detect");
      if (std::abs(d) > std::abs(ext_detect)) ext_detect = d;
      max_lat = std::max(max_lat, t.Number(r, "disp_lateral_from_detect"));
    }
    if (since < -1e-9) {
      EXPECT_EQ(t.Text(r, "disp_normal_from_touch"), "");
    } else {
      const double d = t.Number(r, "disp_normal_from_touch");
      if (std::abs(d) > std::abs(ext_touch)) ext_touch = d;
    }
  }
  // The traces' extremes are the first replicate's (runs/0002) metrics, not the other replicate's.
  ASSERT_GT(std::abs(m1_.measured.AnyAxis() - m0_.measured.AnyAxis()), 0.1);
  ASSERT_GT(std::abs(m1_.disp_normal_from_touch - m0_.disp_normal_from_touch), 1e-4);
  EXPECT_NEAR(max_any, m0_.measured.AnyAxis(), 1e-9);
  EXPECT_NEAR(max_3d, m0_.disp_3d_from_detect, 1e-9);
  EXPECT_NEAR(ext_touch, m0_.disp_normal_from_touch, 1e-9);
  EXPECT_GT(ext_touch, 1e-3);  // into the obstacle: positive
  EXPECT_NEAR(ext_detect, m0_.disp_normal_from_detect, 1e-9);
  EXPECT_LT(ext_detect, -1e-3);  // backed off after the detection
  EXPECT_NEAR(max_lat, m0_.disp_lateral_from_detect, 1e-9);
}

TEST_F(FigureDataTest, HumanContactSummaryHasEveryReadingWithIntervalBandAndPaper) {
  WriteHumanStage({0, 1, 0});
  WriteFigureData(p_, in_);
  const io::CsvText s = io::ReadCsvText(out_ / "fig6_summary.csv");
  ASSERT_EQ(s.rows.size(), 2u);
  EXPECT_EQ(s.Text(0, "claim"), "fig6.force.v0.3");
  EXPECT_EQ(s.Text(0, "role"), "prediction");
  EXPECT_EQ(s.Text(0, "metric"), "peak_force_measured_any_axis");
  EXPECT_EQ(s.Text(0, "primary"), "1");
  EXPECT_DOUBLE_EQ(s.Number(0, "trajectory.contact_velocity"), 0.3);
  EXPECT_DOUBLE_EQ(s.Number(0, "paper"), 1.64);
  EXPECT_DOUBLE_EQ(s.Number(0, "tolerance"), 0.15);
  EXPECT_DOUBLE_EQ(s.Number(0, "mean"), 1.6);
  const double half = StudentT975(1) * std::sqrt(0.02) / std::sqrt(2.0);  // sd of {1.5, 1.7}
  EXPECT_NEAR(s.Number(0, "ci95_low"), 1.6 - half, 1e-12);
  EXPECT_NEAR(s.Number(0, "ci95_high"), 1.6 + half, 1e-12);
  EXPECT_DOUBLE_EQ(s.Number(0, "band_low"), 1.2);
  EXPECT_DOUBLE_EQ(s.Number(0, "band_high"), 2.0);
  // A magnitude reading: |M| per run, then the statistics and the band (|-0.009| is its top).
  EXPECT_EQ(s.Text(1, "magnitude"), "1");
  EXPECT_DOUBLE_EQ(s.Number(1, "mean"), 0.006);
  EXPECT_DOUBLE_EQ(s.Number(1, "band_low"), 0.001);
  EXPECT_DOUBLE_EQ(s.Number(1, "band_high"), 0.009);
  EXPECT_TRUE(fs::exists(out_ / "fig6_0.3.csv"));
}

TEST_F(FigureDataTest, ANormalTheApproachDoesNotReproduceLeavesTheNormalTracesEmpty) {
  WriteHumanStage(Eigen::Vector3d(0.6, 0.8, 0));  // an oblique surface: the approach is not its normal
  WriteFigureData(p_, in_);
  const io::CsvText t = io::ReadCsvText(out_ / "fig6_0.1.csv");
  ASSERT_EQ(t.rows.size(), 1101u);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    EXPECT_EQ(t.Text(r, "disp_normal_from_touch"), "");
    EXPECT_EQ(t.Text(r, "disp_normal_from_detect"), "");
    EXPECT_EQ(t.Text(r, "disp_lateral_from_detect"), "");
  }
  EXPECT_NE(t.Text(t.rows.size() - 1, "disp_3d_from_detect"), "");  // the 3-D trace needs no normal
}

TEST_F(FigureDataTest, AMissingStageIsAnInputErrorNamingItsSummary) {
  fs::remove_all(out_ / "fig5_ko");
  p_.stages.erase(p_.stages.begin() + 2);
  try {
    WriteFigureData(p_, in_);
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find((out_ / "fig5_ko" / "summary.csv").string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out_ / "fig5.csv"));
}

}  // namespace
}  // namespace refshape::experiments
