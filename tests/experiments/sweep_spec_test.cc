// The sweep file format and its expansion into points (experiments/sweep/sweep_spec.h).
#include "refshape/experiments/sweep/sweep_spec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "refshape/io/input_error.h"
#include "refshape/io/yaml_archive.h"
#include "sweep_test_util.h"

namespace refshape::experiments {
namespace {
using testing::FreshDir;
using testing::WriteText;
namespace fs = std::filesystem;

SweepSpec Load(const fs::path& dir, const std::string& sweep) {
  WriteText(dir / "base.yaml", testing::kBaseScenario);
  WriteText(dir / "s.yaml", sweep);
  return LoadSweepSpec(dir / "s.yaml");
}

std::string ErrorOf(const fs::path& dir, const std::string& sweep) {
  try {
    const SweepSpec s = Load(dir, sweep);
    ResolvePoints(s, ExpandPoints(s));
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Each test gets a fresh folder, removed when it passes.
class SweepSpecTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = FreshDir(); }
  void TearDown() override { testing::RemoveIfPassed(dir_); }
  fs::path dir_;
};

TEST_F(SweepSpecTest, GridIsTheCartesianProductWithTheFirstAxisSlowest) {
  const fs::path& dir = dir_;
  const SweepSpec s = Load(dir,
                           "base: base.yaml\n"
                           "set: {record.pose_rate: 0}\n"
                           "axes:\n"
                           "  - key: strategy.shaper.k\n"
                           "    values: [5, 10, 20]\n"
                           "  - key: trajectory.contact_velocity\n"
                           "    values: [0.1, 0.3]\n");
  EXPECT_EQ(s.mode, SweepMode::kGrid);
  EXPECT_EQ(s.base, dir / "base.yaml");
  const std::vector<SweepPoint> p = ExpandPoints(s);
  ASSERT_EQ(p.size(), 6u);
  const char* const k[] = {"5", "5", "10", "10", "20", "20"};
  const char* const v[] = {"0.1", "0.3", "0.1", "0.3", "0.1", "0.3"};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(p[i].index, i);
    ASSERT_EQ(p[i].overrides.size(), 3u);
    EXPECT_EQ(p[i].overrides[0].path, "record.pose_rate");  // `set` first
    EXPECT_EQ(p[i].overrides[0].value, "0");
    EXPECT_EQ(p[i].overrides[1].path, "strategy.shaper.k");
    EXPECT_EQ(p[i].overrides[1].value, k[i]) << i;
    EXPECT_EQ(p[i].overrides[2].path, "trajectory.contact_velocity");
    EXPECT_EQ(p[i].overrides[2].value, v[i]) << i;
  }
  // Each point resolves to a scenario that carries its values.
  const std::vector<std::string> r = ResolvePoints(s, p);
  ASSERT_EQ(r.size(), 6u);
  EXPECT_NE(r[0].find("k: 5"), std::string::npos);
  EXPECT_NE(r[5].find("k: 20"), std::string::npos);
  EXPECT_NE(r[5].find("contact_velocity: 0.29999999999999999"), std::string::npos);  // %.17g
  EXPECT_NE(r[0].find("pose_rate: 0"), std::string::npos);
}

TEST_F(SweepSpecTest, ThreeAxisGridOrderIsRowMajor) {
  const fs::path& dir = dir_;
  const SweepSpec s = Load(dir,
                           "base: base.yaml\n"
                           "axes:\n"
                           "  - {key: seed, values: [1, 2]}\n"
                           "  - {key: strategy.shaper.k, values: [5, 10, 20]}\n"
                           "  - {key: strategy.shaper.ko, values: [30, 40]}\n");
  const std::vector<SweepPoint> p = ExpandPoints(s);
  ASSERT_EQ(p.size(), 12u);
  ASSERT_EQ(CountPoints(s), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(p[i].value_index[0], i / 6);
    EXPECT_EQ(p[i].value_index[1], (i / 2) % 3);
    EXPECT_EQ(p[i].value_index[2], i % 2);
  }
  EXPECT_EQ(p[7].overrides[0].value, "2");
  EXPECT_EQ(p[7].overrides[1].value, "5");
  EXPECT_EQ(p[7].overrides[2].value, "40");
}

TEST_F(SweepSpecTest, ZipPairsTheAxesValueByValue) {
  const fs::path& dir = dir_;
  const SweepSpec s =
      Load(dir,
           "base: base.yaml\n"
           "mode: zip\n"
           "axes:\n"
           "  - {key: strategy.shaper.k, values: [5, 10, 20]}\n"
           "  - {key: strategy.type, values: [shaper, none, shaper]}\n"
           "  - {key: trajectory.end, values: [[-0.852, -0.1, 0.501], [-0.852, -0.2, 0.501], "
           "[-0.852, -0.15, 0.501]]}\n");
  const std::vector<SweepPoint> p = ExpandPoints(s);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1].overrides[0].value, "10");
  EXPECT_EQ(p[1].overrides[1].value, "none");
  EXPECT_EQ(p[1].overrides[2].value, "[-0.852, -0.2, 0.501]");
  const std::vector<std::string> r = ResolvePoints(s, p);
  EXPECT_NE(r[1].find("type: none"), std::string::npos);
  EXPECT_NE(r[1].find("-0.20000000000000001"), std::string::npos);
}

TEST_F(SweepSpecTest, LinearAndLogRangesIncludeBothEndsExactly) {
  const std::vector<double> lin = RangeValues(0.1, 0.3, 3, false);
  ASSERT_EQ(lin.size(), 3u);
  EXPECT_EQ(lin[0], 0.1);
  EXPECT_NEAR(lin[1], 0.2, 1e-15);
  EXPECT_EQ(lin[2], 0.3);
  const std::vector<double> lg = RangeValues(1.0, 1000.0, 4, true);
  ASSERT_EQ(lg.size(), 4u);
  EXPECT_EQ(lg[0], 1.0);
  EXPECT_NEAR(lg[1], 10.0, 1e-12);
  EXPECT_NEAR(lg[2], 100.0, 1e-11);
  EXPECT_EQ(lg[3], 1000.0);
  // Log spacing: constant ratio.
  const std::vector<double> r = RangeValues(5.0, 80.0, 5, true);
  for (std::size_t i = 1; i < r.size(); ++i) EXPECT_NEAR(r[i] / r[i - 1], 2.0, 1e-12);

  const fs::path& dir = dir_;
  const SweepSpec s = Load(dir,
                           "base: base.yaml\n"
                           "axes:\n"
                           "  - key: trajectory.contact_velocity\n"
                           "    range: {from: 0.1, to: 0.3, count: 3, scale: linear}\n"
                           "  - key: strategy.shaper.k\n"
                           "    range: {from: 5, to: 80, count: 5, scale: log}\n");
  ASSERT_EQ(s.axes[0].values.size(), 3u);
  // The shortest text that reads back exactly.
  EXPECT_EQ(s.axes[0].values, (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  ASSERT_EQ(s.axes[1].values.size(), 5u);
  for (std::size_t j = 0; j < 5; ++j) {
    EXPECT_NEAR(std::stod(s.axes[1].values[j]), 5.0 * std::pow(2.0, static_cast<double>(j)), 1e-13);
    EXPECT_EQ(std::stod(s.axes[1].values[j]), RangeValues(5.0, 80.0, 5, true)[j]);  // exact
  }
  EXPECT_EQ(s.axes[1].values[4], "80");
  EXPECT_EQ(ExpandPoints(s).size(), 15u);
}

TEST_F(SweepSpecTest, LinearRangesMultiplyBeforeDividing) {
  // v_j = from + (to - from) j / (count - 1), as written: a range of whole numbers stays whole.
  const std::vector<double> v = RangeValues(1.0, 200.0, 200, false);
  ASSERT_EQ(v.size(), 200u);
  for (std::size_t j = 0; j < v.size(); ++j) EXPECT_EQ(v[j], 1.0 + static_cast<double>(j)) << j;
  EXPECT_EQ(v[13], 14.0);  // was 14.000000000000002: 1 + 199 * (13 / 199)
  const std::vector<double> w = RangeValues(0.1, 0.7, 7, false);
  for (std::size_t j = 0; j < w.size(); ++j)
    EXPECT_EQ(w[j], j + 1 == w.size() ? 0.7 : 0.1 + ((0.7 - 0.1) * static_cast<double>(j)) / 6.0) << j;
  EXPECT_EQ(w.front(), 0.1);
  EXPECT_EQ(w.back(), 0.7);
  // Ends near the largest double: no overflow to inf in the product.
  const std::vector<double> big = RangeValues(-1e308, 1e308, 3, false);
  EXPECT_EQ(big[1], 0.0);
  EXPECT_EQ(big[2], 1e308);

  const SweepSpec s = Load(dir_,
                           "base: base.yaml\naxes:\n"
                           "  - {key: seed, range: {from: 1, to: 200, count: 200}}\n"
                           "  - {key: strategy.shaper.k, range: {from: 1, to: 200, count: 200}}\n");
  EXPECT_EQ(s.axes[0].values[13], "14");
  EXPECT_EQ(s.axes[1].values[13], "14");
  for (std::size_t j = 0; j < 200; ++j) EXPECT_EQ(s.axes[0].values[j], std::to_string(j + 1));
}

TEST_F(SweepSpecTest, IntegerKeysGetWholeNumbersOrARefusalNamingTheAxis) {
  // Whole numbers are written in digits for an integer key ("100000", never "1e+05").
  SweepSpec s = Load(dir_,
                     "base: base.yaml\naxes:\n"
                     "  - {key: seed, range: {from: 0, to: 100000, count: 3}}\n"
                     "  - {key: physics.bullet.substeps, range: {from: 1, to: 100, count: 3, scale: log}}\n");
  EXPECT_EQ(s.axes[0].values, (std::vector<std::string>{"0", "50000", "100000"}));
  EXPECT_EQ(s.axes[1].values, (std::vector<std::string>{"1", "10", "100"}));
  // A range that does not land on whole numbers is refused for an integer key, not for others.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - key: seed\n    range: {from: 1, to: 10, count: 3}\n"),
            (dir_ / "s.yaml").string() +
                ":4: axis 'seed' (axes[0].range): value 1 of 3 is 5.5, not a whole number, but 'seed' "
                "takes whole numbers; allowed: a range that lands on whole numbers (linear: whole from "
                "and to, and (to - from) / (count - 1) whole), or a list of values");
  EXPECT_NE(ErrorOf(dir_, "base: base.yaml\naxes:\n  - {key: record.decimation, range: {from: 1, to: 1000, "
                          "count: 4, scale: log}}\n  - {key: physics.bullet.substeps, range: {from: 1, to: "
                          "100, count: 4, scale: log}}\n")
                .find("axis 'physics.bullet.substeps' (axes[1].range): value 1 of 4 is 4.6415888336127"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir_, "base: base.yaml\naxes:\n  - {key: seed, range: {from: 0.5, to: 2.5, count: 3}}\n")
                .find("axis 'seed' (axes[0].range): value 0 of 3 is 0.5"),
            std::string::npos);
  EXPECT_EQ(Load(dir_, "base: base.yaml\naxes:\n  - {key: strategy.shaper.k, range: {from: 1, to: 10, "
                       "count: 3}}\n")
                .axes[0]
                .values[1],
            "5.5");
  // A seed is a whole number in a list and in `set` too.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - key: seed\n    values: [1, 1.5]\n"),
            (dir_ / "s.yaml").string() +
                ":4: axis 'seed' (axes[0].values[1]): value '1.5' is not a whole number; allowed: a "
                "whole number in [0, 2147483647] ('seed' takes whole numbers)");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nset:\n  record.decimation: 2.5\naxes:\n  - {key: seed, "
                          "values: [1]}\n"),
            (dir_ / "s.yaml").string() +
                ":3: key 'set.record.decimation': value '2.5' is not a whole number; allowed: a whole "
                "number in [1, 1000000] ('record.decimation' takes whole numbers)");
}

TEST_F(SweepSpecTest, DuplicateKeysAndSecondDocumentsAreRefused) {
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - key: seed\n    values: [1]\n    values: [2]\n")
                .rfind((dir_ / "s.yaml").string() +
                           ":5: key 'axes[0].values' is given twice (lines 4 and 5)",
                       0),
            0u);
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - {key: seed, values: [1]}\n---\nmode: zip\n")
                .rfind((dir_ / "s.yaml").string() + ":4: a second YAML document starts at line 4", 0),
            0u);
}

TEST_F(SweepSpecTest, BadRangesAreRejectedWithTheirKey) {
  const fs::path& dir = dir_;
  const std::string head = "base: base.yaml\naxes:\n  - key: strategy.shaper.k\n    range: ";
  EXPECT_NE(ErrorOf(dir, head + "{from: 0, to: 10, count: 3, scale: log}\n")
                .find("s.yaml:4: key 'axes[0].range.from': value '0' is out of range; allowed: a "
                      "finite number > 0"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(dir, head + "{from: 1, to: 10, count: 1}\n").find("'axes[0].range.count': value '1'"),
      std::string::npos);
  EXPECT_NE(ErrorOf(dir, head + "{from: 1, to: 10}\n").find("key 'axes[0].range.count' is missing; allowed: a whole number in [2, 1000000]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, head + "{from: 1, to: 1, count: 3}\n").find("equals 'from'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, head + "{from: 1, to: 2, count: 3, scale: cubic}\n")
                .find("'axes[0].range.scale': value 'cubic'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, head + "{from: 1, to: 2, count: 3, step: 1}\n")
                .find("'axes[0].range.step' is not a known key"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir,
                    "base: base.yaml\naxes:\n  - {key: seed, values: [1], range: {from: 1, to: 2, "
                    "count: 2}}\n")
                .find("exactly one of 'values' and 'range'"),
            std::string::npos);
}

TEST_F(SweepSpecTest, ZipLengthMismatchIsAnError) {
  const fs::path& dir = dir_;
  const std::string e = ErrorOf(dir,
                                "base: base.yaml\nmode: zip\naxes:\n"
                                "  - {key: strategy.shaper.k, values: [5, 10, 20]}\n"
                                "  - {key: strategy.shaper.ko, values: [30, 40]}\n");
  EXPECT_NE(
      e.find("s.yaml:5: axis 'strategy.shaper.ko' has 2 values but axis 'strategy.shaper.k' has 3"),
      std::string::npos)
      << e;
}

TEST_F(SweepSpecTest, BadPointsAreCaughtAtValidationNamingAxisAndValue) {
  const fs::path& dir = dir_;
  // An unknown key path.
  std::string e = ErrorOf(dir,
                          "base: base.yaml\naxes:\n  - {key: seed, values: [1]}\n"
                          "  - {key: strategy.shaper.kk, values: [5, 10]}\n");
  EXPECT_NE(e.find("s.yaml:4: axis 'strategy.shaper.kk' value '5': point 0"), std::string::npos)
      << e;
  EXPECT_NE(e.find("'strategy.shaper.kk' is not a known key"), std::string::npos) << e;
  // A value out of range in the third point only.
  e = ErrorOf(dir, "base: base.yaml\naxes:\n  - {key: strategy.shaper.k, values: [5, 10, -1]}\n");
  EXPECT_NE(e.find("s.yaml:3: axis 'strategy.shaper.k' value '-1': point 2 (strategy.shaper.k=-1)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("is out of range"), std::string::npos) << e;
  // A strategy name that does not exist.
  e = ErrorOf(dir,
              "base: base.yaml\naxes:\n  - {key: strategy.type, values: [shaper, teleport]}\n");
  EXPECT_NE(e.find("axis 'strategy.type' value 'teleport': point 1"), std::string::npos) << e;
  // A bad `set` entry.
  e = ErrorOf(
      dir, "base: base.yaml\nset: {record.pose_rate: -3}\naxes:\n  - {key: seed, values: [1]}\n");
  EXPECT_NE(e.find("set 'record.pose_rate' value '-3'"), std::string::npos) << e;
}

TEST_F(SweepSpecTest, FileLevelErrors) {
  const fs::path& dir = dir_;
  EXPECT_NE(ErrorOf(dir, "base: nothere.yaml\naxes:\n  - {key: seed, values: [1]}\n")
                .find("s.yaml:1: key 'base': value 'nothere.yaml' does not name an existing file"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "base: base.yaml\naxes: []\n").find("is not a non-empty list"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(dir, "base: base.yaml\naxis:\n  - {key: seed, values: [1]}\n").find("key 'axes'"),
      std::string::npos);
  EXPECT_NE(ErrorOf(dir, "base: base.yaml\nmode: random\naxes:\n  - {key: seed, values: [1]}\n")
                .find("key 'mode': value 'random'"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(
          dir,
          "base: base.yaml\naxes:\n  - {key: seed, values: [1]}\n  - {key: seed, values: [2]}\n")
          .find("is already set by another axis"),
      std::string::npos);
  EXPECT_NE(ErrorOf(dir, "base: base.yaml\naxes:\n  - {key: 'a b', values: [1]}\n")
                .find("is not a key path"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "base: base.yaml\nruns: 3\naxes:\n  - {key: seed, values: [1]}\n")
                .find("'runs' is not a known key"),
            std::string::npos);
}

TEST_F(SweepSpecTest, RunsLimitGuardsAgainstHugeSweeps) {
  const fs::path& dir = dir_;
  const SweepSpec s = Load(dir,
                           "base: base.yaml\nruns_limit: 10\naxes:\n"
                           "  - {key: seed, range: {from: 1, to: 4, count: 4}}\n"
                           "  - {key: strategy.shaper.k, range: {from: 1, to: 3, count: 3}}\n");
  try {
    ExpandPoints(s);
    FAIL() << "12 points passed a limit of 10";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("12 runs, more than runs_limit = 10"), std::string::npos);
  }
  EXPECT_EQ(ExpandPoints(s, /*allow_over_limit=*/true).size(), 12u);
}

}  // namespace
}  // namespace refshape::experiments

namespace refshape::experiments {
namespace {

// PointAt decodes an index alone into the point the expansion had there: row-major over the axes
// for grid (the first axis slowest), value i of every axis for zip.
TEST_F(SweepSpecTest, PointAtIsTheRowMajorGridAndTheZipOrder) {
  const SweepSpec g = Load(dir_,
                           "base: base.yaml\nset: {record.pose_rate: 0}\naxes:\n"
                           "  - {key: strategy.shaper.k, values: [5, 10, 20]}\n"
                           "  - {key: seed, values: [1, 2]}\n"
                           "  - {key: trajectory.contact_velocity, values: [0.1, 0.2, 0.3, 0.4]}\n");
  ASSERT_EQ(CountPoints(g), 24u);
  std::size_t i = 0;
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t b = 0; b < 2; ++b)
      for (std::size_t c = 0; c < 4; ++c, ++i) {
        const SweepPoint p = PointAt(g, i);
        EXPECT_EQ(p.index, i);
        EXPECT_EQ(p.value_index, (std::vector<std::size_t>{a, b, c})) << i;
        ASSERT_EQ(p.overrides.size(), 4u);
        EXPECT_EQ(p.overrides[0].path + "=" + p.overrides[0].value, "record.pose_rate=0");
        EXPECT_EQ(p.overrides[1].value, g.axes[0].values[a]);
        EXPECT_EQ(p.overrides[2].value, g.axes[1].values[b]);
        EXPECT_EQ(p.overrides[3].value, g.axes[2].values[c]);
      }
  const SweepSpec z = Load(dir_,
                           "base: base.yaml\nmode: zip\naxes:\n"
                           "  - {key: strategy.shaper.k, values: [5, 10, 20]}\n"
                           "  - {key: seed, values: [7, 8, 9]}\n");
  ASSERT_EQ(CountPoints(z), 3u);
  for (std::size_t j = 0; j < 3; ++j) {
    const SweepPoint p = PointAt(z, j);
    EXPECT_EQ(p.value_index, (std::vector<std::size_t>{j, j}));
    EXPECT_EQ(p.overrides[1].value, std::to_string(7 + j));
  }
  // The last index of a large grid, without expanding it (1e8 points).
  const SweepSpec big = Load(dir_,
                             "base: base.yaml\nruns_limit: 100000000\naxes:\n"
                             "  - {key: seed, range: {from: 1, to: 10000, count: 10000}}\n"
                             "  - {key: strategy.shaper.k, range: {from: 1, to: 10000, count: 10000}}\n");
  const SweepPoint last = PointAt(big, CountPoints(big) - 1);
  EXPECT_EQ(last.overrides[0].value, "10000");
  EXPECT_EQ(last.overrides[1].value, "10000");
  EXPECT_EQ(PointAt(big, 12345).overrides[0].value, "2");  // 12345 / 10000 = 1: the second seed
  EXPECT_EQ(PointAt(big, 12345).overrides[1].value, "2346");
}

// Up-front validation loads each axis value once against the base: a bad value is refused naming
// its axis; values that are bad only together pass (their point fails when it runs).
TEST_F(SweepSpecTest, ValidateAxesChecksEachValueOnceAgainstTheBase) {
  const SweepSpec bad = Load(dir_,
                             "base: base.yaml\naxes:\n"
                             "  - {key: seed, values: [1, 2]}\n"
                             "  - {key: strategy.shaper.k, values: [5, -4]}\n");
  try {
    ValidateAxes(bad);
    FAIL() << "a bad axis value passed";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("axis 'strategy.shaper.k' value '-4'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(":4:"), std::string::npos) << e.what();  // the axis line
  }
  const SweepSpec pair = Load(dir_,
                              "base: base.yaml\naxes:\n"
                              "  - {key: duration, values: [1, 100]}\n"
                              "  - {key: physics.dt, values: [0.001, 0.00001]}\n");
  const std::string base = ValidateAxes(pair);
  EXPECT_NE(base.find("seed: 3"), std::string::npos);
  EXPECT_NO_THROW(ResolvePoint(pair, PointAt(pair, 2)));
  EXPECT_THROW(ResolvePoint(pair, PointAt(pair, 3)), io::InputError);
  const SweepSpec bad_set = Load(dir_, "base: base.yaml\nset: {duration: -1}\naxes:\n"
                                       "  - {key: seed, values: [1]}\n");
  EXPECT_THROW(ValidateAxes(bad_set), io::InputError);
}

// ---- cases and replicates

// The error of loading, validating (ValidateAxes: each case and axis value once) and expanding.
std::string ValidatedErrorOf(const fs::path& dir, const std::string& sweep) {
  try {
    const SweepSpec s = Load(dir, sweep);
    ValidateAxes(s);
    ResolvePoints(s, ExpandPoints(s));
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Point i = (c P + j) R + r: the case slowest, the axis point next, the replicate fastest; the
// overrides are `set`, the case's, the axes', then the seed (base seed 3 + r).
TEST_F(SweepSpecTest, CasesCrossTheAxesWithTheCaseSlowestAndTheReplicateFastest) {
  const SweepSpec s = Load(dir_,
                           "base: base.yaml\n"
                           "set: {record.pose_rate: 0}\n"
                           "cases:\n"
                           "  shaper_k20: {strategy.type: shaper, strategy.shaper.k: 20}\n"
                           "  stop: {strategy.type: stop}\n"
                           "axes:\n"
                           "  - {key: trajectory.contact_velocity, values: [0.1, 0.3]}\n"
                           "replicates: 2\n");
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.replicates, 2);
  EXPECT_EQ(s.first_seed, 3u);  // the base's seed
  EXPECT_EQ(AxisPoints(s), 2u);
  EXPECT_EQ(CountPoints(s), 8u);
  EXPECT_EQ(SummaryKeys(s), (std::vector<std::string>{"case", "trajectory.contact_velocity",
                                                      "replicate"}));
  const std::vector<SweepPoint> p = ExpandPoints(s);
  ASSERT_EQ(p.size(), 8u);
  const char* const expect[] = {
      "record.pose_rate=0 strategy.type=shaper strategy.shaper.k=20 trajectory.contact_velocity=0.1 seed=3",
      "record.pose_rate=0 strategy.type=shaper strategy.shaper.k=20 trajectory.contact_velocity=0.1 seed=4",
      "record.pose_rate=0 strategy.type=shaper strategy.shaper.k=20 trajectory.contact_velocity=0.3 seed=3",
      "record.pose_rate=0 strategy.type=shaper strategy.shaper.k=20 trajectory.contact_velocity=0.3 seed=4",
      "record.pose_rate=0 strategy.type=stop trajectory.contact_velocity=0.1 seed=3",
      "record.pose_rate=0 strategy.type=stop trajectory.contact_velocity=0.1 seed=4",
      "record.pose_rate=0 strategy.type=stop trajectory.contact_velocity=0.3 seed=3",
      "record.pose_rate=0 strategy.type=stop trajectory.contact_velocity=0.3 seed=4"};
  for (std::size_t i = 0; i < 8; ++i) {
    std::string text;
    for (const sim::Override& o : p[i].overrides) text += (text.empty() ? "" : " ") + o.path + "=" + o.value;
    EXPECT_EQ(text, expect[i]) << i;
    EXPECT_EQ(p[i].case_index, i / 4) << i;
    EXPECT_EQ(p[i].replicate, static_cast<int>(i % 2)) << i;
  }
  // The summary cells: the case, the axis value, the replicate; no k for stop.
  EXPECT_EQ(SummaryValues(s, p[3]), (std::vector<std::string>{"shaper_k20", "0.3", "1"}));
  EXPECT_EQ(SummaryValues(s, p[4]), (std::vector<std::string>{"stop", "0.1", "0"}));
  // Each point resolves with its case's keys and its seed.
  const std::string r5 = ResolvePoint(s, p[5]);
  EXPECT_NE(r5.find("type: stop"), std::string::npos);
  EXPECT_NE(r5.find("seed: 4"), std::string::npos);
  EXPECT_NE(ResolvePoint(s, p[0]).find("k: 20"), std::string::npos);
}

// Cases alone (no axes) are a sweep; a zip of axes is crossed with the cases the same way; without
// replicates no seed is passed and there are no replicate columns; a `seed` in `set` is the first
// seed of the replicates.
TEST_F(SweepSpecTest, CasesWithoutAxesWithZipAndWithASeedInSet) {
  const SweepSpec alone = Load(dir_, "base: base.yaml\ncases:\n  a: {strategy.type: stop}\n"
                                     "  b: {strategy.type: none}\n  c: {strategy.type: float}\n");
  EXPECT_EQ(CountPoints(alone), 3u);
  EXPECT_EQ(SummaryKeys(alone), std::vector<std::string>{"case"});
  EXPECT_EQ(PointAt(alone, 2).overrides.size(), 1u);
  EXPECT_EQ(PointAt(alone, 2).overrides[0].value, "float");
  EXPECT_EQ(SummaryValues(alone, PointAt(alone, 1)), std::vector<std::string>{"b"});
  EXPECT_NO_THROW(ValidateAxes(alone));

  const SweepSpec zip = Load(dir_, "base: base.yaml\nmode: zip\nset: {seed: 100}\n"
                                   "cases:\n  a: {strategy.type: stop}\n  b: {strategy.type: none}\n"
                                   "axes:\n  - {key: duration, values: [1, 2, 3]}\n"
                                   "  - {key: trajectory.contact_velocity, values: [0.1, 0.2, 0.3]}\n"
                                   "replicates: 3\n");
  EXPECT_EQ(zip.first_seed, 100u);
  EXPECT_EQ(CountPoints(zip), 18u);  // 2 cases x 3 zipped x 3 replicates
  const SweepPoint p = PointAt(zip, 14);  // case b (9..17), zip point 1 (12..14), replicate 2
  EXPECT_EQ(SummaryValues(zip, p), (std::vector<std::string>{"b", "2", "0.2", "2"}));
  EXPECT_EQ(p.overrides.back().path + "=" + p.overrides.back().value, "seed=102");

  const SweepSpec plain = Load(dir_, "base: base.yaml\naxes:\n  - {key: duration, values: [1, 2]}\n");
  EXPECT_EQ(SummaryKeys(plain), std::vector<std::string>{"duration"});
  EXPECT_EQ(PointAt(plain, 1).overrides.size(), 1u);  // no seed
}

// Every bad input is one line: the sweep file, the line, the key, the value, what is allowed.
TEST_F(SweepSpecTest, BadCasesAndReplicatesAreRefusedNamingTheLineKeyValueAndWhatIsAllowed) {
  const std::string f = (dir_ / "s.yaml").string();
  // An unknown key in a case: found by the up-front check, at the case's line.
  const std::string unknown = ValidatedErrorOf(
      dir_, "base: base.yaml\ncases:\n  a: {strategy.type: stop}\n  b: {strategy.shaper.kk: 3}\n");
  EXPECT_EQ(unknown.rfind(f + ":4: case 'b' key 'strategy.shaper.kk' value '3': case 'b' (the other "
                              "keys as in the base) is not a valid scenario: ", 0), 0u)
      << unknown;
  EXPECT_NE(unknown.find("allowed:"), std::string::npos) << unknown;
  // A value the scenario refuses, in a case.
  const std::string bad_value =
      ValidatedErrorOf(dir_, "base: base.yaml\ncases:\n  a: {strategy.type: stop}\n"
                             "  b:\n    strategy.type: shaper\n    strategy.shaper.k: -2\n");
  EXPECT_EQ(bad_value.rfind(f + ":6: case 'b' key 'strategy.shaper.k' value '-2': ", 0), 0u) << bad_value;
  EXPECT_NE(bad_value.find("allowed: a finite number > 0"), std::string::npos) << bad_value;
  // An empty case, an empty list of cases, a case that is not a mapping.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases:\n  a: {strategy.type: stop}\n  b: {}\n"),
            f + ":4: key 'cases.b': value '{}' is empty; allowed: at least one override, e.g. "
                "{strategy.type: stop}");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases:\n  a:\n"),
            f + ":3: key 'cases.a': value '' is empty; allowed: at least one override, e.g. "
                "{strategy.type: stop}");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases: {}\n"),
            f + ":2: key 'cases': value '{}' is empty; allowed: a mapping of case names to "
                "overrides, e.g. {stop: {strategy.type: stop}}");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases:\n  a: stop\n"),
            f + ":3: key 'cases.a': value 'stop' is not a mapping; allowed: a mapping of keys to values");
  // Duplicate case names (the YAML reader names both lines).
  const std::string dup = ErrorOf(
      dir_, "base: base.yaml\ncases:\n  a: {strategy.type: stop}\n  a: {strategy.type: none}\n");
  EXPECT_NE(dup.find("'cases.a' is given twice (lines 3"), std::string::npos) << dup;
  EXPECT_EQ(dup.find('\n'), std::string::npos) << dup;
  // A case name that is not a plain identifier.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases:\n  \"a b\": {strategy.type: stop}\n"),
            f + ":3: key 'cases': value 'a b' is not a case name; allowed: 1 to 64 letters, digits, "
                "'_', '-' or '.'");
  // An axis over a key a case sets; a case setting a key of `set`.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases:\n  a: {strategy.type: stop}\n"
                          "  b: {strategy.type: shaper, strategy.shaper.k: 20}\n"
                          "axes:\n  - {key: strategy.shaper.k, values: [5, 10]}\n"),
            f + ":6: key 'axes[0].key': value 'strategy.shaper.k' is also set by case 'b' (line 4); "
                "allowed: a key no case sets (a case's keys are fixed for its points: vary them "
                "with more cases)");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nset: {strategy.type: stop}\ncases:\n  a: {strategy.type: none}\n"),
            f + ":4: key 'cases.a.strategy.type': value 'none' sets a key that 'set' sets too; "
                "allowed: a key of 'set' or of the cases, not both");
  // Replicates out of range, and the seed given twice.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nreplicates: 0\naxes:\n  - {key: duration, values: [1]}\n"),
            f + ":2: key 'replicates': value '0' is out of range; allowed: a whole number in [1, 1000]");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nreplicates: 1001\naxes:\n  - {key: duration, values: [1]}\n"),
            f + ":2: key 'replicates': value '1001' is out of range; allowed: a whole number in [1, 1000]");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nreplicates: 2.5\naxes:\n  - {key: duration, values: [1]}\n"),
            f + ":2: key 'replicates': value '2.5' is not a whole number; allowed: a whole number in [1, 1000]");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nreplicates: 3\naxes:\n  - {key: seed, values: [1, 2]}\n"),
            f + ":4: key 'axes[0].key': value 'seed' is an axis while replicates = 3 derives the "
                "seed; allowed: replicates: 1 with a seed axis, or replicates without one");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nreplicates: 3\ncases:\n  a: {seed: 5}\n"),
            f + ":4: key 'cases.a.seed': value '5' sets the seed while replicates derives it; "
                "allowed: replicates: 1, or no seed in the cases (set it in 'set')");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nset: {seed: 2147483646}\nreplicates: 3\n"
                          "cases:\n  a: {strategy.type: stop}\n"),
            f + ":3: key 'replicates': value '3' takes the seed past 2147483647 (the base seed is "
                "2147483646); allowed: at most 2 replicates, or a smaller base seed");
  // Neither cases nor axes.
  EXPECT_NE(ErrorOf(dir_, "base: base.yaml\nreplicates: 2\n").find("key 'axes' is missing; allowed: a list of {key: PATH"),
            std::string::npos);
}

// The shipped sweeps of the reproduction protocol (scenarios/paper/, docs/protocol.md): the paper's
// k = ko = 50 on every grid, strictly inside the Pareto grid and Fig. 4's (a knee at the grid's edge
// says nothing; Fig. 5's ko axis may end at 50, all of its plateau from 20 on being saturated),
// every value valid for its key (ValidateAxes throws on the first bad one), and the
// calibration's parameters inside the ranges their sources give (docs/models.md "Human forearm
// proxy"), never widened to reach the paper's numbers.
std::vector<double> AxisValues(const SweepSpec& s, const std::string& key) {
  for (const SweepAxis& a : s.axes)
    if (a.key == key) {
      std::vector<double> v;
      for (const std::string& t : a.values) v.push_back(std::stod(t));
      return v;
    }
  ADD_FAILURE() << s.file << ": no axis " << key;
  return {};
}

void ExpectFiftyOnTheGrid(const SweepSpec& s, const std::string& key, bool strictly_inside) {
  const std::vector<double> v = AxisValues(s, key);
  ASSERT_FALSE(v.empty()) << key;
  EXPECT_NE(std::find(v.begin(), v.end(), 50.0), v.end()) << s.file << " " << key;
  EXPECT_LT(*std::min_element(v.begin(), v.end()), 50.0) << s.file << " " << key;
  if (strictly_inside) EXPECT_GT(*std::max_element(v.begin(), v.end()), 50.0) << s.file << " " << key;
}

TEST(ShippedPaperSweeps, KeepThePapersPointInsideAndTheCalibrationInsideItsSourcedRanges) {
  const fs::path dir = fs::path(REFSHAPE_SOURCE_DIR) / "scenarios" / "paper";
  for (const char* f : {"fig4_k.yaml", "fig5_ko.yaml", "fig6_human.yaml", "pareto.yaml",
                        "calibrate_forearm.yaml", "strategies.yaml"})
    EXPECT_NO_THROW(ValidateAxes(LoadSweepSpec(dir / f))) << f;
  ExpectFiftyOnTheGrid(LoadSweepSpec(dir / "fig4_k.yaml"), "strategy.shaper.k", true);
  ExpectFiftyOnTheGrid(LoadSweepSpec(dir / "fig5_ko.yaml"), "strategy.shaper.ko", false);
  const SweepSpec pareto = LoadSweepSpec(dir / "pareto.yaml");
  ExpectFiftyOnTheGrid(pareto, "strategy.shaper.k", true);
  ExpectFiftyOnTheGrid(pareto, "strategy.shaper.ko", true);

  // docs/models.md (the viscoelastic tissue): skin_modulus 0.22-58.4 kPa and skin_relaxation
  // 0.029-0.277 (Zheng & Mak's in-vivo ranges), skin_stiffening 0.5-2. The grid spans each whole
  // range, ends included (so that an optimum on a corner is a corner of the sources), and no further.
  const std::vector<std::tuple<std::string, double, double>> ranges = {
      {"obstacle.forearm.skin_modulus", 220.0, 58400.0},
      {"obstacle.forearm.skin_stiffening", 0.5, 2.0},
      {"obstacle.forearm.skin_relaxation", 0.029, 0.277}};
  const SweepSpec cal = LoadSweepSpec(dir / "calibrate_forearm.yaml");
  EXPECT_EQ(cal.axes.size(), ranges.size());
  for (const auto& [key, low, high] : ranges) {
    const std::vector<double> v = AxisValues(cal, key);
    ASSERT_FALSE(v.empty()) << key;
    for (double x : v) {
      EXPECT_GE(x, low * (1 - 1e-12)) << key;
      EXPECT_LE(x, high * (1 + 1e-12)) << key;
    }
    EXPECT_NEAR(*std::min_element(v.begin(), v.end()), low, 1e-9 * low) << key;
    EXPECT_NEAR(*std::max_element(v.begin(), v.end()), high, 1e-9 * high) << key;
  }
  // The calibration is the 0.1 m/s contact only: the 0.3 m/s runs stay predictions.
  bool at_0_1 = false;
  for (const sim::Override& o : cal.set)
    at_0_1 |= o.path == "trajectory.contact_velocity" && o.value == "0.1";
  EXPECT_TRUE(at_0_1);
}

}  // namespace
}  // namespace refshape::experiments

namespace refshape::experiments {
namespace {

// The sweep file is read by SweepFile::Serialize (io's archive): an unknown key anywhere, a wrong
// type, a value out of range and a missing required key are each one line naming the file, the
// line, the key path, the value and what is allowed, before any check across fields runs.
TEST_F(SweepSpecTest, TheArchiveNamesUnknownKeysWrongTypesAndMissingKeysAtTheirLines) {
  const std::string f = (dir_ / "s.yaml").string();
  // An unknown key inside an axis and inside a range (flow and block style).
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - {key: seed, values: [1], vals: [2]}\n"),
            f + ":3: key 'axes[0].vals' is not a known key; allowed: one of key, values, range");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - key: strategy.shaper.k\n    range:\n      from: 1\n"
                          "      to: 2\n      count: 2\n      step: 1\n"),
            f + ":8: key 'axes[0].range.step' is not a known key; allowed: one of scale, from, to, count");
  // Wrong types: a text for a number, a list for a number, a number for a mapping, a mapping for a list.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nruns_limit: many\naxes:\n  - {key: seed, values: [1]}\n"),
            f + ":2: key 'runs_limit': value 'many' is not a whole number; allowed: a whole number in [1, 100000000]");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ntimeout: [1]\naxes:\n  - {key: seed, values: [1]}\n"),
            f + ":2: key 'timeout': value '[1]' is not a number; allowed: a finite number >= 0 (s)");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nset: 3\naxes:\n  - {key: seed, values: [1]}\n"),
            f + ":2: key 'set': value '3' is not a mapping; allowed: key paths with values, e.g. {record.pose_rate: 0}");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes: {key: seed}\n"),
            f + ":2: key 'axes': value '{key: seed}' is not a list; allowed: a list of {key: PATH, values: [...]} or "
                "{key: PATH, range: {...}} (optional only when there are cases)");
  EXPECT_EQ(ErrorOf(dir_, "base: [a.yaml]\naxes:\n  - {key: seed, values: [1]}\n"),
            f + ":1: key 'base': value '[a.yaml]' is not a string; allowed: a single text value");
  // A null value in `set`, in a case, in an axis' values.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\nset:\n  record.pose_rate:\naxes:\n  - {key: seed, values: [1]}\n"),
            f + ":3: key 'set.record.pose_rate': value '' is empty; allowed: a YAML value");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases:\n  a: {strategy.type: }\n"),
            f + ":3: key 'cases.a.strategy.type': value '' is empty; allowed: a YAML value");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - key: seed\n    values: [1, null]\n"),
            f + ":4: key 'axes[0].values': value '' holds an empty value; allowed: YAML values (numbers, names, lists)");
  // Missing required keys: an axis' key, a range's end.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - {values: [1]}\n"),
            f + ":3: key 'axes[0].key' is missing; allowed: a scenario key path");
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\naxes:\n  - {key: strategy.shaper.k, range: {from: 1, count: 3}}\n"),
            f + ":3: key 'axes[0].range.to' is missing; allowed: a finite number");
  // A key path in a case that `--set` would not take, at the line of its key.
  EXPECT_EQ(ErrorOf(dir_, "base: base.yaml\ncases:\n  a:\n    strategy..type: stop\n"),
            f + ":4: key 'cases.a': value 'strategy..type' is not a key path; allowed: a scenario key path such as "
                "strategy.shaper.k (letters, digits, '_', '.')");
}

// The file struct is the one description of the format: what it reads is what it writes back (an
// axis with a range aside: the writer writes every field, and `values` and `range` exclude each
// other by being given).
TEST_F(SweepSpecTest, TheSweepFileStructRoundTripsThroughItsSerialize) {
  WriteText(dir_ / "base.yaml", testing::kBaseScenario);
  WriteText(dir_ / "s.yaml",
            "base: base.yaml\nmode: zip\nruns_limit: 50\ntimeout: 2.5\nset: {record.pose_rate: 0}\n"
            "replicates: 2\ncases:\n  a: {strategy.type: stop}\n"
            "axes:\n  - {key: strategy.shaper.k, values: [5, 10]}\n"
            "  - {key: trajectory.contact_velocity, range: {from: 0.1, to: 0.2, count: 2, scale: log}}\n");
  const SweepSpec ranged = LoadSweepSpec(dir_ / "s.yaml");
  EXPECT_EQ(ranged.axes[1].values, (std::vector<std::string>{"0.1", "0.2"}));
  SweepFile f;
  io::LoadYamlConfig(dir_ / "s.yaml", {}, &f);
  EXPECT_EQ(f.mode, SweepMode::kZip);
  EXPECT_EQ(f.runs_limit, 50);
  EXPECT_EQ(f.timeout, 2.5);
  ASSERT_EQ(f.set.size(), 1u);
  EXPECT_EQ(f.set[0], (std::pair<std::string, std::string>{"record.pose_rate", "0"}));
  ASSERT_EQ(f.cases.size(), 1u);
  EXPECT_EQ(f.cases[0].second.set[0].second, "stop");
  ASSERT_EQ(f.axes.size(), 2u);
  EXPECT_EQ(f.axes[0].values, (std::vector<std::string>{"5", "10"}));
  ASSERT_TRUE(f.axes[1].range.has_value());
  EXPECT_EQ(f.axes[1].range->scale, RangeScale::kLog);
  EXPECT_EQ(f.axes[1].lines.line, 11);
  EXPECT_EQ(f.axes[1].lines.Of("range.count"), 11);
  // Written back and read again: the same file struct.
  f.axes[1].range.reset();
  f.axes[1].values = {"0.1", "0.2"};
  WriteText(dir_ / "t.yaml", io::WriteYamlConfig(f));
  SweepFile g;
  io::LoadYamlConfig(dir_ / "t.yaml", {}, &g);
  EXPECT_EQ(io::WriteYamlConfig(g), io::WriteYamlConfig(f));
  const SweepSpec a = CheckSweepFile(f, dir_ / "s.yaml"), b = CheckSweepFile(g, dir_ / "s.yaml");
  EXPECT_EQ(CountPoints(a), CountPoints(b));
  EXPECT_EQ(a.axes[1].values, ranged.axes[1].values);
  EXPECT_EQ(b.axes[1].values, ranged.axes[1].values);
}

}  // namespace
}  // namespace refshape::experiments
