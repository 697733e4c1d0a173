// The strategy registry (sim/strategy_registry.h): a strategy written here, in the test, and
// registered at run time becomes one more `strategy.type` with its own block `strategy.<name>.*`,
// read, range-checked and written back like the built-in ones, and runs through the tick loop of
// the simulated robot. Nothing else is touched to add it: its class, its descriptor and one
// Register call. (Its own program: the registration changes the process's list of names.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "refshape/io/input_error.h"
#include "refshape/io/range.h"
#include "refshape/shaper/contact_detector.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/strategy_registry.h"
#include "refshape/sim/tick_strategy.h"

namespace refshape::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kWood = fs::path(REFSHAPE_SOURCE_DIR) / "scenarios" / "wood_contact.yaml";

// The test's strategy, `hold_raised`: like `stop` (sd = sn(tc) from detection on), raised by `lift`
// along world z. With lift = 0 it must reproduce `stop` on the robot bit for bit.
struct HoldRaisedParams {
  double lift = 0.0;  // [m]

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("lift", &lift, io::Range::Closed(0.0, 0.05, "m"));
  }
};

int g_steps = 0;  // Step calls of every hold_raised made so far

class HoldRaisedStrategy final : public TickStrategy {
 public:
  HoldRaisedStrategy(double fth, const HoldRaisedParams& p) : detector_(fth), lift_(p.lift) {}
  void Step(const StrategyInput& in, StrategyCommand* out) noexcept override {
    ++g_steps;
    detector_.Update(in.t, in.f_meas);
    *out = StrategyCommand{};
    out->detected = detector_.detected();
    if (!out->detected) {
      out->sd = in.sn;
      return;
    }
    if (!held_) {
      hold_ = in.sn + Eigen::Vector3d(0.0, 0.0, lift_);
      held_ = true;
    }
    out->sd = hold_;
  }

 private:
  shaper::ContactDetector detector_;
  double lift_;
  bool held_ = false;
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();
};

struct HoldRaisedKind {
  static constexpr std::string_view kName = "hold_raised";
  using Params = HoldRaisedParams;
  static std::unique_ptr<TickStrategy> Make(const StrategySetup& setup, const Params& params) {
    return std::make_unique<HoldRaisedStrategy>(setup.fth, params);
  }
};

// The one registration.
const StrategyKindId kHoldRaised = StrategyRegistry::Global().Register(TickLevelKind<HoldRaisedKind>());

std::string LoadError(const std::vector<Override>& overrides) {
  try {
    LoadScenario(kWood, overrides);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(StrategyRegistry, ARunTimeKindIsOneMoreNameWithItsOwnBlock) {
  const StrategyRegistry& registry = StrategyRegistry::Global();
  EXPECT_EQ(registry.Find("hold_raised"), &registry.kind(kHoldRaised));
  EXPECT_EQ(io::ChoiceList(registry.names()),
            "one of shaper, none, stop, float, reflex, admittance, impedance, retract, hold_raised");
  // The reader names it among the allowed ones, from the registry.
  EXPECT_NE(LoadError({ParseOverride("strategy.type=hold")})
                .find("key 'strategy.type': value 'hold' is not a known choice; allowed: one of shaper, none, stop, "
                      "float, reflex, admittance, impedance, retract, hold_raised"),
            std::string::npos);
  // Its block: read, range-checked with the declared range, written back after the others.
  const Scenario s = LoadScenario(kWood, {ParseOverride("strategy.type=hold_raised"),
                                          ParseOverride("strategy.hold_raised.lift=0.01")});
  EXPECT_EQ(s.strategy.name(), "hold_raised");
  EXPECT_EQ(s.strategy.Params<HoldRaisedParams>("hold_raised").lift, 0.01);
  EXPECT_EQ(LoadError({ParseOverride("strategy.hold_raised.lift=0.2")}),
            "--set strategy.hold_raised.lift: key 'strategy.hold_raised.lift': value '0.2' is out of range; "
            "allowed: a finite number in [0, 0.05] (m)");
  EXPECT_EQ(LoadError({ParseOverride("strategy.hold_raised.height=1")}).find("strategy.hold_raised.height") !=
                std::string::npos,
            true);
  const std::string text = ResolvedScenarioYaml(s);
  const std::size_t reflex = text.find("\n  reflex:\n"), mine = text.find("\n  hold_raised:\n    lift: 0.01\n");
  ASSERT_NE(reflex, std::string::npos) << text;
  ASSERT_NE(mine, std::string::npos) << text;
  EXPECT_LT(reflex, mine);
  // The resolved text reads back to the same scenario.
  const fs::path again = fs::temp_directory_path() / ("refshape_registry_test_" + std::to_string(::getpid()) + ".yaml");
  {
    std::FILE* f = std::fopen(again.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  const Scenario back = LoadScenario(again);
  fs::remove(again);
  EXPECT_EQ(ResolvedScenarioYaml(back), text);
}

TEST(StrategyRegistry, ARunTimeKindRunsThroughTheTickLoop) {
  auto run = [](const std::vector<Override>& o) {
    std::vector<Override> all = {ParseOverride("duration=2.3")};
    all.insert(all.end(), o.begin(), o.end());
    SimulationResult r = Simulation(LoadScenario(kWood, all)).Run();
    EXPECT_TRUE(r.ok()) << r.status;
    return r;
  };
  const SimulationResult stop = run({ParseOverride("strategy.type=stop")});
  g_steps = 0;
  const SimulationResult mine = run({ParseOverride("strategy.type=hold_raised")});
  ASSERT_EQ(mine.record.ticks.size(), stop.record.ticks.size());
  EXPECT_EQ(static_cast<std::size_t>(g_steps), mine.record.ticks.size());  // one Step per tick
  EXPECT_FALSE(std::isnan(mine.metrics.t_detect));
  EXPECT_EQ(mine.metrics.t_detect, stop.metrics.t_detect);
  // lift = 0 is `stop`: the same robot, bit for bit.
  for (std::size_t i = 0; i < mine.record.ticks.size(); ++i) {
    ASSERT_EQ(mine.record.ticks[i].sd, stop.record.ticks[i].sd) << i;
    ASSERT_EQ(mine.record.ticks[i].s, stop.record.ticks[i].s) << i;
  }
  EXPECT_EQ(mine.record.tau, stop.record.tau);
  // Its parameter acts: the held reference is raised by lift from detection on.
  const SimulationResult raised =
      run({ParseOverride("strategy.type=hold_raised"), ParseOverride("strategy.hold_raised.lift=0.01")});
  std::size_t detect = 0;
  while (detect < raised.record.ticks.size() && !raised.record.ticks[detect].detected) ++detect;
  ASSERT_LT(detect, raised.record.ticks.size());
  const Eigen::Vector3d expected = stop.record.ticks[detect].sd + Eigen::Vector3d(0.0, 0.0, 0.01);
  EXPECT_EQ(raised.record.ticks[detect].sd, expected);
  EXPECT_EQ(raised.record.ticks.back().sd, expected);
}

TEST(StrategyRegistry, RefusesABadOrRepeatedName) {
  StrategyRegistry& registry = StrategyRegistry::Global();
  EXPECT_THROW(registry.Register(TickLevelKind<HoldRaisedKind>()), std::invalid_argument);  // already there
  StrategyKind k = TickLevelKind<HoldRaisedKind>();
  k.name = "Hold Raised";
  EXPECT_THROW(registry.Register(k), std::invalid_argument);
  k.name = "no_factory";
  k.make = nullptr;
  EXPECT_THROW(registry.Register(k), std::invalid_argument);
  EXPECT_EQ(registry.Find("no_factory"), nullptr);
}

}  // namespace
}  // namespace refshape::sim
