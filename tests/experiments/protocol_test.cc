// LoadProtocol (experiments/reproduce/protocol.h): the shipped protocol loads, and every kind of bad
// input is one io::InputError naming the protocol file, the line, the key and the value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "refshape/io/input_error.h"
#include "refshape/experiments/reproduce/protocol.h"
#include "cli_test_util.h"

namespace refshape::experiments {
namespace {
namespace fs = std::filesystem;

TEST(Protocol, TheShippedProtocolLoads) {
  const fs::path file = fs::path(REFSHAPE_SOURCE_DIR) / "scenarios" / "paper" / "protocol.yaml";
  const Protocol p = LoadProtocol(file);
  ASSERT_FALSE(p.stages.empty());
  ASSERT_TRUE(p.calibration.has_value());
  EXPECT_FALSE(p.calibration->targets.empty());
  for (const std::string& t : p.calibration->targets) {
    ASSERT_NE(p.FindClaim(t), nullptr) << t;
    EXPECT_EQ(p.FindClaim(t)->role, ClaimRole::kCalibration) << t;
  }
  // The calibration chooses only among points where the forearm's behaviour claims hold (the latch
  // completes, no creep, the robot stops, it yields, C1 at the calibration's 0.1 m/s).
  for (const char* id : {"behaviour.yield.human", "behaviour.stop.human", "behaviour.latch.human",
                         "behaviour.creep.human", "behaviour.c1.human.v0.1"})
    EXPECT_NE(std::find(p.calibration->admissible.begin(), p.calibration->admissible.end(), id),
              p.calibration->admissible.end())
        << id;
  for (const ProtocolStage& s : p.stages) {
    EXPECT_TRUE(s.sweep.is_absolute()) << s.name;
    EXPECT_TRUE(fs::is_regular_file(s.sweep)) << s.name;
    EXPECT_GE(s.full_replicates, s.replicates) << s.name;
  }
  for (const ProtocolClaim& c : p.claims) {
    int primaries = 0;
    for (const Reading& r : c.readings) primaries += r.primary ? 1 : 0;
    EXPECT_EQ(primaries, 1) << c.id;
    EXPECT_NE(p.FindStage(c.stage), nullptr) << c.id;
    EXPECT_EQ(c.role == ClaimRole::kTrend || c.role == ClaimRole::kBehaviour, !c.paper.has_value()) << c.id;
    // A behaviour claim's every reading has a bound; no other claim's has one.
    for (const Reading& r : c.readings)
      EXPECT_EQ(c.role == ClaimRole::kBehaviour, r.at_most.has_value() || r.at_least.has_value()) << c.id;
  }
  // The behaviour claims of Section III, on wood and on the forearm.
  for (const char* id : {"behaviour.yield", "behaviour.stop", "behaviour.latch", "behaviour.creep"})
    for (const char* surface : {".wood", ".human"}) {
      const ProtocolClaim* c = p.FindClaim(std::string(id) + surface);
      ASSERT_NE(c, nullptr) << id << surface;
      EXPECT_EQ(c->role, ClaimRole::kBehaviour);
    }
  for (const char* id : {"behaviour.c1.wood.v0.1", "behaviour.c1.wood.v0.2", "behaviour.c1.human.v0.1",
                         "behaviour.c1.human.v0.3"}) {
    const ProtocolClaim* c = p.FindClaim(id);
    ASSERT_NE(c, nullptr) << id;
    EXPECT_EQ(c->role, ClaimRole::kBehaviour);
    // The bound is the claim's contact speed (the step of a reaction switched in at once).
    double v = 0;
    for (const KeyValue& kv : c->where)
      if (kv.first == "trajectory.contact_velocity") v = kv.second;
    EXPECT_EQ(c->readings.at(0).at_most, v) << id;
  }
  EXPECT_STREQ(ClaimRoleName(ClaimRole::kBehaviour), "behaviour");
  EXPECT_STREQ(ClaimRoleName(ClaimRole::kCalibration), "calibration");
  EXPECT_STREQ(ClaimRoleName(ClaimRole::kPrediction), "prediction");
  EXPECT_STREQ(ClaimRoleName(ClaimRole::kTrend), "trend");
}

TEST(Protocol, TheBehaviourAPointMustShowIsItsStagesBehaviourClaimsThere) {
  const Protocol p = LoadProtocol(fs::path(REFSHAPE_SOURCE_DIR) / "scenarios" / "paper" / "protocol.yaml");
  // The calibration's runs: the forearm at 0.1 m/s.
  const std::vector<const ProtocolClaim*> at = BehaviourClaimsAt(p, "fig6_human", {{"trajectory.contact_velocity", 0.1}});
  std::vector<std::string> ids;
  for (const ProtocolClaim* c : at) ids.push_back(c->id);
  EXPECT_EQ(ids, (std::vector<std::string>{"behaviour.yield.human", "behaviour.stop.human", "behaviour.latch.human",
                                           "behaviour.creep.human", "behaviour.c1.human.v0.1"}));
  EXPECT_TRUE(BehaviourClaimsAt(p, "strategies", {}).empty());
  // A run that behaves, and one whose latch stalled.
  std::map<std::string, double> run = {{"yield_after_detect", 0.002}, {"disp_after_release", 1e-4},
                                       {"latch_stalled", 0},          {"creep_after_detect", 0},
                                       {"ref_jump_transition", 0.03}};
  auto metric = [&](const std::string& name) { return run.count(name) ? run.at(name) : std::nan(""); };
  EXPECT_EQ(BehaviourFailure(at, metric), "");
  run["latch_stalled"] = 1;
  EXPECT_EQ(BehaviourFailure(at, metric), "behaviour.latch.human: latch_stalled = 1 (allowed: <= 0)");
  run["latch_stalled"] = 0;
  run.erase("disp_after_release");  // null: the force never dropped below fth
  EXPECT_EQ(BehaviourFailure(at, metric), "behaviour.stop.human: disp_after_release = null (allowed: <= 0.001)");
}

// A small valid protocol (line numbers matter: the table below names them).
const char* const kValid =
    "stages:\n"                                                   // 1
    "  - name: wood\n"                                            // 2
    "    sweep: wood.yaml\n"                                      // 3
    "    replicates: 2\n"                                         // 4
    "    full_replicates: 3\n"                                    // 5
    "    band:\n"                                                 // 6
    "      strategy.shaper.k: [5]\n"                              // 7
    "  - name: human\n"                                           // 8
    "    sweep: human.yaml\n"                                     // 9
    "    calibrated: true\n"                                      // 10
    "calibration:\n"                                              // 11
    "  sweep: cal.yaml\n"                                         // 12
    "  targets: [h.force]\n"                                      // 13
    "  applies_to: [human]\n"                                     // 14
    "unknowns:\n"                                                 // 15
    "  - name: delay\n"                                           // 16
    "    key: sensor.delay\n"                                     // 17
    "    nominal: 0.005\n"                                        // 18
    "    low: 0.0\n"                                              // 19
    "    high: 0.03\n"                                            // 20
    "    stages: [wood]\n"                                        // 21
    "    source: \"an estimate\"\n"                               // 22
    "claims:\n"                                                   // 23
    "  - id: w.trend\n"                                           // 24
    "    figure: \"Fig. 4\"\n"                                    // 25
    "    claim: \"reducing k\"\n"                                 // 26
    "    quantity: \"force\"\n"                                   // 27
    "    role: trend\n"                                           // 28
    "    stage: wood\n"                                           // 29
    "    where: {trajectory.contact_velocity: 0.1}\n"             // 30
    "    trend: {axis: strategy.shaper.k, low_end: [5], plateau: [50], direction: 1}\n"  // 31
    "    readings:\n"                                             // 32
    "      - metric: peak_force_measured\n"                       // 33
    "        primary: true\n"                                     // 34
    "        argument: \"the norm\"\n"                            // 35
    "  - id: h.force\n"                                           // 36
    "    figure: \"Fig. 6\"\n"                                    // 37
    "    claim: \"0.76N\"\n"                                      // 38
    "    quantity: \"force\"\n"                                   // 39
    "    role: calibration\n"                                     // 40
    "    stage: human\n"                                          // 41
    "    where: {trajectory.contact_velocity: 0.1}\n"             // 42
    "    paper: 0.76\n"                                           // 43
    "    tolerance: 0.15\n"                                       // 44
    "    readings:\n"                                             // 45
    "      - metric: peak_force_measured_any_axis\n"              // 46
    "        primary: true\n"                                     // 47
    "        argument: \"in any direction\"\n"                    // 48
    "      - metric: disp_3d_from_detect\n";                      // 49

class ProtocolFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string src = REFSHAPE_SOURCE_DIR;
    std::ofstream(dir_.path() / "wood.yaml")
        << "base: " << src << "/scenarios/wood_contact.yaml\n"
        << "axes:\n  - {key: trajectory.contact_velocity, values: [0.1, 0.2]}\n"
           "  - {key: strategy.shaper.k, values: [5, 50]}\n";
    std::ofstream(dir_.path() / "human.yaml")
        << "base: " << src << "/scenarios/human_contact.yaml\n"
        << "axes:\n  - {key: trajectory.contact_velocity, values: [0.1, 0.3]}\n";
    std::ofstream(dir_.path() / "cal.yaml")
        << "base: " << src << "/scenarios/human_contact.yaml\n"
        << "set: {trajectory.contact_velocity: 0.1}\n"
           "axes:\n  - {key: obstacle.forearm.skin_stiffness, values: [100, 200]}\n";
    std::ofstream(dir_.path() / "cases.yaml")
        << "base: " << src << "/scenarios/wood_contact.yaml\n"
        << "cases: {a: {strategy.shaper.k: 5}}\naxes:\n  - {key: trajectory.contact_velocity, values: [0.1]}\n";
  }
  // LoadProtocol of `text`; the message of its InputError, or "" if it loaded.
  std::string Load(const std::string& text) {
    std::ofstream(file()) << text;
    try {
      LoadProtocol(file());
    } catch (const io::InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path file() const { return dir_.path() / "protocol.yaml"; }
  refshape::testing::ScratchDir dir_{"protocol"};
};

TEST_F(ProtocolFile, TheSmallProtocolLoadsWithEveryField) {
  ASSERT_EQ(Load(kValid), "");
  const Protocol p = LoadProtocol(file());
  ASSERT_EQ(p.stages.size(), 2u);
  EXPECT_EQ(p.stages[0].replicates, 2);
  EXPECT_EQ(p.stages[0].full_replicates, 3);
  ASSERT_TRUE(p.stages[0].band);
  ASSERT_EQ(p.stages[0].band_axes.size(), 1u);
  EXPECT_EQ(p.stages[0].band_axes[0].first, "strategy.shaper.k");
  EXPECT_EQ(p.stages[0].band_axes[0].second, std::vector<double>{5});
  EXPECT_FALSE(p.stages[1].band);
  EXPECT_TRUE(p.stages[1].calibrated);
  EXPECT_EQ(p.stages[1].sweep, fs::absolute(dir_.path() / "human.yaml").lexically_normal());
  ASSERT_EQ(p.unknowns.size(), 1u);
  EXPECT_DOUBLE_EQ(p.unknowns[0].high, 0.03);
  EXPECT_TRUE(p.unknowns[0].in_default);
  ASSERT_EQ(p.claims.size(), 2u);
  ASSERT_TRUE(p.claims[0].trend.has_value());
  EXPECT_EQ(p.claims[0].trend->direction, 1);
  EXPECT_EQ(p.claims[1].role, ClaimRole::kCalibration);
  EXPECT_DOUBLE_EQ(*p.claims[1].paper, 0.76);
  ASSERT_EQ(p.claims[1].readings.size(), 2u);
  EXPECT_TRUE(p.claims[1].readings[0].primary);
  EXPECT_FALSE(p.claims[1].readings[1].primary);
}

struct BadInput {
  const char* what;     // the check
  const char* find;     // replaced in kValid ...
  const char* replace;  // ... by this
  const char* message;  // expected in the message, after "protocol.yaml:LINE: "
  int line;
};

TEST_F(ProtocolFile, EachKindOfBadInputIsOneLineNamingLineKeyAndValue) {
  const BadInput cases[] = {
      {"unknown key", "    replicates: 2\n", "    replicates: 2\n    replicate: 3\n",
       "replicate", 5},
      {"missing sweep file", "sweep: wood.yaml", "sweep: nowhere.yaml",
       "key 'stages[0].sweep': value 'nowhere.yaml' does not name an existing file", 3},
      {"stage name twice", "name: human", "name: wood", "value 'wood' is given twice", 8},
      {"stage's sweep has cases", "sweep: wood.yaml", "sweep: cases.yaml", "has its own cases or replicates", 3},
      {"full_replicates below replicates", "full_replicates: 3", "full_replicates: 1",
       "key 'stages[0].full_replicates': value '1' is less than replicates", 5},
      {"band axis not swept", "strategy.shaper.k: [5]", "strategy.shaper.ko: [5]",
       "key 'stages[0].band.strategy.shaper.ko': value 'strategy.shaper.ko' is not an axis of stage 'wood'", 7},
      {"band value not an axis value", "strategy.shaper.k: [5]", "strategy.shaper.k: [7]",
       "key 'stages[0].band.strategy.shaper.k': value '7' is not a value stage 'wood' runs; allowed: one of "
       "the values of axis 'strategy.shaper.k': 5, 50",
       7},
      {"claim names an unknown stage", "    stage: wood\n", "    stage: steel\n",
       "key 'claims[0].stage': value 'steel' is not a stage of the protocol; allowed: one of wood, human", 29},
      {"claim's where names an axis its stage does not sweep", "    where: {trajectory.contact_velocity: 0.1}\n    trend",
       "    where: {strategy.shaper.ko: 0.1}\n    trend",
       "key 'claims[0].where.strategy.shaper.ko': value 'strategy.shaper.ko' is not an axis of stage 'wood'", 30},
      {"where value not an axis value", "    where: {trajectory.contact_velocity: 0.1}\n    paper",
       "    where: {trajectory.contact_velocity: 0.2}\n    paper",
       "key 'claims[1].where.trajectory.contact_velocity': value '0.2' is not a value stage "
       "'human' runs",
       42},
      {"value claim leaves an axis free", "    where: {trajectory.contact_velocity: 0.1}\n    paper",
       "    where: {}\n    paper", "does not fix axis 'trajectory.contact_velocity' of stage 'human'", 42},
      {"trend low_end not an axis value", "low_end: [5]", "low_end: [6]",
       "key 'claims[0].trend.low_end': value '6' is not a value stage 'wood' runs", 31},
      {"no primary reading", "        primary: true\n        argument: \"the norm\"\n", "",
       "key 'claims[0].readings': value '' has no primary reading", 33},
      {"two primary readings", "      - metric: disp_3d_from_detect\n",
       "      - metric: disp_3d_from_detect\n        primary: true\n        argument: \"x\"\n",
       "key 'claims[1].readings[1].primary': value 'true' is a second primary reading", 50},
      {"metric unknown to the schema", "metric: peak_force_measured\n", "metric: peak_force\n",
       "key 'claims[0].readings[0].metric': value 'peak_force' is not a metric", 33},
      {"value claim without a tolerance", "    tolerance: 0.15\n", "",
       "key 'claims[1].tolerance' is missing; allowed: a calibration claim has the paper's number", 36},
      {"value claim without the paper's number", "    paper: 0.76\n", "",
       "key 'claims[1].paper' is missing; allowed: a calibration claim has the paper's number", 36},
      {"trend claim with a paper number", "    role: trend\n", "    role: trend\n    paper: 3\n",
       "key 'claims[0].paper': value '3' is given for a trend claim", 29},
      {"low above nominal", "    low: 0.0\n", "    low: 0.01\n",
       "key 'unknowns[0].low': value '0.01' is above the nominal 0.005", 19},
      {"high below nominal", "    high: 0.03\n", "    high: 0.001\n",
       "key 'unknowns[0].high': value '0.001' is below the nominal 0.005", 20},
      {"unknown lists an unknown stage", "    stages: [wood]\n", "    stages: [steel]\n",
       "key 'unknowns[0].stages': value 'steel' is not a stage of the protocol", 21},
      {"unknown sets a key its stage sweeps", "    key: sensor.delay\n", "    key: strategy.shaper.k\n",
       "key 'unknowns[0].stages': value 'wood' sweeps 'strategy.shaper.k', which this unknown sets", 21},
      {"unknown without a source", "    source: \"an estimate\"\n", "", "key 'unknowns[0].source' is missing; allowed: why this range", 16},
      // Said as what it is (before: "is missing or empty" for both).
      {"unknown with an empty source", "    source: \"an estimate\"\n", "    source: \"\"\n",
       "key 'unknowns[0].source': value '' is empty", 22},  // the line of the empty value
      {"calibration target not a calibration claim", "targets: [h.force]", "targets: [w.trend]",
       "key 'calibration.targets': value 'w.trend' is a claim whose role is not calibration", 13},
      {"calibration admissible names a claim that is not a behaviour claim", "targets: [h.force]",
       "targets: [h.force]\n  admissible: [w.trend]",
       "key 'calibration.admissible': value 'w.trend' is a claim whose role is not behaviour; allowed: the ids of "
       "claims with role behaviour",
       14},
      {"calibration admissible names no claim", "targets: [h.force]", "targets: [h.force]\n  admissible: [h.latch]",
       "key 'calibration.admissible': value 'h.latch' is not a claim of the protocol", 14},
      {"calibrated stage the calibration does not apply to", "    sweep: wood.yaml\n",
       "    sweep: wood.yaml\n    calibrated: true\n",
       "key 'stages.wood.calibrated': value 'true' but the calibration does not apply to it", 2},
      {"unknown the calibration fits", "    key: sensor.delay\n    nominal: 0.005\n    low: 0.0\n    high: 0.03\n    stages: [wood]\n",
       "    key: obstacle.forearm.skin_stiffness\n    nominal: 100\n    low: 50\n    high: 200\n    stages: [human]\n",
       "key 'unknowns.delay.key': value 'obstacle.forearm.skin_stiffness' is a parameter the calibration fits for "
       "stage 'human'",
       16},
      {"unknown role", "role: trend", "role: guess", "key 'claims[0].role': value 'guess'", 28},
      {"behaviour claim with a trend test", "role: trend", "role: behaviour",
       "is given for a behaviour claim; allowed: no paper number, tolerance, trend or pareto for role behaviour", 31},
      {"behaviour reading without a bound",
       "    role: trend\n    stage: wood\n    where: {trajectory.contact_velocity: 0.1}\n"
       "    trend: {axis: strategy.shaper.k, low_end: [5], plateau: [50], direction: 1}\n",
       "    role: behaviour\n    stage: wood\n    where: {trajectory.contact_velocity: 0.1}\n",
       "key 'claims[0].readings[0].at_most' is missing; allowed: a bound for every reading of a "
       "behaviour claim",
       32},
      {"behaviour claim with the paper's number", "    role: trend\n    stage: wood\n    where: {trajectory.contact_velocity: 0.1}\n"
       "    trend: {axis: strategy.shaper.k, low_end: [5], plateau: [50], direction: 1}\n",
       "    role: behaviour\n    stage: wood\n    paper: 2\n", "key 'claims[0].paper': value '2' is given for a behaviour claim", 30},
      {"bound on a reading of another role", "        argument: \"in any direction\"\n",
       "        argument: \"in any direction\"\n        at_most: 1\n",
       "key 'claims[1].readings[0].at_most': value '1' is given for a calibration claim", 49},
  };
  for (const BadInput& c : cases) {
    std::string text = kValid;
    const std::size_t at = text.find(c.find);
    ASSERT_NE(at, std::string::npos) << c.what;
    text.replace(at, std::string(c.find).size(), c.replace);
    const std::string message = Load(text);
    EXPECT_NE(message.find(file().string() + ":" + std::to_string(c.line) + ": "), std::string::npos)
        << c.what << ": " << message;
    EXPECT_NE(message.find(c.message), std::string::npos) << c.what << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << c.what << ": " << message;
  }
}

// A categorical unknown: `values` (names or numbers as written) with the nominal among them; its
// band cases are the other values, named by value.
TEST_F(ProtocolFile, ACategoricalUnknownListsItsValuesAndRunsEachButTheNominal) {
  const std::string numeric = "    nominal: 0.005\n    low: 0.0\n    high: 0.03\n";
  auto with = [&](const std::string& lines, const std::string& key = "") {
    std::string text = kValid;
    text.replace(text.find(numeric), numeric.size(), lines);
    if (!key.empty()) text.replace(text.find("key: sensor.delay"), 17, "key: " + key);
    return text;
  };
  ASSERT_EQ(Load(with("    nominal: computed_torque\n    values: [computed_torque, pd_gravity]\n", "controller.type")), "");
  Protocol p = LoadProtocol(file());
  ASSERT_EQ(p.unknowns.size(), 1u);
  EXPECT_EQ(p.unknowns[0].values, (std::vector<std::string>{"computed_torque", "pd_gravity"}));
  EXPECT_EQ(p.unknowns[0].nominal_text, "computed_torque");
  std::vector<UnknownCase> cases = BandCases(p.unknowns[0]);
  ASSERT_EQ(cases.size(), 1u);
  EXPECT_EQ(cases[0].name, "delay.pd_gravity");
  EXPECT_EQ(cases[0].value, "pd_gravity");
  // Numbers as written, in the order listed, the nominal anywhere among them.
  ASSERT_EQ(Load(with("    values: [0.03, 0.005, 0]\n    nominal: 0.005\n")), "");
  p = LoadProtocol(file());
  cases = BandCases(p.unknowns[0]);
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[0].name, "delay.0.03");
  EXPECT_EQ(cases[1].name, "delay.0");
  EXPECT_EQ(cases[1].value, "0");
  // A numeric unknown's cases are its two ends, as before.
  ASSERT_EQ(Load(kValid), "");
  cases = BandCases(LoadProtocol(file()).unknowns[0]);
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[0].name, "delay.low");
  EXPECT_EQ(cases[0].value, "0");
  EXPECT_EQ(cases[1].name, "delay.high");
  EXPECT_EQ(cases[1].value, "0.03");

  const std::string at = file().string() + ":";
  EXPECT_EQ(Load(with("    nominal: bullet\n    values: [computed_torque, pd_gravity]\n", "controller.type")),
            at + "18: key 'unknowns[0].nominal': value 'bullet' is not one of the values; allowed: the scenario's "
                 "value, one of computed_torque, pd_gravity");
  EXPECT_EQ(Load(with("    values: [computed_torque, pd_gravity]\n", "controller.type")),
            at + "16: key 'unknowns[0].nominal' is missing; allowed: the scenario's value, one of the values");
  EXPECT_EQ(Load(with("    nominal: 0.005\n    values: [0.005, 0.03]\n    low: 0\n")),
            at + "20: key 'unknowns[0].low': value '0' is given with 'values'; allowed: either low and high (a "
                 "numeric range) or values (a list), not both");
  EXPECT_EQ(Load(with("    nominal: 0.005\n    values: [0.005, 0.03, 0.005]\n")),
            at + "19: key 'unknowns[0].values[2]': value '0.005' is also values[0]; allowed: each value once");
  EXPECT_EQ(Load(with("    nominal: 0.005\n    values: [0.005]\n")),
            at + "19: key 'unknowns[0].values': value '[0.005]' has no value besides the nominal; allowed: a list of "
                 "at least two values (letters, digits, '_', '-', '.'), the nominal among them");
  EXPECT_EQ(Load(with("    nominal: 0.005\n    values: [0.005, \"a b\"]\n")),
            at + "19: key 'unknowns[0].values': value 'a b' is not a name; allowed: a list of at least two values "
                 "(letters, digits, '_', '-', '.'), the nominal among them");
}

TEST_F(ProtocolFile, ABehaviourClaimLoadsWithItsBoundsAndMayLeaveAxesFree) {
  std::string text = kValid;
  const std::string trend =
      "    role: trend\n    stage: wood\n    where: {trajectory.contact_velocity: 0.1}\n"
      "    trend: {axis: strategy.shaper.k, low_end: [5], plateau: [50], direction: 1}\n"
      "    readings:\n      - metric: peak_force_measured\n        primary: true\n        argument: \"the norm\"\n";
  const std::string behaviour =
      "    role: behaviour\n    stage: wood\n    where: {strategy.shaper.k: 50}\n"
      "    readings:\n      - metric: latch_stalled\n        primary: true\n        at_most: 0\n"
      "        argument: \"the latch\"\n      - metric: latch_time\n        at_least: 0\n        at_most: 0.04\n";
  ASSERT_NE(text.find(trend), std::string::npos);
  text.replace(text.find(trend), trend.size(), behaviour);
  ASSERT_EQ(Load(text), "");
  const Protocol p = LoadProtocol(file());
  const ProtocolClaim& c = p.claims.at(0);
  EXPECT_EQ(c.role, ClaimRole::kBehaviour);
  EXPECT_FALSE(c.paper.has_value());
  EXPECT_FALSE(c.trend.has_value());
  ASSERT_EQ(c.readings.size(), 2u);
  EXPECT_EQ(c.readings[0].at_most, 0.0);
  EXPECT_FALSE(c.readings[0].at_least.has_value());
  EXPECT_EQ(c.readings[1].at_least, 0.0);
  EXPECT_EQ(c.readings[1].at_most, 0.04);
  EXPECT_TRUE(BoundOf(c.readings[1]).Holds(0.04));
  EXPECT_FALSE(BoundOf(c.readings[1]).Holds(0.0401));
  EXPECT_FALSE(BoundOf(c.readings[1]).Holds(std::nan("")));
  // Bounds the wrong way round.
  std::string swapped = text;
  swapped.replace(swapped.find("at_least: 0\n"), 12, "at_least: 1\n");
  const std::string message = Load(swapped);
  EXPECT_NE(message.find("key 'claims[0].readings[1].at_least': value '1' is above at_most 0.04"), std::string::npos)
      << message;
}

// The protocol is read by ProtocolFile::Serialize (io's archive): a wrong type anywhere (a band's
// values, an unknown's ends, its flags and lists) is refused where it is read, before the checks
// across fields, as one line naming the file, the line, the key path, the value and what is allowed.
TEST_F(ProtocolFile, TheArchiveRefusesAWrongTypeInABandAnUnknownOrAClaim) {
  const std::string at = file().string() + ":";
  auto with = [&](const std::string& find, const std::string& replace) {
    std::string text = kValid;
    const std::size_t i = text.find(find);
    EXPECT_NE(i, std::string::npos) << find;
    if (i != std::string::npos) text.replace(i, find.size(), replace);
    return Load(text);
  };
  EXPECT_EQ(with("    low: 0.0\n", "    low: none\n"),
            at + "19: key 'unknowns[0].low': value 'none' is not a finite number; allowed: a finite number");
  EXPECT_EQ(with("    source: \"an estimate\"\n", "    source: \"an estimate\"\n    in_default: maybe\n"),
            at + "23: key 'unknowns[0].in_default': value 'maybe' is not a boolean; allowed: true or false");
  EXPECT_EQ(with("    stages: [wood]\n", "    stages: wood\n"),
            at + "21: key 'unknowns[0].stages': value 'wood' is not a non-empty list of names; allowed: a non-empty "
                 "list of the protocol's stage names");
  EXPECT_EQ(with("    stages: [wood]\n", "    stages: [wood]\n    with: [hand.fingers]\n"),
            at + "22: key 'unknowns[0].with': value '[hand.fingers]' is not a mapping; allowed: key paths with values, "
                 "e.g. {hand.fingers: compliant}");
  EXPECT_EQ(with("    nominal: 0.005\n    low: 0.0\n    high: 0.03\n", "    nominal: bullet\n    values: bullet\n"),
            at + "19: key 'unknowns[0].values': value 'bullet' is not a list of names; allowed: a list of at least two "
                 "values (letters, digits, '_', '-', '.'), the nominal among them");
  EXPECT_EQ(with("strategy.shaper.k: [5]", "strategy.shaper.k: 5"),
            at + "7: key 'stages[0].band.strategy.shaper.k': value '5' is not a list of numbers; allowed: [a, b, ...], "
                 "each a finite number");
  EXPECT_EQ(with("strategy.shaper.k: [5]", "strategy.shaper.k: [5, x]"),
            at + "7: key 'stages[0].band.strategy.shaper.k[1]': value 'x' is not a finite number; allowed: a finite number");
  EXPECT_EQ(with("    band:\n      strategy.shaper.k: [5]\n", "    band: [5]\n"),
            at + "6: key 'stages[0].band': value '[5]' is not a mapping; allowed: axis key paths with the values the "
                 "default band runs, or {} (every point)");
  EXPECT_EQ(with("    replicates: 2\n", "    replicates: 0\n"),
            at + "4: key 'stages[0].replicates': value '0' is out of range; allowed: a whole number in [1, 1000]");
  EXPECT_EQ(with("    where: {trajectory.contact_velocity: 0.1}\n    paper", "    where: {trajectory.contact_velocity: fast}\n    paper"),
            at + "42: key 'claims[1].where.trajectory.contact_velocity': value 'fast' is not a finite number; allowed: a "
                 "finite number");
  EXPECT_EQ(with("    tolerance: 0.15\n", "    tolerance: -0.15\n"),
            at + "44: key 'claims[1].tolerance': value '-0.15' is out of range; allowed: a finite number > 0");
  EXPECT_EQ(with("direction: 1}", "direction: up}"),
            at + "31: key 'claims[0].trend.direction': value 'up' is not a whole number; allowed: a whole number in [-1, 1]");
  EXPECT_EQ(with("        primary: true\n        argument: \"the norm\"\n", "        primary: yes please\n"),
            at + "34: key 'claims[0].readings[0].primary': value 'yes please' is not a boolean; allowed: true or false");
  EXPECT_EQ(with("  targets: [h.force]\n", "  targets: h.force\n"),
            at + "13: key 'calibration.targets': value 'h.force' is not a non-empty list of names; allowed: the ids of "
                 "the claims with role calibration");
  EXPECT_EQ(with("  targets: [h.force]\n", ""),
            at + "12: key 'calibration.targets' is missing; allowed: the ids of the claims with role calibration");
  EXPECT_EQ(with("claims:\n", "claims: {}\nclaimz:\n"),
            at + "23: key 'claims': value '{}' is not a non-empty list; allowed: a list of {id, figure, claim, quantity, "
                 "role, stage, ...}");
}

TEST_F(ProtocolFile, AnUnknownKeyAnywhereIsRefusedNamingIt) {
  for (const auto& [find, replace, key] :
       {std::tuple{"claims:\n", "claim_list: []\nclaims:\n", "claim_list"},
        {"    source:", "    sorce: x\n    source:", "unknowns[0].sorce"},
        {"    figure: \"Fig. 6\"\n", "    figure: \"Fig. 6\"\n    figures: 2\n", "claims[1].figures"},
        {"  applies_to:", "  apply: [human]\n  applies_to:", "calibration.apply"},
        {"        argument: \"the norm\"\n", "        argument: \"the norm\"\n        weight: 2\n",
         "claims[0].readings[0].weight"},
        {"direction: 1}", "direction: 1, slope: 2}", "claims[0].trend.slope"}}) {
    std::string text = kValid;
    text.replace(text.find(find), std::string(find).size(), replace);
    const std::string message = Load(text);
    EXPECT_NE(message.find(key), std::string::npos) << key << ": " << message;
    EXPECT_NE(message.find("is not a known key"), std::string::npos) << key << ": " << message;
  }
}

}  // namespace
}  // namespace refshape::experiments
