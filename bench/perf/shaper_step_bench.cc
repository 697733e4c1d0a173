// Cost of one 3-axis ReferenceShaper::Step, unlatched (free motion) and latched (in contact).
#include <benchmark/benchmark.h>

#include "refshape/shaper/reference_shaper.h"

namespace {

using refshape::shaper::ReferenceShaper;
using refshape::shaper::ShaperParams;
using refshape::shaper::Vec3;

void BM_ShaperStepUnlatched(benchmark::State& state) {
  ReferenceShaper shaper(ShaperParams{});
  const Vec3 force(0.1, -0.2, 0.05);  // below fth = 0.5 N: never latches
  Vec3 sn(-0.852, 0.094, 0.501);
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    sn.y() -= 1e-7;
    benchmark::DoNotOptimize(shaper.Step(t, sn, force));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ShaperStepUnlatched);

void BM_ShaperStepLatched(benchmark::State& state) {
  ReferenceShaper shaper(ShaperParams{});
  Vec3 force(0.3, 2.0, -0.7);
  Vec3 sn(-0.852, 0.094, 0.501);
  shaper.Step(0.0, sn, force);  // latch
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    sn.y() -= 1e-7;
    force.y() = 2.0 + 1e-9 * t;  // keep it in the gate, varying
    benchmark::DoNotOptimize(shaper.Step(t, sn, force));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ShaperStepLatched);

}  // namespace

BENCHMARK_MAIN();
