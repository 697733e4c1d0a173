// ReferenceShaper::Step allocates nothing: the global operator new is replaced by a counting one.
#include <gtest/gtest.h>

#include "common/counting_new.h"

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "refshape/shaper/reference_shaper.h"



namespace refshape::shaper {
namespace {

TEST(ReferenceShaperRealTime, StepDoesNotAllocate) {
  ShaperParams p;
  ReferenceShaper shaper(p);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> f(-3.0, 3.0);
  // Draw the inputs before counting.
  std::vector<Vec3> forces(20000);
  for (auto& v : forces) v = Vec3(f(rng), f(rng), f(rng));
  // The counter works (a sanity check, so the test cannot pass vacuously).
  const long before_sanity = refshape::testing::NewCalls();
  void* probe = ::operator new(16);  // a direct call cannot be elided
  ::operator delete(probe);
  ASSERT_EQ(refshape::testing::NewCalls() - before_sanity, 1);

  const long before = refshape::testing::NewCalls();
  Vec3 acc = Vec3::Zero();
  for (std::size_t i = 0; i < forces.size(); ++i) {
    if (i == 10000) shaper.Reset();
    acc += shaper.Step(static_cast<double>(i) * 1e-3, Vec3(0.1, 0.2, 0.3), i > 50 ? forces[i] : Vec3::Zero());
  }
  EXPECT_EQ(refshape::testing::NewCalls() - before, 0);
  EXPECT_TRUE(acc.allFinite());
}

}  // namespace
}  // namespace refshape::shaper
