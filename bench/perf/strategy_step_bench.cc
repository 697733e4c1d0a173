// Cost of one ReferenceStrategy::Step through the interface (a virtual call, as in the tick loop),
// for each strategy, before detection (free motion) and after it (in contact, varying force).
#include <benchmark/benchmark.h>

#include <memory>

#include "refshape/shaper/reference_strategy.h"

namespace {

using refshape::shaper::MakeReferenceStrategy;
using refshape::shaper::ReferenceStrategy;
using refshape::shaper::StrategyParams;
using refshape::shaper::StrategyType;
using refshape::shaper::Vec3;

// retract_duration: T_r [s]; the default 0.2 s freezes after 200 steps, so the "moving" case uses a
// T_r longer than any run to time the quintic itself.
std::unique_ptr<ReferenceStrategy> Make(StrategyType type, double retract_duration) {
  StrategyParams p;
  p.type = type;
  p.retract.duration = retract_duration;
  return MakeReferenceStrategy(p);
}

void BM_StrategyStep(benchmark::State& state, StrategyType type, bool in_contact,
                     double retract_duration = 0.2) {
  std::unique_ptr<ReferenceStrategy> strategy = Make(type, retract_duration);
  Vec3 sn(-0.852, 0.094, 0.501);
  Vec3 force = in_contact ? Vec3(0.3, 2.0, -0.7) : Vec3(0.1, -0.2, 0.05);  // fth = 0.5 N
  strategy->Step(0.0, sn, force);  // detect now (in contact) or never
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    sn.y() -= 1e-7;
    if (in_contact) force.y() = 2.0 + 1e-9 * t;  // stays in the gate, varying
    benchmark::DoNotOptimize(strategy->Step(t, sn, force));
  }
  if (strategy->detected() != in_contact) state.SkipWithError("unexpected detection state");
  state.SetItemsProcessed(state.iterations());
}

#define REFSHAPE_STRATEGY_BENCH(kind)                                            \
  BENCHMARK_CAPTURE(BM_StrategyStep, kind##_free, StrategyType::k##kind, false); \
  BENCHMARK_CAPTURE(BM_StrategyStep, kind##_contact, StrategyType::k##kind, true)

REFSHAPE_STRATEGY_BENCH(Shaper);
REFSHAPE_STRATEGY_BENCH(None);
REFSHAPE_STRATEGY_BENCH(Stop);
REFSHAPE_STRATEGY_BENCH(Admittance);
REFSHAPE_STRATEGY_BENCH(Impedance);
REFSHAPE_STRATEGY_BENCH(Retract);
BENCHMARK_CAPTURE(BM_StrategyStep, Retract_moving, StrategyType::kRetract, true, 1e9);

}  // namespace
