// `refshape plot` and `refshape compare` as a user runs them, on real short runs and a small sweep:
// the figures (PNG signature, SVG text with the labels of the differing keys), the errors (exit 2,
// one line naming the allowed names), a missing matplotlib (exit 1 naming python3-matplotlib), the
// comparison table in each format against metrics.json, and the run folder's columns.json and
// obstacle columns.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "refshape/experiments/analysis/plot.h"
#include "refshape/experiments/analysis/run_set.h"
#include "cli_test_util.h"
#include "refshape/io/csv.h"
#include "refshape/io/number_text.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/schema.h"
#include "refshape/experiments/sweep/run_summary.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

// Three 2.4 s wood runs (first touch at 2.02 s): k = 20, k = 50, and k = 20 with ko = 20.
struct ThreeRuns {
  explicit ThreeRuns(const std::string& name) : dir(name) {
    const std::vector<std::vector<std::string>> sets = {
        {"strategy.shaper.k=20"}, {"strategy.shaper.k=50"}, {"strategy.shaper.k=20", "strategy.shaper.ko=20"}};
    for (std::size_t i = 0; i < sets.size(); ++i) {
      std::vector<std::string> args = {"run", kWood, "--set", "duration=2.4"};
      for (const std::string& s : sets[i]) args.insert(args.end(), {"--set", s});
      runs.push_back((dir / std::string(1, static_cast<char>('a' + i))).string());
      args.insert(args.end(), {"--out", runs.back()});
      const CliResult r = RunRefshape(args);
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
  }
  ScratchDir dir;
  std::vector<std::string> runs;
  const std::vector<std::string> labels = {"shaper.k=20, shaper.ko=50", "shaper.k=50, shaper.ko=50",
                                           "shaper.k=20, shaper.ko=20"};
};

std::vector<std::string> Args(std::vector<std::string> head, const std::vector<std::string>& runs,
                              const std::vector<std::string>& tail) {
  head.insert(head.end(), runs.begin(), runs.end());
  head.insert(head.end(), tail.begin(), tail.end());
  return head;
}

void ExpectOneLineExit2(const CliResult& r, const std::vector<std::string>& must) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // exactly one line
  for (const std::string& m : must) EXPECT_NE(r.err.find(m), std::string::npos) << m << "\n" << r.err;
}

bool IsPng(const std::string& bytes) { return bytes.size() > 1000 && bytes.rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

TEST(PlotCli, TracesOfRunsAsPngAndSvgLabelledByTheKeysInWhichTheyDiffer) {
  ThreeRuns t("plot_traces");
  const CliResult png = RunRefshape(Args({"plot"}, t.runs, {"--out", (t.dir / "fig" / "t.png").string()}));
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_NE(png.err.find("refshape plot: 3 runs, 4 panels, labelled by strategy.shaper.k, strategy.shaper.ko -> "),
            std::string::npos)
      << png.err;
  EXPECT_TRUE(IsPng(t.dir.Read("fig/t.png")));
  // Options may come before the folders (each --y takes one value).
  const CliResult svg = RunRefshape(Args({"plot", "--y", "f_z"}, t.runs,
                                         {"--out", (t.dir / "fig" / "t.svg").string(), "--y", "fo_norm", "--x",
                                          "t_since_contact", "--from", "-0.05", "--to", "0.3"}));
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  const std::string text = t.dir.Read("fig/t.svg");
  ASSERT_GT(text.size(), 1000u);
  for (const std::string& label : t.labels) EXPECT_NE(text.find(label), std::string::npos) << label;
  for (const char* axis : {"f_z [N]", "|fo| [N]", "time since first contact [s]"})
    EXPECT_NE(text.find(axis), std::string::npos) << axis;
  EXPECT_EQ(text.find("duration="), std::string::npos);  // the same in every run: not a label
  // The figures and nothing else (no temporary file) in the output folder.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(t.dir / "fig")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"t.png", "t.svg"}));
  // --marks: each run's first touch and detection from its metrics.json, and the board's face on
  // the s_y panel (wood_contact: the box's centre y -0.023, 0.02 thick, approached from +y: the face
  // 0.01 above the centre, at y = -0.013).
  experiments::PlotOptions o;
  o.inputs = t.runs;
  o.out = (t.dir / "m.png").string();
  o.marks = true;
  const YAML::Node spec = YAML::Load(experiments::PlotSpecJson(o));
  ASSERT_TRUE(spec["marks"].as<bool>());
  ASSERT_EQ(spec["panels"].size(), 4u);  // ft_norm, s_x, s_y, s_z
  for (std::size_t i = 0; i < t.runs.size(); ++i) {
    const YAML::Node run = spec["runs"][i];
    const YAML::Node metrics = YAML::LoadFile(t.runs[i] + "/metrics.json");
    EXPECT_EQ(run["t_contact"].as<double>(), metrics["t_contact"].as<double>()) << i;
    EXPECT_EQ(run["t_detect"].as<double>(), metrics["t_detect"].as<double>()) << i;
    EXPECT_TRUE(run["surfaces"][0].IsNull());  // the force panel
    EXPECT_TRUE(run["surfaces"][1].IsNull());  // s_x, s_z: along the face, no surface
    EXPECT_TRUE(run["surfaces"][3].IsNull());
    EXPECT_EQ(run["surfaces"][2]["column"].as<std::string>(), "obstacle_y");
    EXPECT_NEAR(run["surfaces"][2]["offset"].as<double>(), 0.01, 1e-15);
  }
  const CliResult marked = RunRefshape(Args({"plot", "--marks"}, t.runs, {"--out", (t.dir / "m.svg").string()}));
  ASSERT_EQ(marked.exit_code, 0) << marked.err;
  for (const char* label : {"first touch", "detection", "obstacle surface"})
    EXPECT_NE(t.dir.Read("m.svg").find(label), std::string::npos) << label;
  ExpectOneLineExit2(RunRefshape(Args({"plot", "--marks", "--x", "s_y"}, t.runs, {"--out", (t.dir / "n.png").string()})),
                     {"--marks: value 's_y'", "allowed: --marks with --x t or t_since_contact"});
  // One run alone: labelled by its folder name, its series by their names.
  const CliResult one = RunRefshape({"plot", t.runs[0], "--y", "s", "--out", (t.dir / "one.svg").string()});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.err.find("1 run, 3 panels, labelled by folder name"), std::string::npos) << one.err;
  EXPECT_NE(t.dir.Read("one.svg").find("s_y [m]"), std::string::npos);
}

TEST(PlotCli, BadInputIsExitTwoWithOneLineNamingWhatIsAllowed) {
  ThreeRuns t("plot_bad");
  const std::string out = (t.dir / "x.png").string();
  // An unknown quantity: every column of columns.json, the vectors and their norms are named.
  ExpectOneLineExit2(RunRefshape(Args({"plot"}, t.runs, {"--y", "fx", "--out", out})),
                     {"--y: value 'fx' is not a quantity of " + t.runs[0] + "/timeseries.csv",
                      "allowed: a column of columns.json (t, sn_x,", "tau_lwr_a6, obstacle_x,",
                      "obstacle_v_z, obstacle_rot_x,", "obstacle_w_z, z_x, z_y, z_z, if_x, if_y, if_z)",
                      "a vector (sn, sd, s, f, ft, fo, obstacle, obstacle_v, obstacle_rot, obstacle_w, z, if)",
                      "ft_norm"});
  ExpectOneLineExit2(RunRefshape(Args({"plot"}, t.runs, {"--x", "time", "--out", out})),
                     {"--x: value 'time' is not a column of", "allowed: t (default), t_since_contact, t, sn_x"});
  ExpectOneLineExit2(RunRefshape(Args({"plot"}, t.runs, {"--out", (t.dir / "x.pdf").string()})),
                     {"--out: value '", "x.pdf' is not a figure format", "allowed: a file name ending in .png or .svg"});
  ExpectOneLineExit2(RunRefshape(Args({"plot"}, t.runs, {"--hue", "k", "--out", out})), {"--hue", "is for a sweep folder"});
  ExpectOneLineExit2(RunRefshape({"plot", (t.dir / "nowhere").string(), "--out", out}), {"nowhere: is not a folder"});
  // A run without contact has no time since contact.
  const std::string early = (t.dir / "early").string();
  ASSERT_EQ(RunRefshape({"run", kWood, "--set", "duration=0.3", "--out", early}).exit_code, 0);
  ExpectOneLineExit2(RunRefshape({"plot", early, "--x", "t_since_contact", "--out", out}),
                     {"early/metrics.json: --x: value 't_since_contact' is undefined: the run has no contact"});
  // A damaged folder is refused before anything is drawn.
  std::string metrics = t.dir.Read("b/metrics.json");
  metrics[metrics.size() / 2] ^= 0x01;
  t.dir.Write("b/metrics.json", metrics);
  ExpectOneLineExit2(RunRefshape(Args({"plot"}, t.runs, {"--out", out})),
                     {t.runs[1] + "/metrics.json: CRC-32 ", "run the scenario again"});
  ExpectOneLineExit2(RunRefshape(Args({"compare"}, t.runs, {})), {t.runs[1] + "/metrics.json: CRC-32 "});
  EXPECT_FALSE(fs::exists(out));
}

TEST(PlotCli, WithoutMatplotlibItExitsOneNamingThePackageAndWritesNothing) {
  ThreeRuns t("plot_nompl");
  const std::string out = (t.dir / "x.png").string();
  ::setenv("REFSHAPE_PYTHON", "/bin/false", 1);  // a "python" that cannot import matplotlib
  const CliResult r = RunRefshape({"plot", t.runs[0], "--out", out});
  ::unsetenv("REFSHAPE_PYTHON");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no python3 with matplotlib (tried /bin/false (from REFSHAPE_PYTHON)): install "
                       "python3-matplotlib"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  // The plotting module itself says the same when run by a Python without it (-S: no site packages).
  const std::string script = std::string(REFSHAPE_SOURCE_DIR) + "/scripts/refshape_plot.py";
  const std::string cmd = "/usr/bin/python3 -S '" + script + "' /dev/null 2>'" + (t.dir / "err").string() + "'";
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
  EXPECT_NE(t.dir.Read("err").find("matplotlib is missing: install python3-matplotlib"), std::string::npos)
      << t.dir.Read("err");
}

// A 2 x 2 sweep of 2.4 s wood runs over k and ko.
struct SmallSweep {
  explicit SmallSweep(const std::string& name) : dir(name) {
    dir.Write("s.yaml", "base: " + kWood +
                            "\nset: {duration: 2.4, record.pose_rate: 0}\naxes:\n"
                            "  - {key: strategy.shaper.k, values: [10, 50]}\n"
                            "  - {key: strategy.shaper.ko, values: [20, 50]}\n");
    out = (dir / "sw").string();
    const CliResult r = RunRefshape({"sweep", (dir / "s.yaml").string(), "--out", out, "--jobs", "2"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  ScratchDir dir;
  std::string out;
};

TEST(PlotCli, ASweepGivesAHeatmapOfTwoAxesAndLinesByHue) {
  SmallSweep s("plot_sweep");
  const std::string heat = (s.dir / "heat.png").string();
  const CliResult h = RunRefshape({"plot", s.out, "--x", "strategy.shaper.k", "--x", "strategy.shaper.ko", "--y",
                                   "peak_force_true_sensors", "--out", heat});
  ASSERT_EQ(h.exit_code, 0) << h.err;
  EXPECT_NE(h.err.find("4 rows of " + s.out + "/summary.csv, a heatmap over strategy.shaper.k x strategy.shaper.ko"),
            std::string::npos)
      << h.err;
  EXPECT_TRUE(IsPng(s.dir.Read("heat.png")));
  // The heatmap's cells are summary.csv's values: row = ko, column = k.
  experiments::PlotOptions o;
  o.inputs = {s.out};
  o.out = heat;
  o.x = {"strategy.shaper.k", "strategy.shaper.ko"};
  o.y = {"peak_force_true_sensors"};
  const YAML::Node spec = YAML::Load(experiments::PlotSpecJson(o));
  EXPECT_EQ(spec["kind"].as<std::string>(), "heatmap");
  // The axes carry the units the scenario schema declares for their keys.
  EXPECT_EQ(spec["x_label"].as<std::string>(), "strategy.shaper.k [N\u00b7s/m]");
  EXPECT_EQ(spec["y_label"].as<std::string>(), "strategy.shaper.ko [1/(N\u00b7s)]");
  EXPECT_EQ(spec["x_ticks"].as<std::vector<std::string>>(), (std::vector<std::string>{"10", "50"}));
  EXPECT_EQ(spec["y_ticks"].as<std::vector<std::string>>(), (std::vector<std::string>{"20", "50"}));
  const io::CsvText summary = io::ReadCsvText(fs::path(s.out) / "summary.csv");
  ASSERT_EQ(summary.rows.size(), 4u);
  for (std::size_t r = 0; r < 4; ++r) {
    const int xi = summary.Text(r, "strategy.shaper.k") == "10" ? 0 : 1;
    const int yi = summary.Text(r, "strategy.shaper.ko") == "20" ? 0 : 1;
    const double cell = spec["panels"][0]["values"][yi][xi].as<double>();
    EXPECT_EQ(cell, summary.Number(r, "peak_force_true_sensors")) << r;
    EXPECT_GT(cell, 1.0);  // a real contact
  }
  // Lines: one per ko, labelled by it, on a log axis.
  const CliResult l = RunRefshape({"plot", s.out, "--x", "strategy.shaper.k", "--hue", "strategy.shaper.ko", "--y",
                                   "peak_force_true_sensors", "--y", "disp_3d_from_detect", "--log-x", "--out",
                                   (s.dir / "lines.svg").string()});
  ASSERT_EQ(l.exit_code, 0) << l.err;
  const std::string svg = s.dir.Read("lines.svg");
  for (const char* label : {"shaper.ko=20", "shaper.ko=50", "peak true force on the sensors |F| [N]",
                            "displacement 3-D from detection [m]", "strategy.shaper.k [N\u00b7s/m]"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  // No replicates: no summary_stats.csv, so no interval is claimed.
  o.x = {"strategy.shaper.k"};
  o.hue = "strategy.shaper.ko";
  const YAML::Node lines = YAML::Load(experiments::PlotSpecJson(o));
  EXPECT_TRUE(lines["interval"].IsNull());
  EXPECT_TRUE(lines["x_categories"].IsNull());
  // --where fixes an axis; without it a varying axis that is not shown is an error.
  EXPECT_EQ(RunRefshape({"plot", s.out, "--x", "strategy.shaper.k", "--y", "peak_force_true_sensors", "--where",
                         "strategy.shaper.ko=50", "--out", (s.dir / "w.png").string()})
                .exit_code,
            0);
  const std::string out = (s.dir / "x.png").string();
  ExpectOneLineExit2(RunRefshape({"plot", s.out, "--x", "strategy.shaper.k", "--y", "peak_force_true_sensors", "--out", out}),
                     {"axis 'strategy.shaper.ko' of " + s.out + "/summary.csv takes 2 values (20, 50)",
                      "--hue strategy.shaper.ko", "--where strategy.shaper.ko=20"});
  ExpectOneLineExit2(RunRefshape({"plot", s.out, "--x", "strategy.shaper.k", "--hue", "strategy.shaper.ko", "--y",
                                  "peak", "--out", out}),
                     {"--y: value 'peak' is not a metric of " + s.out + "/summary.csv",
                      "allowed: seed, t_contact,", "peak_force_measured,", "disp_3d_from_detect"});
  ExpectOneLineExit2(RunRefshape({"plot", s.out, "--x", "k", "--y", "peak_force_true_sensors", "--out", out}),
                     {"--x: value 'k' is not an axis of", "allowed: strategy.shaper.k, strategy.shaper.ko"});
  ExpectOneLineExit2(RunRefshape({"plot", s.out, "--x", "strategy.shaper.k", "--hue", "strategy.shaper.ko", "--y",
                                  "peak_force_true_sensors", "--where", "strategy.shaper.ko=7", "--out", out}),
                     {"--where: value 'strategy.shaper.ko=7' matches no ok row",
                      "allowed: strategy.shaper.ko=20, strategy.shaper.ko=50"});
  EXPECT_FALSE(fs::exists(out));
}

TEST(CompareCli, EveryFormatHoldsEachRunsLabelAndItsMetricsAsInMetricsJson) {
  ThreeRuns t("compare");
  std::vector<experiments::FlatMetrics> metrics;
  for (const std::string& r : t.runs) metrics.push_back(experiments::ReadFlatMetrics(fs::path(r) / "metrics.json"));
  // CSV: a column per run headed by its label; numbers are metrics.json's, in shortest round-trip form.
  const CliResult csv = RunRefshape(Args({"compare"}, t.runs, {"--format", "csv"}));
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  const io::CsvText table = io::ParseCsvText(csv.out);
  ASSERT_EQ(table.header.size(), 5u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(table.header[2 + i], t.labels[i]);
  std::map<std::string, std::size_t> row_of;
  for (std::size_t r = 0; r < table.rows.size(); ++r) row_of[table.rows[r][0]] = r;
  ASSERT_TRUE(row_of.count("peak_force_true_sensors"));
  EXPECT_EQ(table.rows[row_of["peak_force_true_sensors"]][1], "N");
  EXPECT_EQ(table.rows[row_of["status"]][2], "ok");
  std::size_t compared = 0;
  for (std::size_t i = 0; i < 3; ++i)
    for (const auto& [name, value] : metrics[i].values) {
      ASSERT_TRUE(row_of.count(name)) << name;
      const std::string& cell = table.rows[row_of[name]][2 + i];
      if (value.empty()) {
        EXPECT_EQ(cell, "") << name;
      } else {
        EXPECT_EQ(std::stod(cell), std::stod(value)) << name;  // exactly the same number
        EXPECT_EQ(cell, experiments::ShortestNumberText(std::stod(value))) << name;
        ++compared;
      }
    }
  EXPECT_GT(compared, 60u);
  // Text and Markdown: the labels, and each value with 6 significant digits in its metric's row.
  for (const char* format : {"text", "markdown"}) {
    const CliResult r = RunRefshape(Args({"compare"}, t.runs, {"--format", format}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string header = r.out.substr(0, r.out.find('\n'));
    for (const std::string& label : t.labels) EXPECT_NE(header.find(label), std::string::npos) << format << label;
    for (const char* name : {"peak_force_true_sensors", "impulse", "disp_3d_from_detect", "ref_jump_switch"}) {
      const std::size_t at = r.out.find(std::string(std::string(format) == "text" ? "\n" : "\n| ") + name + " ");
      ASSERT_NE(at, std::string::npos) << name;
      const std::string line = r.out.substr(at + 1, r.out.find('\n', at + 1) - at - 1);
      for (std::size_t i = 0; i < 3; ++i)
        for (const auto& [n, v] : metrics[i].values)
          if (n == name) {
            EXPECT_NE(line.find(io::ShortNumberText(std::stod(v))), std::string::npos) << line;
          }
    }
  }
  EXPECT_EQ(RunRefshape(Args({"compare"}, t.runs, {})).out,
            RunRefshape(Args({"compare"}, t.runs, {"--format", "text"})).out);  // text is the default
  ExpectOneLineExit2(RunRefshape(Args({"compare"}, t.runs, {"--format", "html"})),
                     {"--format: value 'html' is not a table format; allowed: text, markdown, csv"});
}

TEST(ColumnsCli, ARunsColumnsJsonListsItsHeaderAndTheObstacleStateIsRecorded) {
  ScratchDir d("columns_cli");
  const fs::path wood = d / "wood", human = d / "human";
  ASSERT_EQ(RunRefshape({"run", kWood, "--set", "duration=0.3", "--out", wood.string()}).exit_code, 0);
  // columns.json: exactly the header's columns, in order; listed in the manifest.
  const std::string ts = d.Read("wood/timeseries.csv");
  std::vector<std::string> names;
  for (const run_folder::Column& c : run_folder::LoadColumns(wood)) names.push_back(c.name);
  std::string joined;
  for (const std::string& n : names) joined += (joined.empty() ? "" : ",") + n;
  EXPECT_EQ(joined, ts.substr(0, ts.find('\n')));
  EXPECT_EQ(run_folder::VerifyRunFolder(wood, run_folder::RunFolderFiles()), "");
  // The static box: at its centre in every row, at rest.
  const io::CsvTable box = io::ReadCsvColumns(wood / "timeseries.csv",
                                              {"obstacle_x", "obstacle_y", "obstacle_z", "obstacle_v_x",
                                               "obstacle_v_y", "obstacle_v_z"});
  ASSERT_EQ(box.rows(), 300u);
  const double centre[3] = {-0.852, -0.023, 0.501};
  for (std::size_t r = 0; r < box.rows(); ++r)
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(box.data[a][r], centre[a], 1e-12);
      EXPECT_EQ(box.data[3 + a][r], 0.0);
    }
  // The forearm proxy on its spring mount: pushed along the motion (-y) by the contact force, by
  // about force / mount stiffness (4e4 N/m), and moving while it is.
  ASSERT_EQ(RunRefshape({"run", kHuman, "--set", "duration=2.6", "--out", human.string()}).exit_code, 0);
  const io::CsvTable arm = io::ReadCsvColumns(human / "timeseries.csv", {"t", "obstacle_y", "obstacle_v_y", "fo_y"});
  double y_before = NAN, y_min = 1e9, v_max = 0, f_max = 0;
  for (std::size_t r = 0; r < arm.rows(); ++r) {
    if (arm.data[0][r] < 2.0) y_before = arm.data[1][r];
    else y_min = std::min(y_min, arm.data[1][r]);
    v_max = std::max(v_max, std::abs(arm.data[2][r]));
    f_max = std::max(f_max, std::abs(arm.data[3][r]));
  }
  EXPECT_NEAR(y_before, -0.048, 1e-6);
  EXPECT_GT(f_max, 0.3);
  const double pushed = y_before - y_min;
  EXPECT_GT(pushed, 0.3 * f_max / 4e4) << pushed;
  EXPECT_LT(pushed, 3.0 * f_max / 4e4) << pushed;
  EXPECT_GT(v_max, 1e-4);
}

// A sweep of named cases with replicates, made by the real `refshape run`: summary.csv has the
// case and replicate columns (no strategy.shaper.k: a case's key), summary_stats.csv one row per
// case and metric over the 2 replicates, and `plot` takes the case as an axis, averages the
// replicates of a point, and does not offer `replicate` as a metric.
TEST(PlotCli, ASweepOfCasesWithReplicatesPlotsByCaseAndAveragesTheReplicates) {
  ScratchDir dir("plot_cases");
  dir.Write("s.yaml", "base: " + kWood +
                          "\nset: {duration: 2.4, record.pose_rate: 0}\ncases:\n"
                          "  shaper: {strategy.type: shaper}\n  stop: {strategy.type: stop}\n"
                          "replicates: 2\n");
  const std::string out = (dir / "sw").string();
  const CliResult r = RunRefshape({"sweep", (dir / "s.yaml").string(), "--out", out, "--jobs", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::CsvText summary = io::ReadCsvText(fs::path(out) / "summary.csv");
  ASSERT_EQ(summary.rows.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(summary.header.begin(), summary.header.begin() + 5),
            (std::vector<std::string>{"index", "run", "status", "case", "replicate"}));
  EXPECT_LT(summary.Column("strategy.shaper.k"), 0);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(summary.Text(i, "case"), i < 2 ? "shaper" : "stop") << i;
    EXPECT_EQ(summary.Text(i, "replicate"), std::to_string(i % 2)) << i;
    EXPECT_EQ(summary.Text(i, "seed"), std::to_string(1 + i % 2)) << i;  // wood_contact: seed 1
  }
  const io::CsvText stats = io::ReadCsvText(fs::path(out) / "summary_stats.csv");
  ASSERT_FALSE(stats.rows.empty());
  bool seen = false;
  for (std::size_t i = 0; i < stats.rows.size(); ++i) {
    if (stats.Text(i, "case") != "stop" || stats.Text(i, "metric") != "peak_force_true_sensors") continue;
    seen = true;
    EXPECT_EQ(stats.Text(i, "n"), "2");
    const double mean = 0.5 * (summary.Number(2, "peak_force_true_sensors") + summary.Number(3, "peak_force_true_sensors"));
    EXPECT_NEAR(stats.Number(i, "mean"), mean, 1e-12 * mean);
    EXPECT_LE(stats.Number(i, "ci95_low"), mean);
    EXPECT_GE(stats.Number(i, "ci95_high"), mean);
  }
  EXPECT_TRUE(seen);
  for (std::size_t i = 0; i < stats.rows.size(); ++i)
    for (const char* not_a_statistic : {"seed", "wall_time", "real_time_factor"})
      EXPECT_NE(stats.Text(i, "metric"), not_a_statistic);
  // The same sweep again, into another folder: the same statistics, byte for byte.
  const std::string again = (dir / "sw2").string();
  ASSERT_EQ(RunRefshape({"sweep", (dir / "s.yaml").string(), "--out", again, "--jobs", "2"}).exit_code, 0);
  EXPECT_EQ(dir.Read("sw/summary_stats.csv"), dir.Read("sw2/summary_stats.csv"));
  const CliResult p = RunRefshape({"plot", out, "--x", "case", "--y", "peak_force_true_sensors", "--out",
                                   (dir / "c.png").string()});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  // The spec: the cases as categories, the error bars summary_stats.csv's interval, named.
  experiments::PlotOptions o;
  o.inputs = {out};
  o.out = (dir / "c.png").string();
  o.x = {"case"};
  o.y = {"peak_force_true_sensors"};
  const YAML::Node spec = YAML::Load(experiments::PlotSpecJson(o));
  EXPECT_EQ(spec["x_categories"].as<std::vector<std::string>>(), (std::vector<std::string>{"shaper", "stop"}));
  EXPECT_EQ(spec["interval"].as<std::string>(), "95 % CI of the mean (Student t, n = 2 replicates)");
  const YAML::Node line = spec["panels"][0]["lines"][0];
  for (std::size_t i = 0; i < stats.rows.size(); ++i) {
    if (stats.Text(i, "metric") != "peak_force_true_sensors") continue;
    const std::size_t c = stats.Text(i, "case") == "shaper" ? 0 : 1;
    EXPECT_EQ(line["low"][c].as<double>(), stats.Number(i, "ci95_low")) << c;
    EXPECT_EQ(line["high"][c].as<double>(), stats.Number(i, "ci95_high")) << c;
    EXPECT_NEAR(line["y"][c].as<double>(), stats.Number(i, "mean"), 1e-12 * stats.Number(i, "mean")) << c;
  }
  // Its runs plotted together are labelled by their case and the seed (what varies within a case),
  // not by the keys a case sets.
  std::vector<std::string> runs;
  for (std::size_t i = 0; i < 4; ++i) runs.push_back((fs::path(out) / summary.Text(i, "run")).string());
  std::vector<std::string> keys;
  const std::vector<experiments::AnalysedRun> loaded = experiments::LoadRuns(runs, &keys);
  ASSERT_EQ(loaded.size(), 4u);
  EXPECT_EQ(loaded[0].label, "shaper, seed=1");
  EXPECT_EQ(loaded[1].label, "shaper, seed=2");
  EXPECT_EQ(loaded[2].label, "stop, seed=1");
  EXPECT_EQ(loaded[3].label, "stop, seed=2");
  EXPECT_EQ(keys, (std::vector<std::string>{"case", "seed"}));
  EXPECT_NE(p.err.find("the mean of up to 2 rows per point"), std::string::npos) << p.err;
  EXPECT_TRUE(IsPng(dir.Read("c.png")));
  ExpectOneLineExit2(RunRefshape({"plot", out, "--x", "case", "--y", "replicate", "--out",
                                  (dir / "r.png").string()}),
                     {"--y: value 'replicate' is not a metric of " + out + "/summary.csv"});
}

}  // namespace
}  // namespace refshape::testing
