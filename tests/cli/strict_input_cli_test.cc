// Input that used to be accepted silently or to go wrong numerically: a
// key given twice, a second YAML document, a sweep range on an integer key, a frame count past the
// render limit. Each is exit code 2 with one stderr line, and nothing is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_test_util.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

void ExpectStrictRefusal(const CliResult& r, const std::string& must) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_NE(r.err.find(must), std::string::npos) << r.err;
}

TEST(StrictYamlCli, AKeyGivenTwiceIsRefusedInEveryFileKind) {
  ScratchDir d("strict_dup");
  // A scenario: the second duration used to be ignored (the first won).
  d.Write("dup.yaml", "duration: 0.2\nstrategy:\n  type: shaper\n  shaper: {k: 20}\nduration: 5\n");
  const std::string dup = (d / "dup.yaml").string();
  ExpectStrictRefusal(RunRefshape({"run", dup, "--out", (d / "out").string()}),
                      "refshape: error: " + dup +
                          ":5: key 'duration' is given twice (lines 1 and 5); allowed: each key once "
                          "in a mapping");
  ExpectStrictRefusal(RunRefshape({"validate", dup}), dup + ":5: key 'duration' is given twice");
  // Nested, in a --set value.
  ExpectStrictRefusal(RunRefshape({"validate", kWood, "--set", "strategy.shaper={k: 5, ko: 3, k: 6}"}),
                      "--set strategy.shaper:1: key 'k' is given twice (lines 1 and 1)");
  // Shaper parameters for `refshape shape`.
  d.Write("params.yaml", "fth: 0.5\nk: 50\nko: 50\nk: 20\n");
  ExpectStrictRefusal(RunRefshape({"shape", "--params", (d / "params.yaml").string(), "--input", kForceLog,
                                   "--output", (d / "out.csv").string()}),
                      (d / "params.yaml").string() + ":4: key 'k' is given twice (lines 2 and 4)");
  // A sweep.
  d.Write("s.yaml", "base: " + kWood + "\naxes:\n  - key: seed\n    values: [1, 2]\n    key: duration\n");
  ExpectStrictRefusal(RunRefshape({"sweep", (d / "s.yaml").string(), "--out", (d / "sw").string()}),
                      (d / "s.yaml").string() + ":5: key 'axes[0].key' is given twice (lines 3 and 5)");
  EXPECT_EQ(d.Files(), (std::vector<std::string>{"dup.yaml", "params.yaml", "s.yaml"}));
}

TEST(StrictYamlCli, ASecondDocumentIsRefused) {
  ScratchDir d("strict_docs");
  d.Write("two.yaml", "duration: 0.2\n---\nduration: 5\n");
  const std::string two = (d / "two.yaml").string();
  ExpectStrictRefusal(RunRefshape({"run", two, "--out", (d / "out").string()}),
                      "refshape: error: " + two +
                          ":2: a second YAML document starts at line 2 (the first at line 1); "
                          "allowed: one document");
  // Text after a flow value: read as the value alone before; through yaml-cpp's LoadAll, endless.
  ExpectStrictRefusal(RunRefshape({"run", kWood, "--set", "trajectory.end=[-0.852, -0.1, 0.501],", "--out",
                                   (d / "out").string()}),
                      "refshape: error: --set trajectory.end:1: text follows the end of the YAML value");
  EXPECT_EQ(d.Files(), std::vector<std::string>{"two.yaml"});
}

TEST(SweepRangeCli, AnIntegerKeyRangeOffWholeNumbersAndAFractionalSeedAreRefused) {
  ScratchDir d("strict_seed");
  d.Write("half.yaml", "base: " + kWood + "\naxes:\n  - key: seed\n    range: {from: 1, to: 10, count: 3}\n");
  ExpectStrictRefusal(RunRefshape({"sweep", (d / "half.yaml").string(), "--out", (d / "sw").string()}),
                      (d / "half.yaml").string() +
                          ":4: axis 'seed' (axes[0].range): value 1 of 3 is 5.5, not a whole number");
  d.Write("frac.yaml", "base: " + kWood + "\naxes:\n  - key: seed\n    values: [1, 1.5]\n");
  ExpectStrictRefusal(RunRefshape({"sweep", (d / "frac.yaml").string(), "--out", (d / "sw").string()}),
                      (d / "frac.yaml").string() +
                          ":4: axis 'seed' (axes[0].values[1]): value '1.5' is not a whole number");
  ExpectStrictRefusal(RunRefshape({"run", kWood, "--set", "seed=1.5", "--out", (d / "run").string()}),
                      "--set seed: key 'seed': value '1.5' is not a whole number");
  EXPECT_EQ(d.Files(), (std::vector<std::string>{"frac.yaml", "half.yaml"}));
}

TEST(RenderLimitCli, AFrameCountPastTheLimitIsRefusedBeforeAnyOutput) {
  ScratchDir d("strict_render");
  ASSERT_EQ(RunRefshape({"run", kWood, "--set", "duration=1.1", "--set", "record.pose_rate=20", "--out",
                         (d / "run").string()})
                .exit_code,
            0);
  // 1.1 s at --fps 1000 --slow-motion 1000 is 1.1 million frames (an hour would be 3.6e9: past int).
  ExpectStrictRefusal(RunRefshape({"render", (d / "run").string(), "--out", (d / "v.mp4").string(),
                                   "--frames", (d / "frames").string(), "--fps", "1000", "--slow-motion",
                                   "1000"}),
                      "refshape: error: --fps 1000 x --slow-motion 1000 over t = 0..");
  const CliResult r = RunRefshape({"render", (d / "run").string(), "--frames", (d / "frames").string(),
                                   "--fps", "1000", "--slow-motion", "1000"});
  EXPECT_NE(r.err.find("video frames; allowed: at most 1000000 frames"), std::string::npos) << r.err;
  EXPECT_EQ(d.Files(), std::vector<std::string>{"run"});
}

}  // namespace
}  // namespace refshape::testing
