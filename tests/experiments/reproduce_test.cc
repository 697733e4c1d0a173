// `refshape reproduce` end to end on a reduced suite (a few runs per figure), and the statistics its
// claims are computed with.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "reproduce/report.h"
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
  // The protocol of the five stages, one replicate each and no band: the report of report.h.
  std::string protocol = "stages:\n";
  for (const char* stage : {"fig4_k", "fig5_ko", "fig6_human", "strategies", "pareto"})
    protocol += std::string("  - {name: ") + stage + ", sweep: " + stage + ".yaml}\n";
  protocol += kTrendClaim;
  std::ofstream(dir_.path() / "suite" / "protocol.yaml") << protocol;
  const fs::path out = dir_.path() / "out";
  const refshape::testing::CliResult r = refshape::testing::RunRefshape(
      {"reproduce", "--suite", (dir_.path() / "suite").string(), "--out", out.string(), "--no-video", "--jobs", "2"});
  // Claims at 0.2 m/s have no data in the reduced suite, so the command still exits 0 (claims are
  // results, not errors); every run itself must have succeeded.
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"fig4.csv", "fig5.csv", "fig6_0.1.csv", "fig6_0.3.csv", "strategies.csv",
                        "pareto.csv", "report.md"})
    EXPECT_TRUE(fs::exists(out / f)) << f;

  // The Fig. 4 claim's rho is the Spearman correlation of the data in fig4.csv.
  const io::CsvText fig4 = io::ReadCsvText(out / "fig4.csv");
  ASSERT_EQ(fig4.rows.size(), 3u);
  std::vector<double> k, force;
  for (std::size_t i = 0; i < fig4.rows.size(); ++i) {
    k.push_back(fig4.Number(i, "strategy.shaper.k"));
    force.push_back(fig4.Number(i, "peak_force_true_sensors_any_axis"));
  }
  char expect[64];
  std::snprintf(expect, sizeof expect, "rho(k, peak force) = %.2f", Spearman(k, force));
  std::stringstream md;
  md << std::ifstream(out / "report.md").rdbuf();
  EXPECT_NE(md.str().find(std::string("lower k gives a lower peak contact force (wood, 0.1 m/s) | ") + expect),
            std::string::npos)
      << md.str();
  EXPECT_NE(md.str().find("| Fig. 6 | peak force in any direction <= 0.76 N at 0.1 m/s"), std::string::npos);
  EXPECT_NE(md.str().find("| box | 0.1 | none |"), std::string::npos);
  // One set of column names: every column of the figure CSVs that is not derived here (on_front,
  // knee) is a column of the stage's summary.csv, and holds that summary's cell.
  for (const auto& [csv, stage] : {std::pair<const char*, const char*>{"fig4.csv", "fig4_k"},
                                   {"fig5.csv", "fig5_ko"},
                                   {"strategies.csv", "strategies"},
                                   {"pareto.csv", "pareto"}}) {
    const io::CsvText data = io::ReadCsvText(out / csv);
    const io::CsvText summary = io::ReadCsvText(out / stage / "summary.csv");
    ASSERT_EQ(data.rows.size(), summary.rows.size()) << csv;
    for (const std::string& column : data.header) {
      if (column == "on_front" || column == "knee") continue;
      ASSERT_GE(summary.Column(column), 0) << csv << ": " << column << " is not a column of " << stage << "/summary.csv";
      if (std::string(csv) != "pareto.csv") {  // pareto.csv prints its numbers with 10 digits
        EXPECT_EQ(data.Text(0, column), summary.Text(0, column)) << csv << " " << column;
      }
    }
  }
  EXPECT_GE(io::ReadCsvText(out / "fig4.csv").Column("disp_normal_from_touch"), 0);
  // The labels the figures use, and the ISO/TS 15066 phases and every displacement reading.
  EXPECT_TRUE(fs::exists(out / "metrics_schema.json"));
  EXPECT_NE(md.str().find("| 0.3 | transient | "), std::string::npos) << md.str();
  EXPECT_NE(md.str().find("(`disp_normal_from_touch`) |"), std::string::npos);
  EXPECT_NE(md.str().find("peak true force on the robot \\|F\\| [N]"), std::string::npos);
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
             "axes:\n  - {key: obstacle.forearm.skin_stiffness, values: [100, 250]}\n");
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
  const double chosen_k0 = grid.Number(best, "obstacle.forearm.skin_stiffness");
  EXPECT_EQ(cal["chosen"]["parameters"]["obstacle.forearm.skin_stiffness"].as<double>(), chosen_k0);
  EXPECT_EQ(cal["chosen"]["readings"]["h.force"].as<double>(), grid.Number(best, "peak_force_measured_any_axis"));
  // ... and the calibrated stage ran with it (its set, and its runs' resolved scenarios).
  EXPECT_NE(read(out / "stages" / "human.yaml").find("obstacle.forearm.skin_stiffness: " + grid.Text(best, "obstacle.forearm.skin_stiffness") + "\n"),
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
}

}  // namespace
}  // namespace refshape::experiments
