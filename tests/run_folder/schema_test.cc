// The column schema (run_folder/schema.h): timeseries.csv's header, columns.json and the README's
// table come from one table and agree; every column holds the field it names; a folder written
// before columns.json existed is still verified and read.
#include "refshape/run_folder/schema.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "refshape/io/csv.h"
#include "refshape/io/input_error.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/reader.h"
#include "refshape/run_folder/writer.h"

namespace refshape::run_folder {
namespace {
namespace fs = std::filesystem;

std::string SchemaSlurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Ticks whose every field has its own value: field f of tick k holds 1000 f + k (+ 0.1 a for axis a),
// so a column written from the wrong field, or shifted by one, shows.
RunOutput DistinctRun(int ticks) {
  RunOutput o;
  o.info.strategy = "shaper";
  o.resolved_scenario_yaml = "seed: 1\n";
  o.record.joint_names = {"j1", "j2"};
  o.record.Resize(static_cast<std::size_t>(ticks));
  for (int i = 0; i < ticks; ++i) {
    TickSample& k = o.record.ticks[static_cast<std::size_t>(i)];
    k.t = 0.001 * i;
    int field = 1;
    for (Eigen::Vector3d* v : {&k.sn, &k.sd, &k.s, &k.f_meas, &k.f_true, &k.f_obstacle,
                               &k.obstacle_position, &k.obstacle_velocity, &k.obstacle_rotation,
                               &k.obstacle_angular_velocity, &k.shaper_z, &k.shaper_if}) {
      for (int a = 0; a < 3; ++a) (*v)[a] = 1000.0 * field + i + 0.1 * a;
      ++field;
    }
    k.penetration = 1e-4 * i;
    k.detected = i % 2 == 1;
    k.contact = i % 3 == 1;
    for (std::size_t j = 0; j < 2; ++j) {
      const std::size_t at = static_cast<std::size_t>(i) * 2 + j;
      o.record.q[at] = 10000.0 + i + 0.1 * static_cast<double>(j);
      o.record.q_ref[at] = 20000.0 + i + 0.1 * static_cast<double>(j);
      o.record.tau[at] = 30000.0 + i + 0.1 * static_cast<double>(j);
    }
  }
  Visual box;
  box.type = Visual::Type::kBox;
  box.size = {0.1, 0.1, 0.1};
  o.scene.bodies = {{"a", {box}}};
  o.poses.bodies = {"a"};
  for (int f = 0; f < 3; ++f) o.poses.data.insert(o.poses.data.end(), {0.01 * f, 0, 0, 0, 1, 0, 0, 0});
  return o;
}

class SchemaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() /
            ("refshape_schema_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(base_);
    fs::create_directories(base_);
    run_ = base_ / "run";
    WriteRunFolder(run_, DistinctRun(7));
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(base_, ec);
  }
  std::string Header() const {
    const std::string ts = SchemaSlurp(run_ / "timeseries.csv");
    return ts.substr(0, ts.find('\n'));
  }
  fs::path base_, run_;
};

TEST_F(SchemaTest, ColumnsJsonListsExactlyTheHeaderColumnsInOrder) {
  const std::vector<Column> columns = LoadColumns(run_);
  std::string names;
  for (const Column& c : columns) names += (names.empty() ? "" : ",") + c.name;
  EXPECT_EQ(names, Header());
  // The existing columns keep their positions; the obstacle's state is appended.
  EXPECT_EQ(Header().rfind("t,sn_x,sn_y,sn_z,sd_x,sd_y,sd_z,s_x,s_y,s_z,f_x,f_y,f_z,ft_x,ft_y,ft_z,fo_x,"
                           "fo_y,fo_z,latched,contact,penetration,q_j1,q_j2,qref_j1,qref_j2,tau_j1,"
                           "tau_j2,obstacle_x,obstacle_y,obstacle_z,obstacle_v_x,obstacle_v_y,obstacle_v_z",
                           0),
            0u)
      << Header();
  EXPECT_EQ(columns.size(), 46u);  // + obstacle_rot, obstacle_w, then the shaper's z and If
  EXPECT_EQ(columns[40].name, "z_x");
  EXPECT_EQ(columns[43].name, "if_x");
  EXPECT_EQ(columns[45].name, "if_z");
  // Each column is described: a unit and a meaning, a frame for vectors and joints.
  for (const Column& c : columns) {
    EXPECT_FALSE(c.unit.empty()) << c.name;
    EXPECT_FALSE(c.meaning.empty()) << c.name;
  }
  EXPECT_EQ(columns[0].unit, "s");
  EXPECT_EQ(columns[10].name, "f_x");
  EXPECT_EQ(columns[10].unit, "N");
  EXPECT_EQ(columns[10].frame, "world");
  EXPECT_EQ(columns[26].name, "tau_j1");
  EXPECT_EQ(columns[26].unit, "N·m");
  EXPECT_EQ(columns[26].frame, "joint");
  EXPECT_EQ(columns[31].name, "obstacle_v_x");
  EXPECT_EQ(columns[31].unit, "m/s");
  // columns.json is required of a new folder: listed in its manifest and verified.
  EXPECT_EQ(VerifyRunFolder(run_, RunFolderFiles()), "");
  EXPECT_NE(SchemaSlurp(run_ / "manifest.json").find("\"columns.json\": {\"bytes\": "), std::string::npos);
}

TEST_F(SchemaTest, EveryColumnHoldsTheFieldItNames) {
  std::vector<std::string> names;
  for (const Column& c : LoadColumns(run_)) names.push_back(c.name);
  const io::CsvTable tab = io::ReadCsvColumns(run_ / "timeseries.csv", names);
  ASSERT_EQ(tab.rows(), 7u);
  auto column = [&](const std::string& name) -> const std::vector<double>& {
    for (std::size_t c = 0; c < names.size(); ++c)
      if (names[c] == name) return tab.data[c];
    throw std::runtime_error("no column " + name);
  };
  int field = 1;
  for (const char* v : {"sn", "sd", "s", "f", "ft", "fo", "obstacle", "obstacle_v", "obstacle_rot",
                        "obstacle_w", "z", "if"}) {
    for (int a = 0; a < 3; ++a) {
      const std::string name = std::string(v) + "_" + "xyz"[a];
      for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(column(name)[i], 1000.0 * field + i + 0.1 * a) << name;
    }
    ++field;
  }
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(column("t")[i], 0.001 * i, 1e-12);
    EXPECT_EQ(column("latched")[i], i % 2 == 1 ? 1.0 : 0.0);
    EXPECT_EQ(column("contact")[i], i % 3 == 1 ? 1.0 : 0.0);
    EXPECT_DOUBLE_EQ(column("penetration")[i], 1e-4 * i);
    EXPECT_DOUBLE_EQ(column("q_j2")[i], 10000.1 + i);
    EXPECT_DOUBLE_EQ(column("qref_j1")[i], 20000.0 + i);
    EXPECT_DOUBLE_EQ(column("tau_j2")[i], 30000.1 + i);
  }
}

TEST(Schema, WithoutAnObstacleItsColumnsAreNan) {
  RunRecord r;
  r.joint_names = {"j"};
  r.Resize(1);
  std::ostringstream os;
  WriteTimeseriesCsv(os, r, 1);
  const std::string text = os.str();
  EXPECT_NE(text.find(",nan,nan,nan,nan,nan,nan\n"), std::string::npos) << text;
  // ... and so are the shaper's z and If without a shaper (the record's default): the row ends with
  // the obstacle's 12 and their 6.
  std::string nans;
  for (int c = 0; c < 18; ++c) nans += ",nan";
  EXPECT_NE(text.find(nans + "\n"), std::string::npos) << text;
}

TEST(Schema, TheReadmeTableIsTheSchema) {
  // run_folder/README.md documents the columns once; its table must be exactly the C++ schema's.
  const std::string readme = SchemaSlurp(fs::path(REFSHAPE_SOURCE_DIR) / "run_folder" / "README.md");
  const std::string table = TimeseriesSchemaMarkdown();
  EXPECT_NE(readme.find(table), std::string::npos)
      << "run_folder/README.md \"timeseries.csv\" must hold this table (from run_folder/src/schema.cc):\n"
      << table;
  // One row per group, and each group's name appears in it.
  for (const ColumnGroup& g : TimeseriesColumnGroups())
    EXPECT_NE(table.find("`" + std::string(g.name)), std::string::npos) << g.name;
}

TEST_F(SchemaTest, AFolderWrittenBeforeColumnsJsonIsStillVerifiedAndRead) {
  // As an older refshape wrote it: no columns.json, and a manifest that does not list it.
  fs::remove(run_ / "columns.json");
  std::vector<std::pair<std::string, FileDigest>> files;
  for (const std::string& f : RequiredRunFolderFiles()) files.emplace_back(f, DigestFile(run_ / f));
  std::ofstream(run_ / "manifest.json", std::ios::trunc)
      << "{\n  \"tool\": \"refshape\",\n  \"files\": " << ManifestFilesJson(files) << "\n}\n";
  EXPECT_EQ(VerifyRunFolder(run_), "");
  EXPECT_NO_THROW(CheckRunFolder(run_));
  EXPECT_NE(VerifyRunFolder(run_, RunFolderFiles()).find("does not list columns.json"), std::string::npos);
  const RecordedRun rec = LoadRecordedRun(run_);  // what render reads
  EXPECT_EQ(rec.series.t.size(), 7u);
  // Its columns are described from the header by the schema.
  const std::vector<Column> columns = LoadColumns(run_);
  ASSERT_EQ(columns.size(), 46u);
  EXPECT_EQ(columns[4].name, "sd_x");
  EXPECT_EQ(columns[4].unit, "m");
  EXPECT_EQ(columns[23].name, "q_j2");
  EXPECT_EQ(columns[23].unit, "rad");
  EXPECT_EQ(columns[33].name, "obstacle_v_z");
  EXPECT_EQ(columns[33].unit, "m/s");
  // A column the schema does not know (an older or other writer's) is kept, undescribed.
  std::string ts = SchemaSlurp(run_ / "timeseries.csv");
  ts.insert(ts.find('\n'), ",mystery");
  std::ofstream(run_ / "timeseries.csv", std::ios::trunc) << ts;
  const std::vector<Column> more = LoadColumns(run_);
  ASSERT_EQ(more.size(), 47u);
  EXPECT_EQ(more.back().name, "mystery");
  EXPECT_EQ(more.back().unit, "");
}

TEST_F(SchemaTest, AColumnsJsonThatDoesNotMatchTheHeaderIsAnError) {
  std::string json = SchemaSlurp(run_ / "columns.json");
  const std::size_t at = json.find("\"name\": \"sd_x\"");
  ASSERT_NE(at, std::string::npos);
  json.replace(at, 14, "\"name\": \"sd_w\"");
  std::ofstream(run_ / "columns.json", std::ios::trunc) << json;
  try {
    LoadColumns(run_);
    FAIL() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find((run_ / "columns.json").string() +
                                         ": does not match timeseries.csv's header: column 5 is 'sd_w' "
                                         "here and 'sd_x' there"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(run_ / "columns.json", std::ios::trunc) << "{\"columns\": [{\"name\": 3}";
  EXPECT_THROW(LoadColumns(run_), io::InputError);
  std::ofstream(run_ / "columns.json", std::ios::trunc) << "{\"format\": \"refshape-columns-1\"}";
  EXPECT_THROW(LoadColumns(run_), io::InputError);
}

}  // namespace
}  // namespace refshape::run_folder

namespace refshape::run_folder {
namespace {

// metrics.json is written and read through one field list (metric_fields.h): what the reader gets
// back writes the same bytes, every field with its value (null as NaN, ISO's pass as n/a).
TEST(MetricFields, MetricsJsonReadsBackToTheSameBytes) {
  RunMetrics m{};
  m.t_contact = 0.5;
  m.t_detect = 0.5125;
  m.detection_delay = std::nan("");
  m.measured.norm = 1.25;
  m.measured.axis = Eigen::Vector3d(0.1, -0.0, 1.0 / 3.0);
  m.true_robot.axis = Eigen::Vector3d(2, 3, 1);
  m.contact_episodes = 2;
  m.recontacts = 1;
  m.latch_term_jump = 1e-300;
  m.iso15066.region = "lower_arm";
  m.iso15066.contact = "transient";
  m.iso15066.transient = {12.5, 320, 9e5, 3.6e6};
  m.iso15066.quasi_static = {std::nan(""), 160, std::nan(""), 1.8e6};
  m.iso15066.pass = true;
  RunInfo info;
  info.status = "diverged: joint \"lwr_a1\" speed";
  info.strategy = "shaper";
  info.seed = 18446744073709551615ull;
  info.simulated_time = 2.6;
  info.wall_time = 0.5;
  const std::string text = MetricsJson(m, info);
  const fs::path dir = fs::temp_directory_path() / ("refshape_metric_fields_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "metrics.json") << text;
  const MetricsFile back = ReadMetricsJson(dir / "metrics.json");
  EXPECT_EQ(MetricsJson(back.metrics, back.info), text);
  EXPECT_EQ(back.info.seed, info.seed);
  EXPECT_EQ(back.info.status, info.status);
  EXPECT_EQ(back.metrics.measured.axis, m.measured.axis);
  EXPECT_TRUE(std::isnan(back.metrics.detection_delay));
  EXPECT_EQ(back.metrics.contact_episodes, 2);
  EXPECT_EQ(back.metrics.iso15066.transient.pressure, 9e5);
  EXPECT_TRUE(std::isnan(back.metrics.iso15066.quasi_static.force));
  ASSERT_TRUE(back.metrics.iso15066.pass.has_value());
  EXPECT_TRUE(*back.metrics.iso15066.pass);
  m.iso15066.pass.reset();
  std::ofstream(dir / "metrics.json") << MetricsJson(m, info);
  EXPECT_FALSE(ReadMetricsJson(dir / "metrics.json").metrics.iso15066.pass.has_value());
  // Not what the writer writes: the file, the line and the field.
  std::string bad = text;
  bad.replace(bad.find("\"recontacts\": 1"), 15, "\"recontacts\": 1.5");
  std::ofstream(dir / "metrics.json") << bad;
  try {
    ReadMetricsJson(dir / "metrics.json");
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.json:" ), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("key 'recontacts': value '1.5' is not a whole number"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(MetricSchemaTable, TheReadmeTableIsTheSchemaAndMetricsJsonFollowsItsOrder) {
  // run_folder/README.md documents the metrics once; its table must be exactly the C++ schema's.
  const std::string readme = SchemaSlurp(fs::path(REFSHAPE_SOURCE_DIR) / "run_folder" / "README.md");
  const std::string table = MetricSchemaMarkdown();
  EXPECT_NE(readme.find(table), std::string::npos)
      << "run_folder/README.md \"metrics.json\" must hold this table (from run_folder/src/schema.cc):\n"
      << table;
  // metrics.json, flattened as summary.csv flattens it, holds exactly the schema's names in order.
  RunMetrics m{};
  const YAML::Node root = YAML::Load(MetricsJson(m, RunInfo{}));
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
  std::vector<std::string> schema;
  for (const MetricInfo& info : MetricSchema()) schema.push_back(std::string(info.name));
  EXPECT_EQ(names, schema);
  // One label per quantity: no two metrics share a label.
  std::set<std::string_view> labels;
  for (const MetricInfo& info : MetricSchema()) EXPECT_TRUE(labels.insert(info.label).second) << info.label;
  // The schema's JSON for the plotting script holds every metric with its label.
  const YAML::Node json = YAML::Load(MetricSchemaJson());
  ASSERT_EQ(json["metrics"].size(), MetricSchema().size());
  EXPECT_EQ(json["metrics"][0]["name"].as<std::string>(), "status");
  EXPECT_EQ(MetricLabel("disp_normal_from_touch"), "displacement along the normal from first touch [m]");
}

}  // namespace
}  // namespace refshape::run_folder
