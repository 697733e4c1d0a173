// `refshape reproduce` end to end on a reduced suite (a few runs per figure), and the statistics its
// claims are computed with.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "refshape/experiments/reproduce/report.h"
#include "refshape/io/csv.h"
#include "../cli/cli_test_util.h"

namespace refshape::experiments {
namespace {
namespace fs = std::filesystem;

TEST(Spearman, RanksWithTies) {
  EXPECT_NEAR(Spearman({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0, 1e-12);
  EXPECT_NEAR(Spearman({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0, 1e-12);
  EXPECT_NEAR(Spearman({1, 2, 3, 4, 5}, {1, 8, 27, 64, 125}), 1.0, 1e-12);  // monotone, not linear
  EXPECT_NEAR(Spearman({1, 2, 3, 4}, {1, 1, 2, 2}), 0.894427190999916, 1e-12);  // ties: mean ranks
  EXPECT_TRUE(std::isnan(Spearman({1, 2}, {1, 2})));
  EXPECT_TRUE(std::isnan(Spearman({1, 2, 3}, {5, 5, 5})));
}

TEST(Pareto, FrontAndKnee) {
  std::vector<ParetoPoint> p = {{1, 0, 1.0, 10.0}, {2, 0, 2.0, 4.0}, {3, 0, 3.0, 3.5},
                                {4, 0, 10.0, 1.0}, {5, 0, 3.0, 5.0}, {6, 0, std::numeric_limits<double>::quiet_NaN(), 0.1}};
  const int knee = MarkParetoFront(p);
  EXPECT_TRUE(p[0].on_front && p[1].on_front && p[2].on_front && p[3].on_front);
  EXPECT_FALSE(p[4].on_front);  // dominated by (2, 4)
  EXPECT_FALSE(p[5].on_front);  // no value
  EXPECT_EQ(knee, 1);           // (2, 4): farthest below the line from (1, 10) to (10, 1)
}

// A trend claim on stage fig4_k (a protocol has at least one claim).
const char* const kTrendClaim =
    "claims:\n"
    "  - id: fig4.force\n"
    "    figure: \"Fig. 4\"\n"
    "    claim: \"reducing k tends to minimizing the maximum contact force\"\n"
    "    quantity: \"peak force, high k minus low k\"\n"
    "    role: trend\n"
    "    stage: fig4_k\n"
    "    where: {trajectory.contact_velocity: 0.1}\n"
    "    trend: {axis: strategy.shaper.k, low_end: [10], plateau: [50], direction: 1}\n"
    "    readings:\n"
    "      - {metric: peak_force_measured, primary: true, argument: \"the norm\"}\n";

class ReproduceEndToEnd : public ::testing::Test {
 protected:
  void WriteSweep(const std::string& name, const std::string& base, const std::string& body) {
    std::ofstream(dir_.path() / "suite" / (name + ".yaml"))
        << "base: " << (fs::path(REFSHAPE_SOURCE_DIR) / "scenarios" / base).string() << "\n" << body;
  }
  refshape::testing::ScratchDir dir_{"reproduce_e2e"};
};

TEST_F(ReproduceEndToEnd, ReducedSuiteWritesDataReportAndClaimsFromTheData) {
  fs::create_directories(dir_.path() / "suite");
  const std::string quick = "set: {duration: 2.6, record.pose_rate: 0, record.decimation: 5}\n";
  WriteSweep("fig4_k", "wood_contact.yaml",
             quick + "axes:\n  - {key: trajectory.contact_velocity, values: [0.1]}\n"
                     "  - {key: strategy.shaper.k, values: [10, 50, 250]}\n");
  WriteSweep("fig5_ko", "wood_contact.yaml",
             quick + "axes:\n  - {key: trajectory.contact_velocity, values: [0.1]}\n"
                     "  - {key: strategy.shaper.ko, values: [10, 50, 250]}\n");
  WriteSweep("fig6_human", "human_contact.yaml",
             "set: {duration: 2.6, record.pose_rate: 0}\naxes:\n  - {key: trajectory.contact_velocity, values: [0.1, 0.3]}\n");
  WriteSweep("strategies", "paper/comparison_base.yaml",
             quick + "axes:\n  - {key: obstacle.type, values: [box]}\n  - {key: trajectory.contact_velocity, values: [0.1]}\n"
                     "  - {key: strategy.type, values: [shaper, none]}\n");
  WriteSweep("pareto", "wood_contact.yaml",
             quick + "axes:\n  - {key: strategy.shaper.k, values: [10, 50]}\n  - {key: strategy.shaper.ko, values: [10, 50]}\n");
  // The protocol of the five stages, one replicate each and no band: a trend claim on Fig. 4, a
  // value claim on Fig. 6 and the Pareto claim, each judged from its stage's summary.csv.
  std::string protocol = "stages:\n";
  for (const char* stage : {"fig4_k", "fig5_ko", "fig6_human", "strategies", "pareto"})
    protocol += std::string("  - {name: ") + stage + ", sweep: " + stage + ".yaml}\n";
  protocol += kTrendClaim;
  protocol +=
      "  - id: fig6.force.v0.3\n"
      "    figure: \"Fig. 6\"\n"
      "    claim: \"not exceeding 1.64N in any direction at 0.3m/s\"\n"
      "    quantity: \"peak measured force, largest single axis\"\n"
      "    role: prediction\n"
      "    stage: fig6_human\n"
      "    where: {trajectory.contact_velocity: 0.3}\n"
      "    paper: 1.64\n"
      "    tolerance: 0.15\n"
      "    readings:\n"
      "      - {metric: peak_force_measured_any_axis, primary: true, argument: \"in any direction\"}\n"
      "      - {metric: disp_normal_from_touch, magnitude: true}\n"
      "  - id: pareto.k50.ko50\n"
      "    figure: \"Figs. 4-5\"\n"
      "    claim: \"a very good compromise is achieved for k = 50\"\n"
      "    quantity: \"distance of (50, 50) to the front\"\n"
      "    role: trend\n"
      "    stage: pareto\n"
      "    where: {}\n"
      "    pareto: {point: {strategy.shaper.k: 50, strategy.shaper.ko: 50}, force_metric: peak_force_measured,\n"
      "             displacement_metric: disp_3d_from_detect, max_distance: 0.1}\n"
      "    readings:\n"
      "      - {metric: peak_force_measured, primary: true, argument: \"as in Figs. 4-5\"}\n";
  std::ofstream(dir_.path() / "suite" / "protocol.yaml") << protocol;
  const fs::path out = dir_.path() / "out";
  const refshape::testing::CliResult r = refshape::testing::RunRefshape(
      {"reproduce", "--suite", (dir_.path() / "suite").string(), "--out", out.string(), "--no-video", "--jobs", "2"});
  // A claim that FAILs is a result, not an error: the command exits 0 when every run succeeded.
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"fig4.csv", "fig5.csv", "fig6_0.1.csv", "fig6_0.3.csv", "fig6_summary.csv",
                        "strategies.csv", "pareto.csv", "claims.json", "report.md"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  // claims.json: one entry per claim x reading, each number computed from the stage's summary.csv.
  const YAML::Node claims = YAML::LoadFile((out / "claims.json").string())["claims"];
  ASSERT_TRUE(claims.IsSequence());
  ASSERT_EQ(claims.size(), 4u);  // the trend, the value claim's two readings, the Pareto claim
  const io::CsvText fig4 = io::ReadCsvText(out / "fig4_k" / "summary.csv");
  auto force_at = [&](double k) {
    for (std::size_t i = 0; i < fig4.rows.size(); ++i)
      if (fig4.Number(i, "strategy.shaper.k") == k) return fig4.Number(i, "peak_force_measured");
    return std::numeric_limits<double>::quiet_NaN();
  };
  const YAML::Node trend = claims[0];
  EXPECT_EQ(trend["id"].as<std::string>(), "fig4.force");
  EXPECT_EQ(trend["role"].as<std::string>(), "trend");
  EXPECT_TRUE(trend["paper"].IsNull());
  EXPECT_TRUE(trend["tolerance"].IsNull());
  EXPECT_DOUBLE_EQ(trend["ours"].as<double>(), force_at(50) - force_at(10));  // plateau - low end
  const io::CsvText fig6 = io::ReadCsvText(out / "fig6_human" / "summary.csv");
  double force03 = std::numeric_limits<double>::quiet_NaN(), touch03 = force03;
  for (std::size_t i = 0; i < fig6.rows.size(); ++i)
    if (fig6.Number(i, "trajectory.contact_velocity") == 0.3) {
      force03 = fig6.Number(i, "peak_force_measured_any_axis");
      touch03 = fig6.Number(i, "disp_normal_from_touch");
    }
  const YAML::Node value = claims[1];
  EXPECT_EQ(value["role"].as<std::string>(), "prediction");
  EXPECT_TRUE(value["primary"].as<bool>());
  EXPECT_DOUBLE_EQ(value["ours"].as<double>(), force03);
  EXPECT_NEAR(value["signed_error"].as<double>(), (force03 - 1.64) / 1.64, 1e-12);
  EXPECT_EQ(value["result"].as<std::string>(), std::abs(force03 - 1.64) <= 0.15 * 1.64 ? "PASS" : "FAIL");
  EXPECT_TRUE(value["ours_low"].IsNull());  // one replicate: no interval
  EXPECT_FALSE(claims[2]["primary"].as<bool>());
  EXPECT_DOUBLE_EQ(claims[2]["ours"].as<double>(), std::abs(touch03));  // `magnitude: true`
  EXPECT_EQ(claims[3]["id"].as<std::string>(), "pareto.k50.ko50");

  // report.md prints the claims' own numbers and the other tables.
  std::stringstream md;
  md << std::ifstream(out / "report.md").rdbuf();
  EXPECT_NE(md.str().find("reducing k tends to minimizing the maximum contact force"), std::string::npos) << md.str();
  EXPECT_NE(md.str().find("| box | 0.1 | none |"), std::string::npos) << md.str();
  // One set of column names: the figure CSVs name axes by key path and metrics by schema name.
  const io::CsvText data4 = io::ReadCsvText(out / "fig4.csv");
  ASSERT_EQ(data4.rows.size(), 3u);
  for (std::size_t i = 0; i < data4.rows.size(); ++i)  // one replicate: the mean is the run's value
    EXPECT_DOUBLE_EQ(data4.Number(i, "peak_force_measured_mean"), force_at(data4.Number(i, "strategy.shaper.k")));
  EXPECT_GE(io::ReadCsvText(out / "pareto.csv").Column("on_front"), 0);
  EXPECT_TRUE(fs::exists(out / "metrics_schema.json"));
  EXPECT_NE(md.str().find("| 0.3 | transient | "), std::string::npos) << md.str();
  EXPECT_NE(md.str().find("(`disp_normal_from_touch`) |"), std::string::npos);
  // Started again on the same folder, nothing is run twice (every sweep resumes complete).
  const refshape::testing::CliResult again = refshape::testing::RunRefshape(
      {"reproduce", "--suite", (dir_.path() / "suite").string(), "--out", out.string(), "--no-video"});
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("0 not run"), std::string::npos) << again.err;
}

// The protocol run on a tiny suite: a 2-point calibration, a replicated stage with a band of one
// unknown, a calibrated stage; the generated sweep files, the folders they fill, calibration.json's
// choice, the resume and the refusal of another protocol or scope in the same folder.
TEST_F(ReproduceEndToEnd, ATinyProtocolRunsCalibrationStagesAndBandsAndResumes) {
  const fs::path suite = dir_.path() / "suite";
  fs::create_directories(suite);
  const std::string quick = "set: {duration: 2.6, record.pose_rate: 0, record.decimation: 5}\n";
  WriteSweep("wood", "wood_contact.yaml",
             quick + "axes:\n  - {key: trajectory.contact_velocity, values: [0.1]}\n"
                     "  - {key: strategy.shaper.k, values: [10, 50]}\n");
  WriteSweep("human", "human_contact.yaml",
             quick + "axes:\n  - {key: trajectory.contact_velocity, values: [0.1, 0.3]}\n");
  WriteSweep("cal", "human_contact.yaml",
             "set: {duration: 2.6, record.pose_rate: 0, record.decimation: 5, trajectory.contact_velocity: 0.1}\n"
             "axes:\n  - {key: obstacle.forearm.skin_modulus, values: [2000, 8000]}\n");
  const std::string protocol =
      "stages:\n"
      "  - {name: wood, sweep: wood.yaml, replicates: 2, full_replicates: 3, band: {strategy.shaper.k: [10]}}\n"
      "  - {name: human, sweep: human.yaml, calibrated: true}\n"
      "calibration: {sweep: cal.yaml, targets: [h.force], applies_to: [human]}\n"
      "unknowns:\n"
      "  - {name: sensor_delay, key: sensor.delay, nominal: 0.005, low: 0.0, high: 0.03, stages: [wood],\n"
      "     source: \"an estimate\"}\n"
      "claims:\n"
      "  - id: w.force\n"
      "    figure: \"Fig. 4\"\n"
      "    claim: \"reducing k\"\n"
      "    quantity: \"peak force\"\n"
      "    role: trend\n"
      "    stage: wood\n"
      "    where: {trajectory.contact_velocity: 0.1}\n"
      "    trend: {axis: strategy.shaper.k, low_end: [10], plateau: [50], direction: 1}\n"
      "    readings:\n"
      "      - {metric: peak_force_measured, primary: true, argument: \"the norm\"}\n"
      "  - id: h.force\n"
      "    figure: \"Fig. 6\"\n"
      "    claim: \"0.76N\"\n"
      "    quantity: \"peak force in any direction\"\n"
      "    role: calibration\n"
      "    stage: human\n"
      "    where: {trajectory.contact_velocity: 0.1}\n"
      "    paper: 0.76\n"
      "    tolerance: 0.15\n"
      "    readings:\n"
      "      - {metric: peak_force_measured_any_axis, primary: true, argument: \"in any direction\"}\n";
  std::ofstream(suite / "protocol.yaml") << protocol;
  const fs::path out = dir_.path() / "out";
  const std::vector<std::string> args = {"reproduce", "--suite", suite.string(), "--out", out.string(),
                                         "--no-video", "--jobs", "2"};
  const refshape::testing::CliResult r = refshape::testing::RunRefshape(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // The generated sweep files: absolute bases, the scope's replicates, the band's cases, the
  // calibration's choice in the calibrated stage's set; no band for a stage without one.
  auto read = [](const fs::path& f) {
    std::stringstream s;
    s << std::ifstream(f).rdbuf();
    return s.str();
  };
  for (const char* f : {"calibration.yaml", "wood.yaml", "wood.band.yaml", "human.yaml"}) {
    ASSERT_TRUE(fs::exists(out / "stages" / f)) << f;
    const std::string text = read(out / "stages" / f);
    EXPECT_NE(text.find("base: \"" + (fs::path(REFSHAPE_SOURCE_DIR) / "scenarios").string()), std::string::npos)
        << f << ":\n" << text;
  }
  EXPECT_FALSE(fs::exists(out / "stages" / "human.band.yaml"));
  EXPECT_FALSE(fs::exists(out / "human.band"));
  EXPECT_NE(read(out / "stages" / "wood.yaml").find("replicates: 2\n"), std::string::npos);
  EXPECT_NE(read(out / "stages" / "wood.band.yaml")
                .find("replicates: 1\ncases:\n  sensor_delay.low:\n    sensor.delay: 0\n  sensor_delay.high:\n"
                      "    sensor.delay: 0.03\naxes:\n  - key: trajectory.contact_velocity\n    values: [0.1]\n"
                      "  - key: strategy.shaper.k\n    values: [10]\n"),
            std::string::npos)
      << read(out / "stages" / "wood.band.yaml");

  // The nominal stage: 2 points x 2 replicates, with statistics.
  const io::CsvText wood = io::ReadCsvText(out / "wood" / "summary.csv");
  ASSERT_EQ(wood.rows.size(), 4u);
  EXPECT_GE(wood.Column("replicate"), 0);
  EXPECT_TRUE(fs::exists(out / "wood" / "summary_stats.csv"));
  // The band: the unknown at each end, at the band's axis value only, one replicate.
  const io::CsvText band = io::ReadCsvText(out / "wood.band" / "summary.csv");
  ASSERT_EQ(band.rows.size(), 2u);
  EXPECT_EQ(band.Text(0, "case"), "sensor_delay.low");
  EXPECT_EQ(band.Text(1, "case"), "sensor_delay.high");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(band.Number(i, "strategy.shaper.k"), 10);
    EXPECT_EQ(band.Text(i, "status"), "ok");
  }
  EXPECT_LT(band.Column("replicate"), 0);
  // The delay reached the runs: the resolved points of the two ends.
  EXPECT_EQ(YAML::LoadFile((out / "wood.band" / "points" / "0000.yaml").string())["sensor"]["delay"].as<double>(), 0.0);
  EXPECT_EQ(YAML::LoadFile((out / "wood.band" / "points" / "0001.yaml").string())["sensor"]["delay"].as<double>(), 0.03);

  // calibration.json chose the grid point of least (ln(ours / paper))^2 in its summary.
  const io::CsvText grid = io::ReadCsvText(out / "calibration" / "summary.csv");
  ASSERT_EQ(grid.rows.size(), 2u);
  std::size_t best = 0;
  std::vector<double> objective;
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(grid.Text(i, "status"), "ok");
    const double e = std::log(grid.Number(i, "peak_force_measured_any_axis") / 0.76);
    objective.push_back(e * e);
    if (objective[i] < objective[best]) best = i;
  }
  ASSERT_NE(objective[0], objective[1]);  // the grid's points differ: the choice is a real one
  const YAML::Node cal = YAML::LoadFile((out / "calibration.json").string());
  EXPECT_EQ(cal["objective"].as<std::string>(), "sum_sq_log_error");
  EXPECT_EQ(cal["sweep"].as<std::string>(), "calibration");
  EXPECT_EQ(cal["points"].as<int>(), 2);
  EXPECT_EQ(cal["targets"][0].as<std::string>(), "h.force");
  EXPECT_EQ(cal["chosen"]["index"].as<std::size_t>(), best);
  EXPECT_EQ("runs/" + cal["chosen"]["run"].as<std::string>(), grid.Text(best, "run"));
  EXPECT_NEAR(cal["chosen"]["objective"].as<double>(), objective[best], 1e-12 * (1 + objective[best]));
  const double chosen_k0 = grid.Number(best, "obstacle.forearm.skin_modulus");
  EXPECT_EQ(cal["chosen"]["parameters"]["obstacle.forearm.skin_modulus"].as<double>(), chosen_k0);
  EXPECT_EQ(cal["chosen"]["readings"]["h.force"].as<double>(), grid.Number(best, "peak_force_measured_any_axis"));
  // ... and the calibrated stage ran with it (its set, and its runs' resolved scenarios).
  EXPECT_NE(read(out / "stages" / "human.yaml").find("obstacle.forearm.skin_modulus: " + grid.Text(best, "obstacle.forearm.skin_modulus") + "\n"),
            std::string::npos)
      << read(out / "stages" / "human.yaml");
  ASSERT_EQ(io::ReadCsvText(out / "human" / "summary.csv").rows.size(), 2u);
  EXPECT_EQ(YAML::LoadFile((out / "reproduce.json").string())["scope"].as<std::string>(), "default");

  // A generated file is a complete record: `refshape sweep` on it gives the same summary.
  const refshape::testing::CliResult rerun = refshape::testing::RunRefshape(
      {"sweep", (out / "stages" / "wood.band.yaml").string(), "--out", (dir_.path() / "rerun").string()});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_EQ(read(dir_.path() / "rerun" / "summary.csv"), read(out / "wood.band" / "summary.csv"));

  // Started again: every sweep resumes complete (nothing runs twice).
  const refshape::testing::CliResult again = refshape::testing::RunRefshape(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const char* line : {"2 runs (2 already complete", "4 runs (4 already complete"})
    EXPECT_NE(again.err.find(line), std::string::npos) << line << "\n" << again.err;
  EXPECT_EQ(again.err.find("already complete, "), std::string::npos) << again.err;  // nothing damaged
  std::size_t lines = 0;
  for (std::size_t at = 0; (at = again.err.find(" already complete)", at)) != std::string::npos; ++at) ++lines;
  EXPECT_EQ(lines, 4u) << again.err;  // calibration, wood, wood.band, human

  // Another protocol (more replicates) or the other scope in this folder: refused, nothing written.
  const auto before = refshape::testing::Snapshot(out);
  std::string changed = protocol;
  changed.replace(changed.find("replicates: 2"), 13, "replicates: 3");
  std::ofstream(suite / "protocol.yaml") << changed;
  const refshape::testing::CliResult refused = refshape::testing::RunRefshape(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("wood.yaml: was generated by an earlier reproduce from another protocol"), std::string::npos)
      << refused.err;
  std::ofstream(suite / "protocol.yaml") << protocol;
  std::vector<std::string> full = args;
  full.push_back("--full");
  const refshape::testing::CliResult wrong_scope = refshape::testing::RunRefshape(full);
  EXPECT_EQ(wrong_scope.exit_code, 2) << wrong_scope.err;
  EXPECT_NE(wrong_scope.err.find("key 'scope': value 'default' is not the scope asked for (full)"), std::string::npos)
      << wrong_scope.err;
  EXPECT_EQ(refshape::testing::Snapshot(out), before);

  // Admissible points only: a behaviour claim whose bound the best point's run misses (its force, a
  // bound between the two points' forces) leaves the other point, worse in objective, the choice;
  // calibration.json counts the inadmissible point and says the choice is at an end of its axis.
  const std::size_t other = 1 - best;
  const double f_best = grid.Number(best, "peak_force_measured_any_axis");
  const double f_other = grid.Number(other, "peak_force_measured_any_axis");
  const std::string bound = std::string(f_other > f_best ? "at_least: " : "at_most: ") + std::to_string(0.5 * (f_best + f_other));
  // (the calibration and the calibrated stage only: 4 runs)
  const std::string h_force = protocol.substr(protocol.find("  - id: h.force\n"));
  const std::string guarded =
      "stages:\n  - {name: human, sweep: human.yaml, calibrated: true}\n"
      "calibration: {sweep: cal.yaml, targets: [h.force], admissible: [h.behave], applies_to: [human]}\n"
      "claims:\n" + h_force +
      "  - id: h.behave\n    figure: \"Sec. III\"\n    claim: \"a bound\"\n    quantity: \"force\"\n"
      "    role: behaviour\n    stage: human\n    where: {}\n    readings:\n"
      "      - {metric: peak_force_measured_any_axis, primary: true, " + bound + ", argument: \"a bound\"}\n";
  const fs::path suite2 = dir_.path() / "suite2";
  fs::create_directories(suite2);
  for (const char* f : {"human.yaml", "cal.yaml"}) fs::copy_file(suite / f, suite2 / f);
  std::ofstream(suite2 / "protocol.yaml") << guarded;
  const fs::path out2 = dir_.path() / "out2";
  const refshape::testing::CliResult r2 = refshape::testing::RunRefshape(
      {"reproduce", "--suite", suite2.string(), "--out", out2.string(), "--no-video", "--jobs", "2"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const YAML::Node cal2 = YAML::LoadFile((out2 / "calibration.json").string());
  EXPECT_EQ(cal2["inadmissible"].as<int>(), 1);
  EXPECT_EQ(cal2["admissible"][0].as<std::string>(), "h.behave");
  EXPECT_EQ(cal2["chosen"]["index"].as<std::size_t>(), other);
  EXPECT_EQ(cal2["on_range_end"][0].as<std::string>(), "obstacle.forearm.skin_modulus");  // a 2-point axis
  EXPECT_EQ(cal["inadmissible"].as<int>(), 0);  // the first protocol lists none
}

// A categorical unknown (here the embedded controller's kind) runs one band case per value other
// than the nominal, named by value, and claims.json's rule names those cases.
TEST_F(ReproduceEndToEnd, ACategoricalUnknownRunsEachOtherValueNamedByValue) {
  const fs::path suite = dir_.path() / "suite";
  fs::create_directories(suite);
  WriteSweep("fig4_k", "wood_contact.yaml",
             "set: {duration: 2.6, record.pose_rate: 0, record.decimation: 5}\n"
             "axes:\n  - {key: trajectory.contact_velocity, values: [0.1]}\n"
             "  - {key: strategy.shaper.k, values: [10, 50]}\n");
  std::ofstream(suite / "protocol.yaml")
      << "stages:\n  - {name: fig4_k, sweep: fig4_k.yaml, band: {}}\n"
         "unknowns:\n"
         "  - {name: controller, key: controller.type, nominal: computed_torque,\n"
         "     values: [pd_gravity, computed_torque], stages: [fig4_k], source: \"the other embedded controller\"}\n"
      << kTrendClaim;
  const fs::path out = dir_.path() / "out";
  const refshape::testing::CliResult r = refshape::testing::RunRefshape(
      {"reproduce", "--suite", suite.string(), "--out", out.string(), "--no-video", "--jobs", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::stringstream band_file;
  band_file << std::ifstream(out / "stages" / "fig4_k.band.yaml").rdbuf();
  EXPECT_NE(band_file.str().find("cases:\n  controller.pd_gravity:\n    controller.type: pd_gravity\naxes:"),
            std::string::npos)
      << band_file.str();
  const io::CsvText band = io::ReadCsvText(out / "fig4_k.band" / "summary.csv");
  ASSERT_EQ(band.rows.size(), 2u);  // one case x the two k values
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(band.Text(i, "case"), "controller.pd_gravity");
    EXPECT_EQ(band.Text(i, "status"), "ok");
  }
  EXPECT_EQ(YAML::LoadFile((out / "fig4_k.band" / "points" / "0000.yaml").string())["controller"]["type"].as<std::string>(),
            "pd_gravity");
  const YAML::Node claims = YAML::LoadFile((out / "claims.json").string());
  const YAML::Node claim = claims["claims"][0];
  EXPECT_EQ(claim["band_unknowns"][0].as<std::string>(), "controller");
  ASSERT_TRUE(claim["band_low"].IsScalar());
  const std::string rule = claim["rule"].as<std::string>();
  EXPECT_NE(rule.find("controller.pd_gravity"), std::string::npos) << rule;
  EXPECT_EQ(rule.find(".low"), std::string::npos) << rule;
  std::stringstream report;
  report << std::ifstream(out / "report.md").rdbuf();
  EXPECT_NE(report.str().find("controller.pd_gravity"), std::string::npos);
  EXPECT_NE(report.str().find("A categorical unknown"), std::string::npos);
}

}  // namespace
}  // namespace refshape::experiments
