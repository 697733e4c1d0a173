// Every ReferenceStrategy's Step and Reset allocate nothing: the global operator new is replaced by
// a counting one (its own program, as tests/shaper/no_allocation_test.cc).
#include <gtest/gtest.h>

#include "common/counting_new.h"

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>
#include <vector>

#include "refshape/shaper/admittance_strategy.h"
#include "refshape/shaper/impedance_strategy.h"
#include "refshape/shaper/none_strategy.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/retract_strategy.h"
#include "refshape/shaper/shaper_strategy.h"
#include "refshape/shaper/stop_strategy.h"



namespace refshape::shaper {
namespace {

TEST(ReferenceStrategyRealTime, StepAndResetDoNotAllocate) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> f(-3.0, 3.0);
  std::vector<Vec3> forces(20000);
  for (auto& v : forces) v = Vec3(f(rng), f(rng), f(rng));
  std::vector<std::unique_ptr<ReferenceStrategy>> strategies;
  // Every reference-level kind, through its descriptor.
  strategies.push_back(MakeReferenceStrategy<ShaperKind>(0.5, {}));
  strategies.push_back(MakeReferenceStrategy<NoneKind>(0.5, {}));
  strategies.push_back(MakeReferenceStrategy<StopKind>(0.5, {}));
  strategies.push_back(MakeReferenceStrategy<AdmittanceKind>(0.5, {}));
  strategies.push_back(MakeReferenceStrategy<ImpedanceKind>(0.5, {}));
  strategies.push_back(MakeReferenceStrategy<RetractKind>(0.5, {}));
  // The counter works (so that the test cannot pass vacuously).
  const long before_sanity = refshape::testing::NewCalls();
  void* probe = ::operator new(16);
  ::operator delete(probe);
  ASSERT_EQ(refshape::testing::NewCalls() - before_sanity, 1);

  for (auto& s : strategies) {
    const long before = refshape::testing::NewCalls();
    Vec3 acc = Vec3::Zero();
    for (std::size_t i = 0; i < forces.size(); ++i) {
      if (i == 10000) s->Reset();
      const bool in_contact = (i > 50 && i < 5000) || i > 12000;
      acc += s->Step(static_cast<double>(i) * 1e-3,
                     Vec3(0.1, 0.2 - 1e-5 * static_cast<double>(i), 0.3),
                     in_contact ? forces[i] : Vec3::Zero());
    }
    EXPECT_EQ(refshape::testing::NewCalls() - before, 0) << s->name();
    EXPECT_TRUE(acc.allFinite()) << s->name();
    EXPECT_TRUE(s->detected()) << s->name();  // the contact paths were exercised
    EXPECT_EQ(s->t_detect(), 12001 * 1e-3) << s->name();
  }
}

}  // namespace
}  // namespace refshape::shaper
