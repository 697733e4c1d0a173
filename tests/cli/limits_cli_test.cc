// Hostile input sizes as a user meets them: each is refused up front with exit code 2 and
// one stderr line, without a stall, a crash or anything written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_test_util.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

const std::string kProfile =
    std::string(REFSHAPE_SOURCE_DIR) + "/robots/lwr4plus_shadow_lite/profile.yaml";

void ExpectRefused(const CliResult& r, const std::string& must) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_NE(r.err.find(must), std::string::npos) << r.err;
}

TEST(LimitsCli, AMillionRunSweepNeedsConfirmationAndWritesNothing) {
  ScratchDir d("limits_sweep");
  d.Write("million.yaml", "base: " + kWood +
                              "\naxes:\n  - {key: seed, range: {from: 1, to: 1000, count: 1000}}\n"
                              "  - {key: strategy.shaper.k, range: {from: 1, to: 1000, count: 1000}}\n");
  ExpectRefused(RunRefshape({"sweep", (d / "million.yaml").string(), "--out", (d / "out").string()}),
                "the sweep has 1000000 runs, more than runs_limit = 10000; allowed: raise runs_limit "
                "in the sweep file, or confirm with --yes");
  // 1e18 points: refused even with --yes, before anything is expanded.
  d.Write("absurd.yaml", "base: " + kWood +
                             "\naxes:\n  - {key: seed, range: {from: 1, to: 1000000, count: 1000000}}\n"
                             "  - {key: strategy.shaper.k, range: {from: 1, to: 1000, count: 1000000}}\n"
                             "  - {key: strategy.shaper.ko, range: {from: 1, to: 1000, count: 1000000}}\n");
  ExpectRefused(RunRefshape({"sweep", (d / "absurd.yaml").string(), "--yes", "--out", (d / "out").string()}),
                "runs, more than can be run (1e8)");
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(LimitsCli, ARunTooLongToRecordIsRefused) {
  ScratchDir d("limits_run");
  ExpectRefused(RunRefshape({"run", kWood, "--set", "duration=3600", "--set", "physics.dt=1e-5", "--out",
                             (d / "out").string()}),
                "--set duration: key 'duration': value '3600' needs 3.6e+08 steps");
  EXPECT_EQ(d.Files(), std::vector<std::string>{});
}

TEST(LimitsCli, ADeeplyNestedUrdfIsAnInputErrorNotACrash) {
  // Before the nesting check this URDF crashed `refshape run` (TinyXML overflowed the stack).
  ScratchDir d("limits_urdf");
  std::string deep = "<robot name=\"deep\">";
  for (int i = 0; i < 300000; ++i) deep += "<a>";
  for (int i = 0; i < 300000; ++i) deep += "</a>";
  d.Write("deep.urdf", deep + "</robot>\n");
  // The shipped profile, pointed at that URDF.
  std::ifstream in(kProfile);
  std::stringstream text;
  text << in.rdbuf();
  std::string profile = text.str();
  const std::size_t at = profile.find("urdf: ");
  ASSERT_NE(at, std::string::npos);
  profile.replace(at, profile.find('\n', at) - at, "urdf: deep.urdf");
  d.Write("profile.yaml", profile);
  d.Write("scenario.yaml", "robot: profile.yaml\nduration: 0.1\n");
  ExpectRefused(RunRefshape({"run", (d / "scenario.yaml").string(), "--out", (d / "out").string()}),
                "deep.urdf: nests XML elements more than 64 deep");
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(LimitsCli, ADeviceIsNotALog) {
  ScratchDir d("limits_shape");
  d.Write("params.yaml", "fth: 0.5\nk: 50\nko: 50\n");
  ExpectRefused(RunRefshape({"shape", "--params", (d / "params.yaml").string(), "--input", "/dev/zero",
                             "--output", (d / "out.csv").string()}),
                "/dev/zero: is not a regular file (a device, pipe or socket); allowed: a CSV file");
  EXPECT_FALSE(fs::exists(d / "out.csv"));
}

}  // namespace
}  // namespace refshape::testing
