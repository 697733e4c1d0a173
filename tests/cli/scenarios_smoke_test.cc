// Every YAML file shipped in scenarios/ (found by listing the folder, so a new file is covered
// without editing this test) is validated and run as a user would run it:
//   a scenario:           `refshape validate F`, then `refshape run F --set duration=0.2`
//   a sweep (has `base`): every point expanded and resolved (each a full scenario check), then the
//                         first point run for 0.2 s
//   shaper parameters:    `refshape shape --params F` on the shipped force log
//   the reproduction protocol (has `stages`, scenarios/paper/protocol.yaml): every stage's and the
//                         calibration's sweep file exists beside it and is one of the sweeps above
// and the run folder it writes must verify against its manifest. A file that is none of these fails.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_test_util.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/experiments/reproduce/protocol.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> ShippedYamlFiles() {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(REFSHAPE_SOURCE_DIR) / "scenarios"))
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

enum class Kind { kScenario, kSweep, kShaperParams, kProtocol };

Kind KindOf(const std::string& file) {
  const YAML::Node root = YAML::LoadFile(file);
  if (root["base"]) return Kind::kSweep;
  if (root["stages"] && root["claims"]) return Kind::kProtocol;  // reproduce's (protocol.h)
  if (root["fth"] && root["k"] && !root["strategy"]) return Kind::kShaperParams;
  return Kind::kScenario;
}

void ExpectRunsBriefly(const std::string& scenario, const ScratchDir& dir) {
  const fs::path out = dir / "run";
  const CliResult r = RunRefshape({"run", scenario, "--set", "duration=0.2", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(run_folder::VerifyRunFolder(out), "");
}

class ShippedScenarioFile : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenarioFile, ValidatesAndRunsForAFifthOfASecond) {
  const std::string file = GetParam();
  ScratchDir dir("smoke");
  switch (KindOf(file)) {
    case Kind::kScenario: {
      const CliResult v = RunRefshape({"validate", file});
      ASSERT_EQ(v.exit_code, 0) << v.err;
      ExpectRunsBriefly(file, dir);
      break;
    }
    case Kind::kSweep: {
      const experiments::SweepSpec spec = experiments::LoadSweepSpec(file);
      const std::vector<experiments::SweepPoint> points = experiments::ExpandPoints(spec);
      ASSERT_FALSE(points.empty());
      const std::vector<std::string> resolved = experiments::ResolvePoints(spec, points);
      ASSERT_EQ(resolved.size(), points.size());
      dir.Write("point0.yaml", resolved.front());
      ExpectRunsBriefly((dir / "point0.yaml").string(), dir);
      break;
    }
    case Kind::kProtocol: {
      const experiments::Protocol p = experiments::LoadProtocol(file);
      EXPECT_FALSE(p.stages.empty());
      EXPECT_FALSE(p.claims.empty());
      const YAML::Node root = YAML::LoadFile(file);
      std::vector<std::string> sweeps;
      for (const YAML::Node& stage : root["stages"]) sweeps.push_back(stage["sweep"].as<std::string>());
      ASSERT_FALSE(sweeps.empty());
      if (root["calibration"]) sweeps.push_back(root["calibration"]["sweep"].as<std::string>());
      for (const std::string& s : sweeps) {
        const fs::path sweep = fs::path(file).parent_path() / s;
        ASSERT_TRUE(fs::is_regular_file(sweep)) << sweep;
        EXPECT_EQ(KindOf(sweep.string()), Kind::kSweep) << sweep;
      }
      break;
    }
    case Kind::kShaperParams: {
      const fs::path out = dir / "shaped.csv";
      const CliResult r = RunRefshape({"shape", "--params", file, "--input", kForceLog, "--output", out.string()});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_GT(fs::file_size(out), 0u);
      break;
    }
  }
}

std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = fs::relative(info.param, fs::path(REFSHAPE_SOURCE_DIR) / "scenarios").string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShippedScenarioFile, ::testing::ValuesIn(ShippedYamlFiles()), TestName);

TEST(ShippedScenarioFiles, AreFound) { EXPECT_GE(ShippedYamlFiles().size(), 10u); }

}  // namespace
}  // namespace refshape::testing
