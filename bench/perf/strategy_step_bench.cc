// Cost of one ReferenceStrategy::Step through the interface (a virtual call, as in the tick loop),
// for each strategy, before detection (free motion) and after it (in contact, varying force).
#include <benchmark/benchmark.h>

#include <memory>
#include <type_traits>

#include "refshape/shaper/admittance_strategy.h"
#include "refshape/shaper/impedance_strategy.h"
#include "refshape/shaper/none_strategy.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/retract_strategy.h"
#include "refshape/shaper/shaper_strategy.h"
#include "refshape/shaper/stop_strategy.h"

namespace {

using refshape::shaper::MakeReferenceStrategy;
using refshape::shaper::ReferenceStrategy;
using refshape::shaper::Vec3;
namespace shaper = refshape::shaper;

// The strategy of descriptor Kind with its defaults; retract_duration: T_r [s] (retract only); the
// default 0.2 s freezes after 200 steps, so the "moving" case uses a T_r longer than any run to time
// the quintic itself.
template <class Kind>
std::unique_ptr<ReferenceStrategy> Make(double retract_duration) {
  typename Kind::Params p{};
  if constexpr (std::is_same_v<Kind, shaper::RetractKind>) p.duration = retract_duration;
  return MakeReferenceStrategy<Kind>(0.5, p);
}

using Maker = std::unique_ptr<ReferenceStrategy> (*)(double retract_duration);

void BM_StrategyStep(benchmark::State& state, Maker make, bool in_contact, double retract_duration = 0.2) {
  std::unique_ptr<ReferenceStrategy> strategy = make(retract_duration);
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

#define REFSHAPE_STRATEGY_BENCH(kind)                                                          \
  BENCHMARK_CAPTURE(BM_StrategyStep, kind##_free, &Make<shaper::kind##Kind>, false); \
  BENCHMARK_CAPTURE(BM_StrategyStep, kind##_contact, &Make<shaper::kind##Kind>, true)

REFSHAPE_STRATEGY_BENCH(Shaper);
REFSHAPE_STRATEGY_BENCH(None);
REFSHAPE_STRATEGY_BENCH(Stop);
REFSHAPE_STRATEGY_BENCH(Admittance);
REFSHAPE_STRATEGY_BENCH(Impedance);
REFSHAPE_STRATEGY_BENCH(Retract);
BENCHMARK_CAPTURE(BM_StrategyStep, Retract_moving, &Make<shaper::RetractKind>, true, 1e9);

}  // namespace
