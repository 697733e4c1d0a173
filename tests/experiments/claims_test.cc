// The claims of `refshape reproduce` (experiments/reproduce/claims.h): every rule against small
// synthetic stage folders (summary.csv, the band's summary.csv, calibration.json) built here, the
// protocol built in C++; claims.json read back with yaml-cpp; report.md and the README's summary
// generated from the claims only.
#include "refshape/experiments/reproduce/claims.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "refshape/io/input_error.h"
#include "refshape/experiments/sweep/summary_stats.h"

namespace refshape::experiments {
namespace {
namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "claims_test_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void Write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string Read(const fs::path& file) {
  std::stringstream s;
  s << std::ifstream(file).rdbuf();
  return s.str();
}

Reading R(const std::string& metric, bool primary, bool magnitude = false) {
  Reading r;
  r.metric = metric;
  r.primary = primary;
  r.magnitude = magnitude;
  return r;
}

ProtocolStage Stage(const std::string& name, bool band = false) {
  ProtocolStage s;
  s.name = name;
  s.band = band;
  return s;
}

ProtocolClaim Value(const std::string& id, ClaimRole role, const std::string& stage, std::vector<KeyValue> where,
                    double paper, double tolerance, std::vector<Reading> readings) {
  ProtocolClaim c;
  c.id = id;
  c.figure = "Fig. 6";
  c.claim = "the paper's words for " + id;
  c.quantity = "the quantity of " + id;
  c.role = role;
  c.stage = stage;
  c.where = std::move(where);
  c.paper = paper;
  c.tolerance = tolerance;
  c.readings = std::move(readings);
  return c;
}

ProtocolClaim Trend(const std::string& id, const std::string& stage, std::vector<double> low, std::vector<double> plateau,
                    int direction, double min_effect, std::vector<Reading> readings) {
  ProtocolClaim c;
  c.id = id;
  c.figure = "Fig. 5";
  c.claim = "lower ko gives ...";
  c.quantity = "plateau minus low end";
  c.role = ClaimRole::kTrend;
  c.stage = stage;
  c.where = {{"v", 0.1}};
  TrendTest t;
  t.axis = "ko";
  t.low_end = std::move(low);
  t.plateau = std::move(plateau);
  t.direction = direction;
  t.min_effect = min_effect;
  c.trend = t;
  c.readings = std::move(readings);
  return c;
}

ProtocolUnknown Unknown(const std::string& name, std::vector<std::string> stages, bool in_default = true) {
  ProtocolUnknown u;
  u.name = name;
  u.key = "sensor." + name;
  u.stages = std::move(stages);
  u.in_default = in_default;
  return u;
}

// A summary.csv: a row per run "status,v,value" (metric column `m`), with a replicate column when
// `replicates`, a case column when the rows name cases.
struct SummaryRun {
  std::string status;
  double v;
  double m;  // NaN: an empty cell (null)
  std::string case_name = "";
  double ko = 0;
};

std::string Cell(double x) {
  if (!std::isfinite(x)) return "";
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}

void WriteSummary(const fs::path& file, const std::vector<SummaryRun>& runs, bool with_case = false, bool with_ko = false,
                  int replicates = 1) {
  std::ostringstream o;
  o << "index,run,status" << (with_case ? ",case" : "") << ",v" << (with_ko ? ",ko" : "")
    << (replicates > 1 ? ",replicate" : "") << ",m\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const SummaryRun& r = runs[i];
    o << i << ",runs/" << i << ",\"" << r.status << "\"";
    if (with_case) o << "," << r.case_name;
    o << "," << Cell(r.v);
    if (with_ko) o << "," << Cell(r.ko);
    if (replicates > 1) o << "," << i % static_cast<std::size_t>(replicates);
    o << "," << Cell(r.m) << "\n";
  }
  Write(file, o.str());
}

ReportInputs Inputs(const TempDir& d) {
  ReportInputs in;
  in.out = d.path();
  in.tool_version = "test";
  return in;
}

const ClaimResult& Find(const std::vector<ClaimResult>& rs, const std::string& id, const std::string& reading = "m") {
  for (const ClaimResult& r : rs)
    if (r.id == id && r.reading == reading) return r;
  throw std::runtime_error("no result " + id + " " + reading);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- value claims --------------------------------------------------------------------------------
TEST(ValueClaims, PassAndFailAtBothEdgesOfTheTwoSidedTolerance) {
  TempDir d;
  // paper 2.0, tolerance 15 %: the edges are 1.7 and 2.3; one run per point (no interval).
  WriteSummary(d.path() / "s" / "summary.csv",
               {{"ok", 1, 2.2999}, {"ok", 2, 2.3001}, {"ok", 3, 1.7001}, {"ok", 4, 1.6999}, {"ok", 5, 2.0}});
  Protocol p;
  p.stages = {Stage("s")};
  for (int i = 1; i <= 5; ++i)
    p.claims.push_back(Value("c" + std::to_string(i), ClaimRole::kPrediction, "s", {{"v", i}}, 2.0, 0.15, {R("m", true)}));
  const std::vector<ClaimResult> rs = EvaluateClaims(p, Inputs(d));
  ASSERT_EQ(rs.size(), 5u);
  EXPECT_TRUE(Find(rs, "c1").pass);
  EXPECT_FALSE(Find(rs, "c2").pass);
  EXPECT_TRUE(Find(rs, "c3").pass);
  EXPECT_FALSE(Find(rs, "c4").pass);  // below: a miss on the low side fails too (two-sided)
  EXPECT_TRUE(Find(rs, "c5").pass);
  // The signed error's sign: above the paper positive, below negative.
  EXPECT_NEAR(*Find(rs, "c1").signed_error, 0.14995, 1e-12);
  EXPECT_NEAR(*Find(rs, "c4").signed_error, -0.15005, 1e-12);
  EXPECT_DOUBLE_EQ(*Find(rs, "c1").ours, 2.2999);
  EXPECT_EQ(*Find(rs, "c1").tolerance, 0.15);
  EXPECT_EQ(*Find(rs, "c1").paper, 2.0);
  // One seed: no interval; no band declared: none either.
  EXPECT_FALSE(Find(rs, "c1").ours_low.has_value());
  EXPECT_FALSE(Find(rs, "c1").ours_high.has_value());
  EXPECT_FALSE(Find(rs, "c1").band_low.has_value());
  EXPECT_FALSE(Find(rs, "c1").holds_across_band.has_value());
  EXPECT_EQ(Find(rs, "c1").n, 1);
  EXPECT_NE(Find(rs, "c1").rule.find("15 % of |paper|"), std::string::npos) << Find(rs, "c1").rule;
}

TEST(ValueClaims, TheMagnitudeFlagComparesTheAbsoluteValue) {
  TempDir d;
  WriteSummary(d.path() / "s" / "summary.csv", {{"ok", 0.1, -0.0107}});
  Protocol p;
  p.stages = {Stage("s")};
  p.claims.push_back(
      Value("disp", ClaimRole::kPrediction, "s", {{"v", 0.1}}, 0.0107, 0.25, {R("m", true, true), R("m", false)}));
  const std::vector<ClaimResult> rs = EvaluateClaims(p, Inputs(d));
  ASSERT_EQ(rs.size(), 2u);  // one result per reading, in the protocol's order
  EXPECT_TRUE(rs[0].primary && rs[0].magnitude && !rs[1].primary && !rs[1].magnitude);
  EXPECT_DOUBLE_EQ(*rs[0].ours, 0.0107);
  EXPECT_TRUE(rs[0].pass);
  EXPECT_DOUBLE_EQ(*rs[1].ours, -0.0107);  // signed: a yield, not the paper's push
  EXPECT_FALSE(rs[1].pass);
  EXPECT_NEAR(*rs[1].signed_error, -2.0, 1e-12);
  EXPECT_NE(rs[0].rule.find("|m|"), std::string::npos) << rs[0].rule;
}

TEST(ValueClaims, TheIntervalIsStudentsOverTheSeedsAndFailedRunsAreNeverAveraged) {
  TempDir d;
  // Three seeds ok, a fourth diverged with a wild value, a fifth failed: only the three enter.
  WriteSummary(d.path() / "s" / "summary.csv",
               {{"ok", 0.3, 1.0}, {"ok", 0.3, 1.2}, {"ok", 0.3, 1.1}, {"diverged: NaN in the state", 0.3, 1e6},
                {"failed: exit 1", 0.3, kNaN}},
               false, false, 5);
  Protocol p;
  p.stages = {Stage("s")};
  p.claims.push_back(Value("f", ClaimRole::kPrediction, "s", {{"v", 0.3}}, 1.0, 0.15, {R("m", true)}));
  const ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_NEAR(*r.ours, 1.1, 1e-12);
  const double half = StudentT975(2) * 0.1 / std::sqrt(3.0);  // sd 0.1 over n = 3
  EXPECT_NEAR(*r.ours_low, 1.1 - half, 1e-12);
  EXPECT_NEAR(*r.ours_high, 1.1 + half, 1e-12);
  // The same numbers summary_stats.csv has for the point.
  const SampleStats s = DescribeSample({1.0, 1.2, 1.1});
  EXPECT_EQ(*r.ours_low, s.ci95_low);
  EXPECT_EQ(r.n, 3);
  EXPECT_EQ(r.excluded, 2);
  EXPECT_TRUE(r.pass);  // 1.1 is within 15 % of 1.0; the diverged 1e6 would have failed it
}

TEST(ValueClaims, AClaimWithoutAnOkRunFailsWithOursNullAndTheReason) {
  TempDir d;
  WriteSummary(d.path() / "s" / "summary.csv", {{"failed: exit 1", 0.1, kNaN}, {"diverged: x", 0.1, 0.76}}, false, false, 2);
  Protocol p;
  p.stages = {Stage("s"), Stage("never_run")};
  p.claims.push_back(Value("a", ClaimRole::kCalibration, "s", {{"v", 0.1}}, 0.76, 0.15, {R("m", true)}));
  p.claims.push_back(Value("b", ClaimRole::kPrediction, "never_run", {{"v", 0.1}}, 0.76, 0.15, {R("m", true)}));
  const std::vector<ClaimResult> rs = EvaluateClaims(p, Inputs(d));
  EXPECT_FALSE(rs[0].pass);
  EXPECT_FALSE(rs[0].ours.has_value());
  EXPECT_FALSE(rs[0].signed_error.has_value());
  EXPECT_EQ(rs[0].excluded, 2);
  EXPECT_NE(rs[0].rule.find("no ok run"), std::string::npos) << rs[0].rule;
  EXPECT_FALSE(rs[1].pass);
  EXPECT_NE(rs[1].rule.find("not run"), std::string::npos) << rs[1].rule;
}

TEST(ValueClaims, AWhereAxisTheSummaryLacksIsAnInputErrorNamingTheFile) {
  TempDir d;
  WriteSummary(d.path() / "s" / "summary.csv", {{"ok", 0.1, 1.0}});
  Protocol p;
  p.stages = {Stage("s")};
  p.claims.push_back(Value("a", ClaimRole::kPrediction, "s", {{"trajectory.speed", 0.1}}, 1, 0.1, {R("m", true)}));
  try {
    EvaluateClaims(p, Inputs(d));
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trajectory.speed"), std::string::npos) << e.what();
  }
}

// ---- bands ---------------------------------------------------------------------------------------
class Bands : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteSummary(d_.path() / "s" / "summary.csv", {{"ok", 0.1, 1.0}, {"ok", 0.1, 1.0}}, false, false, 2);
    p_.stages = {Stage("s", true)};
    p_.unknowns = {Unknown("delay", {"s"}), Unknown("dome", {"s"}), Unknown("fingers", {"s"}, false),
                   Unknown("wood", {"other"})};
    p_.claims.push_back(Value("c", ClaimRole::kPrediction, "s", {{"v", 0.1}}, 1.0, 0.15, {R("m", true)}));
  }
  void Band(const std::vector<SummaryRun>& runs) { WriteSummary(d_.path() / "s.band" / "summary.csv", runs, true); }
  TempDir d_;
  Protocol p_;
};

TEST_F(Bands, TheBandIsTheMinAndMaxOverTheNominalAndEveryCaseAndSaysWhetherTheRuleHolds) {
  Band({{"ok", 0.1, 0.95, "delay.low"}, {"ok", 0.1, 1.10, "delay.high"}, {"ok", 0.1, 1.05, "dome.low"},
        {"ok", 0.1, 0.90, "dome.high"}, {"ok", 0.2, 9.0, "dome.high"}});  // another point: not this claim's
  ClaimResult r = EvaluateClaims(p_, Inputs(d_)).at(0);
  EXPECT_EQ(*r.band_low, 0.90);
  EXPECT_EQ(*r.band_high, 1.10);
  EXPECT_EQ(r.band_unknowns, (std::vector<std::string>{"delay", "dome"}));
  ASSERT_TRUE(r.holds_across_band.has_value());
  EXPECT_TRUE(*r.holds_across_band);  // every case within 15 %
  // One end outside the tolerance: the claim still PASSes at the nominal, but not across the band.
  Band({{"ok", 0.1, 0.95, "delay.low"}, {"ok", 0.1, 1.30, "delay.high"}, {"ok", 0.1, 1.05, "dome.low"},
        {"ok", 0.1, 0.90, "dome.high"}});
  r = EvaluateClaims(p_, Inputs(d_)).at(0);
  EXPECT_TRUE(r.pass);
  EXPECT_EQ(*r.band_high, 1.30);
  EXPECT_FALSE(*r.holds_across_band);
  EXPECT_NE(r.rule.find("delay.high"), std::string::npos) << r.rule;
  // The nominal is part of the band: all cases above it.
  Band({{"ok", 0.1, 1.05, "delay.low"}, {"ok", 0.1, 1.10, "delay.high"}, {"ok", 0.1, 1.05, "dome.low"},
        {"ok", 0.1, 1.02, "dome.high"}});
  r = EvaluateClaims(p_, Inputs(d_)).at(0);
  EXPECT_EQ(*r.band_low, 1.0);
}

TEST_F(Bands, AMissingOrFailedCaseMeansTheRuleIsNotShownToHoldAcrossTheBand) {
  // dome.high not run; the --full-only unknown (fingers) is not expected in the default scope.
  Band({{"ok", 0.1, 0.95, "delay.low"}, {"ok", 0.1, 1.05, "delay.high"}, {"ok", 0.1, 1.0, "dome.low"}});
  ClaimResult r = EvaluateClaims(p_, Inputs(d_)).at(0);
  EXPECT_FALSE(*r.holds_across_band);
  EXPECT_NE(r.rule.find("not run: dome.high"), std::string::npos) << r.rule;
  EXPECT_EQ(r.rule.find("fingers"), std::string::npos) << r.rule;
  // In the full scope the fingers' cases are expected too.
  Band({{"ok", 0.1, 0.95, "delay.low"}, {"ok", 0.1, 1.05, "delay.high"}, {"ok", 0.1, 1.0, "dome.low"},
        {"ok", 0.1, 1.0, "dome.high"}});
  ReportInputs in = Inputs(d_);
  EXPECT_TRUE(*EvaluateClaims(p_, in).at(0).holds_across_band);
  in.scope = ProtocolScope::kFull;
  r = EvaluateClaims(p_, in).at(0);
  EXPECT_FALSE(*r.holds_across_band);
  EXPECT_NE(r.rule.find("fingers.low"), std::string::npos) << r.rule;
  // A case whose run diverged: never a band value, and the band does not hold.
  Band({{"ok", 0.1, 0.95, "delay.low"}, {"diverged: x", 0.1, 50.0, "delay.high"}, {"ok", 0.1, 1.0, "dome.low"},
        {"ok", 0.1, 1.0, "dome.high"}});
  r = EvaluateClaims(p_, Inputs(d_)).at(0);
  EXPECT_EQ(*r.band_high, 1.0);
  EXPECT_FALSE(*r.holds_across_band);
  EXPECT_NE(r.rule.find("without an ok run: delay.high"), std::string::npos) << r.rule;
}

// A categorical band case (named by its value: engine.mujoco, the claim on the other physics engine):
// its own value and verdict are in claims.json and, beside the nominal's, in report.md.
TEST_F(Bands, EachCaseIsReportedWithItsValueAndACategoricalCaseSideBySide) {
  Band({{"ok", 0.1, 0.95, "delay.low"}, {"ok", 0.1, 1.05, "delay.high"}, {"ok", 0.1, 1.0, "dome.low"},
        {"ok", 0.1, 1.0, "dome.high"}, {"ok", 0.1, 1.25, "engine.mujoco"}});
  std::vector<ClaimResult> rs = EvaluateClaims(p_, Inputs(d_));
  const ClaimResult& r = rs.at(0);
  ASSERT_EQ(r.band_cases.size(), 5u);
  EXPECT_EQ(r.band_cases[4].name, "engine.mujoco");
  EXPECT_EQ(*r.band_cases[4].value, 1.25);
  EXPECT_FALSE(r.band_cases[4].holds);  // 25 % off, the tolerance 15 %
  EXPECT_TRUE(r.band_cases[0].holds);
  EXPECT_TRUE(r.pass);  // the count stays the nominal's
  EXPECT_FALSE(*r.holds_across_band);
  ReportInputs in = Inputs(d_);
  WriteClaimsJson(rs, in);
  const YAML::Node root = YAML::LoadFile((d_.path() / "claims.json").string());
  const YAML::Node cases = root["claims"][0]["band_cases"];
  ASSERT_EQ(cases.size(), 5u);
  EXPECT_EQ(cases[4]["case"].as<std::string>(), "engine.mujoco");
  EXPECT_EQ(cases[4]["value"].as<double>(), 1.25);
  EXPECT_FALSE(cases[4]["holds"].as<bool>());
  EXPECT_EQ(cases[0]["value"].as<double>(), 0.95);
  WriteReportMarkdown(in, p_, rs);
  const std::string md = Read(d_.path() / "report.md");
  const std::size_t side = md.find("## Side by side: every claim in each value of a categorical unknown");
  ASSERT_NE(side, std::string::npos) << md;
  EXPECT_NE(md.find("| `engine.mujoco` | holds |", side), std::string::npos) << md;
  EXPECT_NE(md.find("| c | **primary** | `m` | 1 | PASS | 1.25 | **no** |", side), std::string::npos) << md;
  EXPECT_EQ(md.find("`delay.low` | holds"), std::string::npos) << "the numeric ends stay in the band column";
  // Without a categorical case there is no such section.
  Band({{"ok", 0.1, 0.95, "delay.low"}, {"ok", 0.1, 1.05, "delay.high"}, {"ok", 0.1, 1.0, "dome.low"},
        {"ok", 0.1, 1.0, "dome.high"}});
  WriteReportMarkdown(in, p_, EvaluateClaims(p_, Inputs(d_)));
  EXPECT_EQ(Read(d_.path() / "report.md").find("## Side by side"), std::string::npos);
}

TEST_F(Bands, ADeclaredBandThatWasNotRunIsNullAndSaidSo) {
  const ClaimResult r = EvaluateClaims(p_, Inputs(d_)).at(0);
  EXPECT_FALSE(r.band_low.has_value());
  EXPECT_FALSE(r.holds_across_band.has_value());
  EXPECT_NE(r.rule.find("band (s.band) was not run"), std::string::npos) << r.rule;
}

// ---- trends --------------------------------------------------------------------------------------
// A ko sweep at v = 0.1 with 3 seeds per point: `low` and `plateau` give the values per ko.
void WriteKoSweep(const fs::path& file, const std::vector<std::pair<double, std::vector<double>>>& points) {
  std::vector<SummaryRun> runs;
  for (const auto& [ko, values] : points)
    for (double m : values) runs.push_back({"ok", 0.1, m, "", ko});
  runs.push_back({"ok", 0.2, 1000.0, "", 5});  // another speed: not the claim's
  WriteSummary(file, runs, false, true, 3);
}

TEST(Trends, SaturatedTiesOnThePlateauDoNotHideTheTrend) {
  TempDir d;
  // ko = 5 is the low end; the five plateau points are equal (the latch completes within the
  // contact): Spearman over the sweep ranks their noise, the difference of means does not.
  WriteKoSweep(d.path() / "s" / "summary.csv", {{5, {10.0, 10.2, 9.9}},
                                                {50, {5.0, 5.0, 5.0}},
                                                {100, {5.0, 5.0, 5.0}},
                                                {200, {5.0, 5.0, 5.0}},
                                                {300, {5.0, 5.0, 5.0}},
                                                {500, {5.0, 5.0, 5.0}}});
  Protocol p;
  p.stages = {Stage("s")};
  p.claims.push_back(Trend("t", "s", {5}, {50, 100, 200, 300, 500}, -1, 0.05, {R("m", true)}));
  const ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_TRUE(r.pass) << r.rule;
  EXPECT_NEAR(*r.ours, 5.0 - 30.1 / 3, 1e-12);
  EXPECT_NEAR(*r.low_end_mean, 30.1 / 3, 1e-12);
  EXPECT_EQ(*r.plateau_mean, 5.0);
  EXPECT_EQ(r.n, 18);
  EXPECT_LT(*r.ours_high, 0.0);
  // Welch: the plateau has no spread, so the dof are the low end's (2).
  const double half = StudentT975(2) * DescribeSample({10.0, 10.2, 9.9}).sd / std::sqrt(3.0);
  EXPECT_NEAR(*r.ours_high - *r.ours, half, 1e-12);
  EXPECT_FALSE(r.paper.has_value());
  EXPECT_FALSE(r.tolerance.has_value());
  EXPECT_FALSE(r.signed_error.has_value());
  // The same data with plateau values that differ only by noise: still PASS (no ranks).
  WriteKoSweep(d.path() / "s" / "summary.csv", {{5, {10.0, 10.2, 9.9}},
                                                {50, {5.01, 4.99, 5.0}},
                                                {100, {4.98, 5.02, 5.0}},
                                                {200, {5.0, 5.01, 4.99}},
                                                {300, {4.99, 5.0, 5.01}},
                                                {500, {5.02, 4.98, 5.0}}});
  EXPECT_TRUE(EvaluateClaims(p, Inputs(d)).at(0).pass);
}

TEST(Trends, ADifferenceInsideTheSpreadOverSeedsFails) {
  TempDir d;
  Protocol p;
  p.stages = {Stage("s")};
  p.claims.push_back(Trend("t", "s", {5}, {500}, +1, 0.0, {R("m", true)}));
  WriteKoSweep(d.path() / "s" / "summary.csv", {{5, {10.0, 12.0, 8.0}}, {500, {10.5, 8.5, 12.5}}});
  ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_NEAR(*r.ours, 0.5, 1e-12);  // the right sign ...
  EXPECT_LT(*r.ours_low, 0.0);       // ... but not beyond the seeds' spread
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.rule.find("contains 0"), std::string::npos) << r.rule;
  // The same difference with a small spread passes.
  WriteKoSweep(d.path() / "s" / "summary.csv", {{5, {10.0, 10.1, 9.9}}, {500, {10.5, 10.6, 10.4}}});
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_TRUE(r.pass) << r.rule;
  EXPECT_GT(*r.ours_low, 0.0);
  // The wrong direction fails however clear.
  p.claims[0].trend->direction = -1;
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.rule.find("wrong sign"), std::string::npos) << r.rule;
}

TEST(Trends, TheMinimumEffectIsRelativeToTheLowEnd) {
  TempDir d;
  WriteKoSweep(d.path() / "s" / "summary.csv", {{5, {10.0, 10.01, 9.99}}, {500, {10.3, 10.31, 10.29}}});
  Protocol p;
  p.stages = {Stage("s")};
  p.claims.push_back(Trend("t", "s", {5}, {500}, +1, 0.05, {R("m", true)}));  // d = 3 % < 5 %
  ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_GT(*r.ours_low, 0.0);  // clear of the spread ...
  EXPECT_FALSE(r.pass);         // ... but too small
  EXPECT_NE(r.rule.find("minimum effect"), std::string::npos) << r.rule;
  p.claims[0].trend->min_effect = 0.02;
  EXPECT_TRUE(EvaluateClaims(p, Inputs(d)).at(0).pass);
}

TEST(Trends, OneRunPerGroupGivesNoIntervalAndFails) {
  TempDir d;
  WriteSummary(d.path() / "s" / "summary.csv", {{"ok", 0.1, 10.0, "", 5}, {"ok", 0.1, 5.0, "", 500}}, false, true);
  Protocol p;
  p.stages = {Stage("s")};
  p.claims.push_back(Trend("t", "s", {5}, {500}, -1, 0.05, {R("m", true)}));
  const ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_EQ(*r.ours, -5.0);
  EXPECT_FALSE(r.ours_low.has_value());
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.rule.find("no interval"), std::string::npos) << r.rule;
}

TEST(Trends, TheBandOfATrendIsTheDifferenceInEachCase) {
  TempDir d;
  WriteKoSweep(d.path() / "s" / "summary.csv", {{5, {10.0, 10.1, 9.9}}, {500, {5.0, 5.1, 4.9}}});
  std::vector<SummaryRun> band;
  auto add = [&](const std::string& c, double low, double plateau) {
    band.push_back({"ok", 0.1, low, c, 5});
    band.push_back({"ok", 0.1, plateau, c, 500});
  };
  add("delay.low", 9.0, 6.0);    // d = -3
  add("delay.high", 12.0, 4.0);  // d = -8
  Write(d.path() / "s.band" / "summary.csv", "");
  {
    std::ostringstream o;
    o << "index,run,status,case,v,ko,m\n";
    for (std::size_t i = 0; i < band.size(); ++i)
      o << i << ",runs/" << i << ",ok," << band[i].case_name << ",0.1," << band[i].ko << "," << Cell(band[i].m) << "\n";
    Write(d.path() / "s.band" / "summary.csv", o.str());
  }
  Protocol p;
  p.stages = {Stage("s", true)};
  p.unknowns = {Unknown("delay", {"s"})};
  p.claims.push_back(Trend("t", "s", {5}, {500}, -1, 0.05, {R("m", true)}));
  ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_TRUE(r.pass);
  EXPECT_NEAR(*r.band_low, -8.0, 1e-12);
  EXPECT_NEAR(*r.band_high, -3.0, 1e-12);
  EXPECT_TRUE(*r.holds_across_band);
  // A case in which the trend reverses: the band does not hold.
  std::string text = Read(d.path() / "s.band" / "summary.csv");
  text.replace(text.find("delay.low,0.1,500,6"), 19, "delay.low,0.1,500,9.5");
  Write(d.path() / "s.band" / "summary.csv", text);
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_NEAR(*r.band_high, 0.5, 1e-12);
  EXPECT_FALSE(*r.holds_across_band);
  EXPECT_NE(r.rule.find("does not hold in the band case(s) delay.low"), std::string::npos) << r.rule;
}

// ---- Pareto --------------------------------------------------------------------------------------
TEST(ParetoClaims, TheDistanceToTheFrontDecidesAndAKneeOnTheEdgeIsSaid) {
  TempDir d;
  // A 2 x 3 grid (k, ko): force f, displacement g per point (two seeds each, averaged).
  std::ostringstream o;
  o << "index,run,status,k,ko,replicate,f,g\n";
  struct P {
    double k, ko, f, g;
  };
  const std::vector<P> grid = {{10, 10, 1.0, 10.0}, {10, 50, 2.0, 4.0}, {10, 500, 10.0, 1.0},
                               {50, 10, 3.0, 5.0},  {50, 50, 2.2, 4.6}, {50, 500, 11.0, 9.0}};
  int i = 0;
  for (const P& q : grid)
    for (int rep = 0; rep < 2; ++rep, ++i)
      o << i << ",runs/" << i << ",ok," << q.k << "," << q.ko << "," << rep << "," << q.f + (rep ? 0.1 : -0.1) << ","
        << q.g << "\n";
  o << i << ",runs/" << i << ",\"diverged: x\",50,50,2,0,0\n";  // would dominate everything if averaged
  Write(d.path() / "pareto" / "summary.csv", o.str());
  Protocol p;
  p.stages = {Stage("pareto")};
  ProtocolClaim c;
  c.id = "pareto.k50.ko50";
  c.figure = "Figs. 4-5";
  c.role = ClaimRole::kTrend;
  c.stage = "pareto";
  ParetoTest t;
  t.point = {{"k", 50}, {"ko", 50}};
  t.force_metric = "f";
  t.displacement_metric = "g";
  t.max_distance = 0.1;
  c.pareto = t;
  c.readings = {R("f", true)};
  p.claims.push_back(c);
  ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  // (2.2, 4.6) off the front; nearest front point (2, 4); ranges: f 1..11 = 10, g 1..10 = 9.
  EXPECT_NEAR(*r.ours, std::hypot(0.2 / 10, 0.6 / 9), 1e-12);
  EXPECT_TRUE(r.pass) << r.rule;
  EXPECT_EQ(r.excluded, 1);
  EXPECT_NE(r.rule.find("off the front"), std::string::npos) << r.rule;
  // The knee is (10, 50): k at its smallest value, on the grid's edge.
  EXPECT_NE(r.rule.find("knee is at k = 10, ko = 50, on the grid's edge (k at its smallest value)"), std::string::npos)
      << r.rule;
  p.claims[0].pareto->max_distance = 0.05;
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_FALSE(r.pass);
  // A point the grid does not have.
  p.claims[0].pareto->point = {{"k", 20}, {"ko", 50}};
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_FALSE(r.pass);
  EXPECT_FALSE(r.ours.has_value());
  EXPECT_NE(r.rule.find("not in the grid"), std::string::npos) << r.rule;
}

// ---- behaviour claims -----------------------------------------------------------------------------
ProtocolClaim Behaviour(const std::string& id, const std::string& stage, std::vector<KeyValue> where,
                        std::optional<double> at_most, std::optional<double> at_least) {
  ProtocolClaim c;
  c.id = id;
  c.figure = "Sec. III";
  c.claim = "the robot stops";
  c.quantity = "the travel after the release";
  c.role = ClaimRole::kBehaviour;
  c.stage = stage;
  c.where = std::move(where);
  Reading r = R("m", true);
  r.at_most = at_most;
  r.at_least = at_least;
  c.readings = {r};
  return c;
}

TEST(BehaviourClaims, EveryRunMustMeetTheBoundAndOursIsTheWorstRun) {
  TempDir d;
  Protocol p;
  p.stages = {Stage("s")};
  p.claims = {Behaviour("b", "s", {}, 1.0, std::nullopt)};
  const std::vector<SummaryRun> good = {{"ok", 0.1, 0.2}, {"ok", 0.1, 0.5}, {"ok", 0.1, 1.0},
                                        {"ok", 0.3, 0.3}, {"ok", 0.3, 0.9}, {"ok", 0.3, 0.1}};
  WriteSummary(d.path() / "s" / "summary.csv", good, false, false, 3);
  ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_TRUE(r.pass) << r.rule;  // the bound itself meets it
  EXPECT_EQ(r.ours, 1.0);         // the worst run, not a mean
  EXPECT_EQ(r.n, 6);
  EXPECT_FALSE(r.ours_low.has_value());
  EXPECT_FALSE(r.paper.has_value());
  EXPECT_EQ(r.at_most, 1.0);
  EXPECT_NE(r.rule.find("the worst at v = 0.1, replicate = 2"), std::string::npos) << r.rule;
  // One run in six over the bound fails the claim, and the rule names it.
  std::vector<SummaryRun> one_bad = good;
  one_bad[4].m = 1.01;
  WriteSummary(d.path() / "s" / "summary.csv", one_bad, false, false, 3);
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.ours, 1.01);
  EXPECT_NE(r.rule.find("FAIL: 1 run(s) outside the bound, first at v = 0.3, replicate = 1 (1.01)"), std::string::npos)
      << r.rule;
  // A run without a value (e.g. a latch that never completes) does not meet a bound ...
  std::vector<SummaryRun> null_value = good;
  null_value[1].m = kNaN;
  WriteSummary(d.path() / "s" / "summary.csv", null_value, false, false, 3);
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.rule.find("(null)"), std::string::npos) << r.rule;
  // ... and a run that is not ok is not a run in which the behaviour was shown.
  std::vector<SummaryRun> diverged = good;
  diverged[5].status = "diverged: x";
  WriteSummary(d.path() / "s" / "summary.csv", diverged, false, false, 3);
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.excluded, 1);
  EXPECT_EQ(r.n, 5);
  // `where` restricts the runs judged: at v = 0.1 only.
  p.claims[0].where = {{"v", 0.1}};
  WriteSummary(d.path() / "s" / "summary.csv", one_bad, false, false, 3);
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_TRUE(r.pass) << r.rule;
  EXPECT_EQ(r.n, 3);
  // A lower bound: ours is the smallest value.
  p.claims[0] = Behaviour("b", "s", {}, std::nullopt, 0.1);
  WriteSummary(d.path() / "s" / "summary.csv", good, false, false, 3);
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_TRUE(r.pass) << r.rule;
  EXPECT_EQ(r.ours, 0.1);
  p.claims[0] = Behaviour("b", "s", {}, std::nullopt, 0.15);
  EXPECT_FALSE(EvaluateClaims(p, Inputs(d)).at(0).pass);
  // Not run: FAIL, said.
  fs::remove_all(d.path() / "s");
  r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.rule.find("not run"), std::string::npos) << r.rule;
}

TEST(BehaviourClaims, ABandCaseHoldsOnlyIfEveryRunOfItMeetsTheBound) {
  TempDir d;
  Protocol p;
  p.stages = {Stage("s", true)};
  p.unknowns = {Unknown("delay", {"s"})};
  p.claims = {Behaviour("b", "s", {}, 1.0, std::nullopt)};
  WriteSummary(d.path() / "s" / "summary.csv", {{"ok", 0.1, 0.2}, {"ok", 0.3, 0.4}});
  WriteSummary(d.path() / "s.band" / "summary.csv",
               {{"ok", 0.1, 0.5, "delay.low"}, {"ok", 0.3, 0.6, "delay.low"}, {"ok", 0.1, 0.7, "delay.high"},
                {"ok", 0.3, 1.5, "delay.high"}},
               true);
  const ClaimResult r = EvaluateClaims(p, Inputs(d)).at(0);
  EXPECT_TRUE(r.pass) << r.rule;  // the nominal runs decide
  ASSERT_TRUE(r.holds_across_band.has_value());
  EXPECT_FALSE(*r.holds_across_band);
  EXPECT_EQ(r.band_low, 0.4);   // each case's worst run, and the nominal's
  EXPECT_EQ(r.band_high, 1.5);
  EXPECT_NE(r.rule.find("does not hold in the band case(s) delay.high"), std::string::npos) << r.rule;
}

TEST(BehaviourClaims, TheyAreCountedInTheHeadlineAndShowTheirBound) {
  TempDir d;
  Protocol p;
  p.stages = {Stage("s")};
  p.claims = {Behaviour("b.stop", "s", {}, 1e-3, std::nullopt), Behaviour("b.yield", "s", {}, std::nullopt, 1e-4)};
  WriteSummary(d.path() / "s" / "summary.csv", {{"ok", 0.1, 5e-4}, {"ok", 0.3, 2e-3}});
  const std::vector<ClaimResult> rs = EvaluateClaims(p, Inputs(d));
  ASSERT_EQ(rs.size(), 2u);
  EXPECT_FALSE(rs[0].pass);
  EXPECT_TRUE(rs[1].pass);
  const Headline h = HeadlineCount(rs);
  EXPECT_EQ(h.counted, 2);
  EXPECT_EQ(h.pass, 1);
  ReportInputs in = Inputs(d);
  WriteClaimsJson(rs, in);
  const YAML::Node root = YAML::LoadFile((d.path() / "claims.json").string());
  EXPECT_EQ(root["claims"][0]["role"].as<std::string>(), "behaviour");
  EXPECT_EQ(root["claims"][0]["at_most"].as<double>(), 1e-3);
  EXPECT_TRUE(root["claims"][0]["at_least"].IsNull());
  EXPECT_EQ(root["claims"][1]["at_least"].as<double>(), 1e-4);
  const std::string s = ReproductionSummaryMarkdown(d.path() / "claims.json");
  EXPECT_NE(s.find("| b.stop (Sec. III) | behaviour | `m` | - | 0.002 | - | ≤ 0.001 | - | - | **FAIL** |"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("| b.yield (Sec. III) | behaviour | `m` | - | 0.0005 | - | ≥ 0.0001 | - | - | PASS |"),
            std::string::npos)
      << s;
  WriteReportMarkdown(in, p, rs);
  const std::string md = Read(d.path() / "report.md");
  const std::size_t section = md.find("## Behaviour after the detection");
  ASSERT_NE(section, std::string::npos) << md;
  EXPECT_NE(md.find("| b.stop | **primary** | `m` | - | 0.002 | - | <= 0.001 |", section), std::string::npos) << md;
}

// ---- the headline, claims.json, report.md ------------------------------------------------------
// A protocol with one claim of each role (a calibration that PASSes, a prediction that FAILs, a trend
// that PASSes, each with a secondary reading) on one stage folder, and a calibration.json.
class Outputs : public ::testing::Test {
 protected:
  void SetUp() override {
    std::vector<SummaryRun> runs = {{"ok", 0.1, 0.76}, {"ok", 0.1, 0.78}, {"ok", 0.1, 0.74},
                             {"ok", 0.3, 1.10}, {"ok", 0.3, 1.12}, {"ok", 0.3, 1.08}};
    std::ostringstream o;
    o << "index,run,status,v,replicate,m,m2\n";
    for (std::size_t i = 0; i < runs.size(); ++i)
      o << i << ",runs/" << i << ",ok," << runs[i].v << "," << i % 3 << "," << Cell(runs[i].m) << ","
        << Cell(0.1 + 0.2) << "\n";
    Write(d_.path() / "h" / "summary.csv", o.str());
    WriteKoSweep(d_.path() / "k" / "summary.csv", {{5, {10.0, 10.1, 9.9}}, {500, {5.0, 5.1, 4.9}}});
    Write(d_.path() / "calibration.json",
          "{\"objective\": \"sum_sq_log_error\", \"sweep\": \"calibration\", \"points\": 12,\n"
          " \"targets\": [\"cal\"],\n"
          " \"chosen\": {\"index\": 3, \"run\": \"0003\", \"objective\": 0.0012,\n"
          "            \"parameters\": {\"obstacle.forearm.mount_stiffness\": 25000},\n"
          "            \"readings\": {\"cal\": 0.77}}}\n");
    p_.file = "protocol.yaml";
    p_.stages = {Stage("h"), Stage("k")};
    ProtocolCalibration cal;
    cal.sweep = "/x/calibrate_forearm.yaml";
    cal.targets = {"cal"};
    cal.applies_to = {"h"};
    p_.calibration = cal;
    p_.claims.push_back(Value("cal", ClaimRole::kCalibration, "h", {{"v", 0.1}}, 0.76, 0.15, {R("m", true), R("m2", false)}));
    p_.claims.push_back(Value("pred", ClaimRole::kPrediction, "h", {{"v", 0.3}}, 1.64, 0.15, {R("m", true), R("m2", false)}));
    p_.claims.push_back(Trend("trend", "k", {5}, {500}, -1, 0.05, {R("m", true), R("m", false, true)}));
  }
  TempDir d_;
  Protocol p_;
};

TEST_F(Outputs, CalibrationTargetsAndSecondaryReadingsAreNeverCounted) {
  const std::vector<ClaimResult> rs = EvaluateClaims(p_, Inputs(d_));
  ASSERT_EQ(rs.size(), 6u);
  EXPECT_TRUE(Find(rs, "cal").pass);
  EXPECT_FALSE(Find(rs, "pred").pass);
  EXPECT_TRUE(Find(rs, "trend").pass);
  EXPECT_EQ(Find(rs, "cal").role, ClaimRole::kCalibration);
  const Headline h = HeadlineCount(rs);
  EXPECT_EQ(h.counted, 2);  // pred and trend; not cal, not the secondary readings
  EXPECT_EQ(h.pass, 1);
  EXPECT_EQ(h.Text(), "1 of 2 predictions, trends and behaviour claims PASS (primary readings)");
}

TEST_F(Outputs, ClaimsJsonHasEveryFieldWithNullsAndRoundTripNumbers) {
  const std::vector<ClaimResult> rs = EvaluateClaims(p_, Inputs(d_));
  ReportInputs in = Inputs(d_);
  std::vector<std::string> noted;
  in.note = [&](const std::string& n) {
    noted.push_back(n);
    EXPECT_FALSE(fs::exists(d_.path() / n)) << "noted after it was written";
  };
  WriteClaimsJson(rs, in);
  EXPECT_EQ(noted, (std::vector<std::string>{"claims.json"}));
  const YAML::Node root = YAML::LoadFile((d_.path() / "claims.json").string());
  ASSERT_TRUE(root["claims"].IsSequence());
  ASSERT_EQ(root["claims"].size(), rs.size());
  EXPECT_EQ(root["scope"].as<std::string>(), "default");
  EXPECT_EQ(root["headline"]["pass"].as<int>(), 1);
  EXPECT_EQ(root["headline"]["counted"].as<int>(), 2);
  // calibration.json's content, its quoted run number still a string.
  EXPECT_EQ(root["calibration"]["chosen"]["run"].as<std::string>(), "0003");
  EXPECT_EQ(root["calibration"]["chosen"]["parameters"]["obstacle.forearm.mount_stiffness"].as<double>(), 25000);
  const std::set<std::string> required = {"id", "figure", "claim", "quantity", "reading", "primary", "role",
                                          "paper", "ours", "ours_low", "ours_high", "band_low", "band_high",
                                          "signed_error", "tolerance", "rule", "result"};
  for (const YAML::Node& c : root["claims"]) {
    std::set<std::string> keys;
    for (const auto& kv : c) keys.insert(kv.first.as<std::string>());
    for (const std::string& k : required) EXPECT_TRUE(keys.count(k)) << k << " missing in " << c["id"];
  }
  const YAML::Node cal = root["claims"][0], cal2 = root["claims"][1], trend = root["claims"][4];
  EXPECT_EQ(cal["id"].as<std::string>(), "cal");
  EXPECT_EQ(cal["role"].as<std::string>(), "calibration");
  EXPECT_EQ(cal["primary"].as<bool>(), true);
  EXPECT_EQ(cal2["primary"].as<bool>(), false);
  EXPECT_EQ(cal["result"].as<std::string>(), "PASS");
  EXPECT_EQ(root["claims"][2]["result"].as<std::string>(), "FAIL");
  // Numbers read back exactly (the shortest text that round-trips).
  EXPECT_NEAR(cal2["ours"].as<double>(), 0.3, 1e-15);
  EXPECT_EQ(cal2["ours"].as<double>(), *rs[1].ours);
  EXPECT_EQ(cal["ours_low"].as<double>(), *rs[0].ours_low);
  EXPECT_EQ(cal["signed_error"].as<double>(), *rs[0].signed_error);
  // Absent values are null: no band here; a trend has no paper, tolerance or signed error.
  EXPECT_TRUE(cal["band_low"].IsNull());
  EXPECT_TRUE(cal["band_high"].IsNull());
  EXPECT_TRUE(cal["holds_across_band"].IsNull());
  EXPECT_TRUE(trend["paper"].IsNull());
  EXPECT_TRUE(trend["tolerance"].IsNull());
  EXPECT_TRUE(trend["signed_error"].IsNull());
  EXPECT_FALSE(trend["ours_low"].IsNull());
  EXPECT_EQ(trend["role"].as<std::string>(), "trend");
  // Only the file itself is left: no temporary beside it.
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(d_.path()))
    if (e.is_regular_file()) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"calibration.json", "claims.json"}));
}

TEST_F(Outputs, ReportMarkdownIsMadeFromTheClaimsWithTheRolesApart) {
  std::vector<ClaimResult> rs = EvaluateClaims(p_, Inputs(d_));
  ReportInputs in = Inputs(d_);
  std::vector<std::string> noted;
  in.note = [&](const std::string& n) { noted.push_back(n); };
  // A number only the ClaimResult has: the report must print it, not recompute it.
  rs[2].ours = 1.2345;
  WriteReportMarkdown(in, p_, rs);
  EXPECT_EQ(noted, (std::vector<std::string>{"report.md"}));
  const std::string md = Read(d_.path() / "report.md");
  EXPECT_NE(md.find("**1 of 2 predictions, trends and behaviour claims PASS (primary readings)**"), std::string::npos)
      << md;
  const std::size_t pred = md.find("## Predictions"), trend = md.find("## Trends"),
                    cal = md.find("## Calibration targets (fitted: not confirmations)");
  ASSERT_NE(pred, std::string::npos);
  ASSERT_NE(trend, std::string::npos);
  ASSERT_NE(cal, std::string::npos);
  EXPECT_LT(pred, trend);
  EXPECT_LT(trend, cal);
  // The prediction's primary row, between its heading and the next, with its printed numbers.
  const std::string preds = md.substr(pred, trend - pred);
  EXPECT_NE(preds.find("| pred | **primary** | `m` | 1.64 | 1.234"), std::string::npos) << preds;
  EXPECT_NE(preds.find("| pred |  | `m2` |"), std::string::npos) << preds;
  EXPECT_EQ(preds.find("| cal |"), std::string::npos);
  EXPECT_NE(preds.find("±15 %"), std::string::npos);
  EXPECT_NE(preds.find("**FAIL**"), std::string::npos);
  // The calibration section from calibration.json.
  EXPECT_NE(md.find("`obstacle.forearm.mount_stiffness` = 25000"), std::string::npos) << md;
  EXPECT_NE(md.find("of 12 points"), std::string::npos) << md;
  EXPECT_NE(md.find("calibrate_forearm.yaml"), std::string::npos) << md;
}

// ---- the README's reproduction summary ----------------------------------------------------------
TEST(ReadmeSummary, TheReadmeBlockIsWhatTheGeneratorMakesOfTheCommittedClaims) {
  const fs::path root = REFSHAPE_SOURCE_DIR;
  const std::string summary = ReproductionSummaryMarkdown(root / "docs" / "reproduction" / "claims.json");
  const std::string readme = Read(root / "README.md");
  EXPECT_EQ(ReplaceReadmeSummary(readme, summary, "README.md"), readme)
      << "README.md's reproduction summary is stale: run scripts/update_readme_summary.sh";
  EXPECT_NE(summary.find(" PASS (primary readings)"), std::string::npos) << summary;
}

TEST(ReadmeSummary, TheSummaryComesFromClaimsJsonAndTheMarkersAreRequired) {
  TempDir d;
  std::vector<ClaimResult> rs(2);
  rs[0].id = "fig6.force.v0.3";
  rs[0].figure = "Fig. 6";
  rs[0].reading = "peak_force_measured_any_axis";
  rs[0].primary = true;
  rs[0].paper = 1.64;
  rs[0].ours = 1.1;
  rs[0].ours_low = 1.05;
  rs[0].ours_high = 1.15;
  rs[0].signed_error = (1.1 - 1.64) / 1.64;
  rs[0].tolerance = 0.15;
  rs[0].unit = "N";
  rs[1] = rs[0];
  rs[1].primary = false;  // secondary: not in the summary
  rs[1].reading = "peak_force_measured";
  ReportInputs in = Inputs(d);
  WriteClaimsJson(rs, in);
  const std::string s = ReproductionSummaryMarkdown(d.path() / "claims.json");
  EXPECT_NE(s.find("**0 of 1 predictions, trends and behaviour claims PASS (primary readings)**"), std::string::npos)
      << s;
  EXPECT_NE(s.find("| fig6.force.v0.3 (Fig. 6) | prediction | `peak_force_measured_any_axis` | 1.64 N | 1.1 N [1.05, "
                   "1.15] | -32.9 % | ±15 % | - | - | **FAIL** |"),
            std::string::npos)
      << s;
  EXPECT_EQ(s.find("`peak_force_measured`"), std::string::npos) << s;
  EXPECT_NE(s.find("Calibration: none recorded"), std::string::npos) << s;
  const std::string readme = std::string("# x\n") + kReadmeSummaryBegin + "\nold\n" + kReadmeSummaryEnd + "\nrest\n";
  EXPECT_EQ(ReplaceReadmeSummary(readme, "new\n", "R"),
            std::string("# x\n") + kReadmeSummaryBegin + "\nnew\n" + kReadmeSummaryEnd + "\nrest\n");
  EXPECT_THROW(ReplaceReadmeSummary("# no markers\n", "new\n", "R"), io::InputError);
  Write(d.path() / "bad.json", "{\"claims\": 3}");
  EXPECT_THROW(ReproductionSummaryMarkdown(d.path() / "bad.json"), io::InputError);
  EXPECT_THROW(ReproductionSummaryMarkdown(d.path() / "absent.json"), io::InputError);
}

}  // namespace
}  // namespace refshape::experiments
