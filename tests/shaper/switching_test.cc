// The switching functions meet the paper's requirements (6)-(10), checked numerically.
#include "refshape/shaper/switching.h"

#include <gtest/gtest.h>

namespace refshape::shaper {
namespace {

class SwitchingTest : public ::testing::TestWithParam<Switching> {};

TEST_P(SwitchingTest, EndpointsAndSaturation) {
  const Switching s = GetParam();
  EXPECT_EQ(SwitchValue(s, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(SwitchValue(s, 1.0), 1.0);
  EXPECT_EQ(SwitchValue(s, 1.5), 1.0);
  EXPECT_EQ(SwitchValue(s, 1e9), 1.0);
  EXPECT_EQ(SwitchValue(s, -0.5), 0.0);
  EXPECT_NEAR(SwitchValue(s, 0.5), 0.5, 1e-15);  // both are point-symmetric about (1/2, 1/2)
}

TEST_P(SwitchingTest, ZeroSlopeAtBothEnds) {
  const Switching s = GetParam();
  EXPECT_EQ(SwitchSlope(s, 0.0), 0.0);
  EXPECT_EQ(SwitchSlope(s, 1.0), 0.0);
  // Finite differences agree: the one-sided slopes vanish like h (cubic) or h^2 (quintic).
  const double h = 1e-6;
  EXPECT_LT(SwitchValue(s, h) / h, 1e-5);
  EXPECT_LT((1.0 - SwitchValue(s, 1.0 - h)) / h, 1e-5);
}

TEST_P(SwitchingTest, SlopeMatchesFiniteDifferenceAndIsPositiveInside) {
  const Switching s = GetParam();
  const double h = 1e-6;
  for (int i = 1; i < 1000; ++i) {
    const double u = i / 1000.0;
    const double fd = (SwitchValue(s, u + h) - SwitchValue(s, u - h)) / (2 * h);
    EXPECT_NEAR(SwitchSlope(s, u), fd, 1e-7) << "u = " << u;
    EXPECT_GT(SwitchSlope(s, u), 0.0) << "u = " << u;
    EXPECT_GT(SwitchValue(s, u), SwitchValue(s, u - 1e-3)) << "monotone at u = " << u;
  }
}

TEST_P(SwitchingTest, ConvexThenConcave) {
  const Switching s = GetParam();
  const double h = 1e-4;
  for (int i = 1; i < 1000; ++i) {
    const double u = i / 1000.0;
    if (i == 500) {
      EXPECT_NEAR(SwitchCurvature(s, u), 0.0, 1e-12);
      continue;
    }
    const double fd2 = (SwitchValue(s, u + h) - 2 * SwitchValue(s, u) + SwitchValue(s, u - h)) / (h * h);
    EXPECT_NEAR(SwitchCurvature(s, u), fd2, 1e-4) << "u = " << u;
    if (u < 0.5) {
      EXPECT_GT(SwitchCurvature(s, u), 0.0) << "u = " << u;
    } else {
      EXPECT_LT(SwitchCurvature(s, u), 0.0) << "u = " << u;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Both, SwitchingTest, ::testing::Values(Switching::kQuintic, Switching::kCubic),
                         [](const auto& p) { return std::string(SwitchingName(p.param)); });

TEST(Switching, QuinticIsThePapersEquation11) {
  for (double u : {0.1, 0.25, 0.7, 0.93}) {
    EXPECT_NEAR(SwitchValue(Switching::kQuintic, u),
                10 * u * u * u - 15 * u * u * u * u + 6 * u * u * u * u * u, 1e-14);
    EXPECT_NEAR(SwitchValue(Switching::kCubic, u), 3 * u * u - 2 * u * u * u, 1e-14);
  }
}

TEST(Switching, NamesRoundTrip) {
  EXPECT_EQ(ParseSwitching("quintic"), Switching::kQuintic);
  EXPECT_EQ(ParseSwitching("cubic"), Switching::kCubic);
  EXPECT_FALSE(ParseSwitching("Quintic").has_value());
  EXPECT_FALSE(ParseSwitching("").has_value());
  EXPECT_EQ(SwitchingName(Switching::kCubic), "cubic");
}

}  // namespace
}  // namespace refshape::shaper
