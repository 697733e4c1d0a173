// A golden case worked out by hand from eqs. (2)-(5), (11) and the discrete-time rules.
// fth = 0.5 N, k = (10, 20, 40) N*s/m, ko = (5, 10, 20) 1/(N*s), delta = 0.5, quintic.
#include <gtest/gtest.h>

#include "refshape/shaper/reference_shaper.h"

namespace refshape::shaper {
namespace {

TEST(ReferenceShaperGolden, HandComputedSamples) {
  ShaperParams p;
  p.fth = 0.5;
  p.k = Vec3(10, 20, 40);
  p.ko = Vec3(5, 10, 20);
  p.delta = 0.5;
  ReferenceShaper s(p);
  constexpr double kTol = 1e-12;

  // t = 0: |F_x| = 0.4 < fth: not latched, sd = sn.
  Vec3 sd = s.Step(0.00, Vec3(1.0, 2.0, 3.0), Vec3(0.4, 0, 0));
  EXPECT_FALSE(s.state().latched);
  EXPECT_EQ(sd, Vec3(1.0, 2.0, 3.0));

  // t = 0.01: Df = (1, -0.5, 0): latch, x = sn, z = 0, nothing integrated.
  sd = s.Step(0.01, Vec3(1.1, 2.0, 3.0), Vec3(1.0, -0.5, 0.2));
  EXPECT_TRUE(s.state().latched);
  EXPECT_EQ(s.state().t_contact, 0.01);
  EXPECT_EQ(sd, Vec3(1.1, 2.0, 3.0));

  // t = 0.03 (dt = 0.02), Df = (2, -1, 0.6):
  //   x = (1.1 + 0.02*2/10, 2 - 0.02*1/20, 3 + 0.02*0.6/40) = (1.104, 1.999, 3.0003)
  //   z = (0.02*5*2, 0.02*10*1, 0.02*20*0.6) = (0.2, 0.2, 0.24); u = z/0.5 = (0.4, 0.4, 0.48)
  //   S(0.4) = 0.31744, S(0.48) = 0.4625399808
  //   sd = sn + If (x - sn) with sn = (1.2, 2, 3)
  sd = s.Step(0.03, Vec3(1.2, 2.0, 3.0), Vec3(2.0, -1.0, 0.6));
  EXPECT_NEAR(s.state().x[0], 1.104, kTol);
  EXPECT_NEAR(s.state().x[1], 1.999, kTol);
  EXPECT_NEAR(s.state().x[2], 3.0003, kTol);
  EXPECT_NEAR(s.state().z[0], 0.2, kTol);
  EXPECT_NEAR(s.state().z[2], 0.24, kTol);
  EXPECT_NEAR(s.state().if_value[0], 0.31744, kTol);
  EXPECT_NEAR(s.state().if_value[2], 0.4625399808, kTol);
  EXPECT_NEAR(sd[0], 1.16952576, kTol);
  EXPECT_NEAR(sd[1], 1.99968256, kTol);
  EXPECT_NEAR(sd[2], 3.00013876199424, kTol);

  // t = 0.04: no force: x and z hold; sd follows sn with the same If: 1.3 - 0.31744*0.196.
  sd = s.Step(0.04, Vec3(1.3, 2.0, 3.0), Vec3::Zero());
  EXPECT_NEAR(sd[0], 1.23778176, kTol);
  EXPECT_NEAR(s.state().z[0], 0.2, kTol);

  // t = 0.05: F_x = 5: x_x = 1.104 + 0.01*5/10 = 1.109, z_x = 0.2 + 0.01*5*5 = 0.45, u = 0.9,
  //   S(0.9) = 0.99144, sd_x = 1.3 + 0.99144 (1.109 - 1.3) = 1.11063496.
  sd = s.Step(0.05, Vec3(1.3, 2.0, 3.0), Vec3(5.0, 0, 0));
  EXPECT_NEAR(sd[0], 1.11063496, kTol);

  // t = 0.06: z_x = 0.7 > delta: If = 1, sd_x = x_x = 1.114; the nominal no longer matters.
  sd = s.Step(0.06, Vec3(9.0, 2.0, 3.0), Vec3(5.0, 0, 0));
  EXPECT_EQ(s.state().if_value[0], 1.0);
  EXPECT_NEAR(sd[0], 1.114, kTol);
}

}  // namespace
}  // namespace refshape::shaper
