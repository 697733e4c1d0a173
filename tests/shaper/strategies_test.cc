// The reference-level reaction strategies (docs/law.md "Reaction strategies"): each one's defining
// property with numbers, the shared detection, Reset, the factory and the parameter messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "refshape/shaper/admittance_strategy.h"
#include "refshape/shaper/contact_detector.h"
#include "refshape/shaper/impedance_strategy.h"
#include "refshape/shaper/none_strategy.h"
#include "refshape/shaper/reference_shaper.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/retract_strategy.h"
#include "refshape/shaper/shaper_strategy.h"
#include "refshape/shaper/stop_strategy.h"
#include "refshape/shaper/strategy_params.h"

namespace refshape::shaper {
namespace {

constexpr double kTick = 1e-3;
constexpr double kFth = 0.5;

// The six reference-level kinds, each built through its descriptor (the simulator's table,
// sim/src/strategy_registry.cc, registers the same six). A selection for this file's tables.
enum class StrategyType { kShaper, kNone, kStop, kAdmittance, kImpedance, kRetract };
const std::vector<StrategyType> kAllTypes = {StrategyType::kShaper,    StrategyType::kNone,
                                             StrategyType::kStop,      StrategyType::kAdmittance,
                                             StrategyType::kImpedance, StrategyType::kRetract};

// One kind with the parameters of every kind, as a scenario holds them.
struct StrategyParams {
  StrategyType type = StrategyType::kShaper;
  double fth = 0.5;
  ShaperParams shaper;
  AdmittanceParams admittance;
  ImpedanceParams impedance;
  RetractParams retract;
};

std::string_view KindName(StrategyType type) {
  switch (type) {
    case StrategyType::kShaper: return ShaperKind::kName;
    case StrategyType::kNone: return NoneKind::kName;
    case StrategyType::kStop: return StopKind::kName;
    case StrategyType::kAdmittance: return AdmittanceKind::kName;
    case StrategyType::kImpedance: return ImpedanceKind::kName;
    case StrategyType::kRetract: return RetractKind::kName;
  }
  return "unknown";
}

// The descriptor's factory of p.type (MakeReferenceStrategy<Kind>, reference_strategy.h).
std::unique_ptr<ReferenceStrategy> MakeByType(const StrategyParams& p) {
  switch (p.type) {
    case StrategyType::kShaper: return MakeReferenceStrategy<ShaperKind>(p.fth, p.shaper);
    case StrategyType::kNone: return MakeReferenceStrategy<NoneKind>(p.fth, {});
    case StrategyType::kStop: return MakeReferenceStrategy<StopKind>(p.fth, {});
    case StrategyType::kAdmittance: return MakeReferenceStrategy<AdmittanceKind>(p.fth, p.admittance);
    case StrategyType::kImpedance: return MakeReferenceStrategy<ImpedanceKind>(p.fth, p.impedance);
    case StrategyType::kRetract: return MakeReferenceStrategy<RetractKind>(p.fth, p.retract);
  }
  return nullptr;
}

// A nominal moving at constant velocity v_W from p0 (so that sn' is exact in finite differences).
Vec3 Ramp(double t, const Vec3& v = Vec3(0.0, -0.1, 0.0)) {
  return Vec3(-0.852, 0.094, 0.501) + t * v;
}

std::unique_ptr<ReferenceStrategy> Make(StrategyType type, double fth = kFth) {
  StrategyParams p;
  p.type = type;
  p.fth = fth;
  return MakeByType(p);
}

std::string FactoryMessage(const StrategyParams& p) {
  try {
    MakeByType(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

// ---------------------------------------------------------------------------------------------
// Parameters, names, factory

TEST(StrategyParams, DefaultsAreValidAndHaveTheStatedDynamics) {
  StrategyParams p;
  for (StrategyType type : kAllTypes) {
    p.type = type;
    EXPECT_EQ(FactoryMessage(p), "no error") << KindName(type);
  }
  const ImpedanceParams imp;
  for (int i = 0; i < 3; ++i) {
    const double wn = std::sqrt(imp.k[i] / imp.m[i]);
    const double zeta = imp.d[i] / (2.0 * std::sqrt(imp.k[i] * imp.m[i]));
    EXPECT_DOUBLE_EQ(wn, 4.0);    // rad/s, as documented
    EXPECT_DOUBLE_EQ(zeta, 1.0);  // critically damped
  }
  EXPECT_EQ(AdmittanceParams{}.k_a, ShaperParams{}.k);  // the shaper's k
  const RetractParams r;
  EXPECT_NEAR(1.875 * r.distance / r.duration, 0.1875, 1e-15);  // peak speed < 0.25 m/s
}

TEST(StrategyParams, RejectsOutOfRangeWithNameValueAndRange) {
  StrategyParams p;
  p.fth = -1.0;
  EXPECT_EQ(FactoryMessage(p), "fth = -1 is out of range: must be a finite number >= 0 (N)");
  p = {};
  p.type = StrategyType::kAdmittance;
  p.admittance.k_a[1] = -2.0;
  EXPECT_EQ(FactoryMessage(p),
            "admittance.k_a[1] = -2 is out of range: must be a finite number > 0 (N*s/m)");
  p = {};
  p.type = StrategyType::kImpedance;
  p.impedance.m[0] = 0.0;
  EXPECT_EQ(FactoryMessage(p),
            "impedance.m[0] = 0 is out of range: must be a finite number > 0 (kg)");
  p.impedance.m[0] = 1.0;
  p.impedance.d[2] = std::nan("");
  EXPECT_EQ(FactoryMessage(p),
            "impedance.d[2] = nan is out of range: must be a finite number > 0 (N*s/m)");
  p.impedance.d[2] = 1.0;
  p.impedance.k[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(FactoryMessage(p),
            "impedance.k[1] = inf is out of range: must be a finite number > 0 (N/m)");
  p = {};
  p.type = StrategyType::kRetract;
  p.retract.distance = -0.01;
  EXPECT_EQ(FactoryMessage(p),
            "retract.distance = -0.01 is out of range: must be a finite number > 0 (m)");
  p.retract.distance = 0.01;
  p.retract.duration = 0.0;
  EXPECT_EQ(FactoryMessage(p),
            "retract.duration = 0 is out of range: must be a finite number > 0 (s)");
  p = {};
  p.type = StrategyType::kShaper;
  p.shaper.ko[2] = -5.0;
  EXPECT_EQ(FactoryMessage(p),
            "shaper.ko[2] = -5 is out of range: must be a finite number > 0 (1/(N*s))");
  // Only the selected strategy's parameters are checked.
  p.type = StrategyType::kStop;
  EXPECT_EQ(FactoryMessage(p), "no error");
  // The constructors check too, without the prefix.
  EXPECT_THROW(ImpedanceStrategy(kFth, ImpedanceParams{.m = Vec3(1, 1, -1)}),
               std::invalid_argument);
  EXPECT_THROW(StopStrategy(-0.1), std::invalid_argument);
  EXPECT_THROW(ContactDetector(std::nan("")), std::invalid_argument);
}

// Each strategy's name() is its descriptor's kName (the scenario's strategy.type), six distinct
// names; float and reflex are the simulator's (tests/sim/config_test.cc "StrategyRegistry").
TEST(StrategyParams, NamesRoundTripAndTorqueLevelModesAreNotHere) {
  std::vector<std::string> names;
  for (StrategyType type : kAllTypes) {
    EXPECT_EQ(Make(type)->name(), KindName(type));
    names.emplace_back(KindName(type));
  }
  EXPECT_EQ(names, (std::vector<std::string>{"shaper", "none", "stop", "admittance", "impedance", "retract"}));
}

TEST(StrategyFactory, ShaperUsesTheCommonThresholdNotItsOwn) {
  StrategyParams p;
  p.type = StrategyType::kShaper;
  p.fth = 1.0;
  p.shaper.fth = 0.1;
  auto s = MakeByType(p);
  s->Step(0.0, Ramp(0.0), Vec3(0.0, 0.9, 0.0));
  EXPECT_FALSE(s->detected());  // 0.9 N < fth = 1 N although > shaper.fth
  s->Step(kTick, Ramp(kTick), Vec3(0.0, 1.0, 0.0));
  EXPECT_TRUE(s->detected());
  EXPECT_EQ(s->t_detect(), kTick);
}

// ---------------------------------------------------------------------------------------------
// Detection: one piece of code, the same tc for every strategy

TEST(ContactDetector, GateLatchAndEdge) {
  ContactDetector d(kFth);
  EXPECT_FALSE(d.Update(0.0, Vec3(0.49, -0.49, 0.0)));
  EXPECT_FALSE(d.detected());
  EXPECT_TRUE(std::isnan(d.t_detect()));
  EXPECT_EQ(d.gated_force(), Vec3::Zero());
  EXPECT_TRUE(d.Update(0.001, Vec3(0.2, -0.5, 0.0)));  // |F_y| = fth passes (>=)
  EXPECT_EQ(d.gated_force(), Vec3(0.0, -0.5, 0.0));    // a gate, not a dead zone
  EXPECT_FALSE(d.Update(0.002, Vec3(3.0, 0.0, 0.0)));  // already latched: no second edge
  EXPECT_EQ(d.gated_force(), Vec3(3.0, 0.0, 0.0));
  EXPECT_FALSE(d.Update(0.003, Vec3::Zero()));
  EXPECT_TRUE(d.detected());  // latched although the force is gone
  EXPECT_EQ(d.t_detect(), 0.001);
  d.Reset();
  EXPECT_FALSE(d.detected());
  EXPECT_TRUE(std::isnan(d.t_detect()));
  EXPECT_TRUE(d.Update(0.004, Vec3(0.0, 0.0, -0.6)));
  EXPECT_EQ(d.t_detect(), 0.004);
}

// Random sparse force logs: every strategy (the shaper with its own inline gate included) detects
// at the first sample where some |F_i| >= fth, computed here independently.
TEST(AllStrategies, DetectAtTheSameSampleForTheSameForceLog) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> small(-0.49, 0.49);
  std::uniform_real_distribution<double> big(-3.0, 3.0);
  std::uniform_int_distribution<int> onset(1, 1500);
  for (int trial = 0; trial < 20; ++trial) {
    const int i_contact = onset(rng);
    const int axis = trial % 3;
    std::vector<Vec3> forces(2000);
    for (int i = 0; i < 2000; ++i) {
      forces[i] = Vec3(small(rng), small(rng), small(rng));
      if (i >= i_contact) forces[i][axis] = std::copysign(kFth + std::abs(big(rng)), big(rng));
    }
    const double fth = trial == 0 ? 0.0 : kFth;  // fth = 0: the first nonzero force detects
    int expected = -1;
    for (int i = 0; i < 2000 && expected < 0; ++i)
      for (int a = 0; a < 3; ++a)
        if (std::abs(forces[i][a]) >= fth && forces[i][a] != 0.0) expected = i;
    ASSERT_GE(expected, 0);
    for (StrategyType type : kAllTypes) {
      auto s = Make(type, fth);
      for (int i = 0; i < 2000; ++i) {
        const Vec3 sn = Ramp(i * kTick);
        const Vec3 sd = s->Step(i * kTick, sn, forces[i]);
        if (i <= expected) {
          ASSERT_EQ(sd, sn) << s->name() << " sample " << i;  // incl. sd(tc) = sn(tc)
        }
        ASSERT_EQ(s->detected(), i >= expected) << s->name() << " sample " << i;
      }
      EXPECT_EQ(s->t_detect(), expected * kTick) << s->name() << " trial " << trial;
    }
  }
}

TEST(AllStrategies, ResetReArmsDetectionAndClearsTheReaction) {
  for (StrategyType type : kAllTypes) {
    auto s = Make(type);
    int i = 0;
    for (; i < 300; ++i) s->Step(i * kTick, Ramp(i * kTick), i >= 100 ? Vec3(0, 2.0, 0) : Vec3::Zero());
    ASSERT_TRUE(s->detected());
    ASSERT_EQ(s->t_detect(), 100 * kTick);
    s->Reset();
    EXPECT_FALSE(s->detected()) << s->name();
    EXPECT_TRUE(std::isnan(s->t_detect())) << s->name();
    for (; i < 500; ++i) {
      const Vec3 sn = Ramp(i * kTick);
      ASSERT_EQ(s->Step(i * kTick, sn, Vec3(0.1, 0.0, 0.0)), sn) << s->name() << " sample " << i;
    }
    EXPECT_FALSE(s->detected());
    s->Step(i * kTick, Ramp(i * kTick), Vec3(-1.0, 0.0, 0.0));
    EXPECT_TRUE(s->detected());
    EXPECT_EQ(s->t_detect(), 500 * kTick) << s->name();
  }
}

// ---------------------------------------------------------------------------------------------
// none

TEST(NoneStrategy, TracksTheNominalBitwiseAndStillReportsDetection) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-1.0, 1.0), f(-4.0, 4.0);
  NoneStrategy s(kFth);
  for (int i = 0; i < 3000; ++i) {
    const Vec3 sn(pos(rng), pos(rng), pos(rng));
    const Vec3 force = i < 700 ? Vec3::Zero() : Vec3(f(rng), f(rng), f(rng));
    ASSERT_EQ(s.Step(i * kTick, sn, force), sn);
  }
  EXPECT_TRUE(s.detected());
  EXPECT_EQ(s.t_detect(), 700 * kTick);
}

// ---------------------------------------------------------------------------------------------
// stop

TEST(StopStrategy, HoldsExactlyTheReferenceAtDetectionForever) {
  StopStrategy s(kFth);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> f(-5.0, 5.0);
  const int ic = 250;
  const Vec3 held = Ramp(ic * kTick);
  for (int i = 0; i < 4000; ++i) {
    // Contact for 100 samples, then random forces, then none; sn keeps moving throughout.
    Vec3 force = Vec3::Zero();
    if (i >= ic && i < ic + 100) force = Vec3(0.0, 1.5, 0.0);
    if (i >= ic + 100 && i < 2000) force = Vec3(f(rng), f(rng), f(rng));
    const Vec3 sn = Ramp(i * kTick, Vec3(0.05, -0.1, 0.02));
    const Vec3 sd = s.Step(i * kTick, sn, force);
    if (i < ic) {
      ASSERT_EQ(sd, sn);
    } else {
      ASSERT_EQ(sd, Ramp(ic * kTick, Vec3(0.05, -0.1, 0.02))) << "sample " << i;
    }
  }
  EXPECT_NE(held, Ramp(3999 * kTick));  // the nominal did move away from the held point
}

// ---------------------------------------------------------------------------------------------
// admittance

// Velocity change at sample ic from finite differences of a recorded sd.
double VelocityJump(const std::vector<Vec3>& sd, int ic) {
  const Vec3 v_before = (sd[ic] - sd[ic - 1]) / kTick;
  const Vec3 v_after = (sd[ic + 1] - sd[ic]) / kTick;
  return (v_after - v_before).norm();
}

TEST(AdmittanceStrategy, ReferenceVelocityJumpsAtDetectionUnlikeTheShaper) {
  const Vec3 v_nominal(0.0, -0.1, 0.0);  // m/s, toward the obstacle
  const Vec3 force(0.0, 2.0, 0.0);       // N, the obstacle pushes back (+y)
  const int ic = 400;
  AdmittanceStrategy admittance(kFth, AdmittanceParams{});
  ShaperStrategy shaper(ShaperParams{});
  std::vector<Vec3> sd_a, sd_s;
  for (int i = 0; i < 800; ++i) {
    const Vec3 sn = Ramp(i * kTick, v_nominal);
    const Vec3 f = i >= ic ? force : Vec3::Zero();
    sd_a.push_back(admittance.Step(i * kTick, sn, f));
    sd_s.push_back(shaper.Step(i * kTick, sn, f));
  }
  ASSERT_EQ(admittance.t_detect(), ic * kTick);
  ASSERT_EQ(shaper.t_detect(), ic * kTick);
  // From -0.1 m/s to +F/k_a = +0.04 m/s in one sample: |sn'| + |F|/k_a = 0.14 m/s.
  const double expected = v_nominal.norm() + force.norm() / 50.0;
  EXPECT_NEAR(VelocityJump(sd_a, ic), expected, 1e-9);
  // After the jump it moves at exactly F/k_a.
  EXPECT_NEAR((sd_a[700] - sd_a[600]).y() / (100 * kTick), 0.04, 1e-9);
  // The shaper's change at tc is O(dt) (If'(0) = 0): 1.2e-3 m/s here, two orders below.
  EXPECT_LT(VelocityJump(sd_s, ic), 0.01 * expected);
}

TEST(AdmittanceStrategy, StopsWhenTheForceDropsBelowThreshold) {
  AdmittanceStrategy s(kFth, AdmittanceParams{.k_a = Vec3(50.0, 25.0, 100.0)});
  Vec3 sd_at_release = Vec3::Zero();
  for (int i = 0; i < 2000; ++i) {
    const Vec3 sn = Ramp(i * kTick);
    Vec3 f = Vec3::Zero();
    if (i >= 100 && i < 600) f = Vec3(1.0, 2.0, -3.0);
    if (i >= 600) f = Vec3(0.49, -0.3, 0.1);  // below fth on every axis: Df = 0
    const Vec3 sd = s.Step(i * kTick, sn, f);
    if (i == 599) sd_at_release = sd;
    if (i >= 600) {
      ASSERT_EQ(sd, sd_at_release) << "sample " << i;  // frozen exactly
    }
  }
  // It yielded 499 samples at F/k_a per axis, from sn(tc).
  const Vec3 expected = Ramp(100 * kTick) + 0.499 * Vec3(1.0 / 50, 2.0 / 25, -3.0 / 100);
  EXPECT_LT((sd_at_release - expected).cwiseAbs().maxCoeff(), 1e-12);
}

// "The shaper without its C1 switch": on any log, admittance's sd is the shaper's x, bitwise.
TEST(AdmittanceStrategy, EqualsTheShapersCompliantReferenceBitwise) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> f(-3.0, 3.0);
  AdmittanceStrategy admittance(kFth, AdmittanceParams{});
  ReferenceShaper shaper(ShaperParams{});
  for (int i = 0; i < 5000; ++i) {
    const Vec3 sn = Ramp(i * kTick, Vec3(0.02, -0.1, 0.03));
    const Vec3 force = i < 300 ? Vec3::Zero() : Vec3(f(rng), f(rng), f(rng));
    const Vec3 sd = admittance.Step(i * kTick, sn, force);
    shaper.Step(i * kTick, sn, force);
    ASSERT_EQ(sd, shaper.state().x) << "sample " << i;
  }
}

// ---------------------------------------------------------------------------------------------
// impedance

TEST(ImpedanceStrategy, StaticDeflectionIsForceOverStiffness) {
  ImpedanceParams p;
  p.k = Vec3(100.0, 400.0, 50.0);
  p.m = Vec3(6.25, 25.0, 3.125);  // wn = 4 rad/s on every axis, critically damped with d below
  p.d = Vec3(50.0, 200.0, 25.0);
  ImpedanceStrategy s(kFth, p);
  const Vec3 force(1.0, -2.0, 3.0);
  const Vec3 sn = Ramp(0.0);
  double max_overshoot = 0.0;
  for (int i = 0; i < 10000; ++i) {
    s.Step(i * kTick, sn, force);
    for (int a = 0; a < 3; ++a)
      max_overshoot = std::max(max_overshoot, s.state().e[a] / (force[a] / p.k[a]) - 1.0);
  }
  const Vec3 expected = force.cwiseQuotient(p.k);  // (0.01, -0.005, 0.06) m
  EXPECT_LT((s.state().e - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(s.state().e_dot.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((s.state().sd - (sn + expected)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(max_overshoot,
            1e-3);  // critically damped: (almost) no overshoot in the discrete scheme
}

// After F -> 0 the offset follows the critically damped free response and vanishes while sd
// re-approaches a MOVING nominal. Honest numbers: at 5/wn the analytic decay is still 4% of the
// peak; below 1e-4 of the peak takes 11.6/wn (v0 = 0), so that is checked at 13/wn = 3.25 s.
TEST(ImpedanceStrategy, ReturnsToTheMovingNominalWhenTheForceVanishes) {
  ImpedanceStrategy s(kFth, ImpedanceParams{});
  const double wn = 4.0, tau = 1.0 / wn;
  const Vec3 force(0.0, 1.5, -0.8);
  const int ic = 100, i_release = 2600;  // 2.5 s = 10 tau of pushing: e ~ F/K at release
  double peak = 0.0, e0 = 0.0, v0 = 0.0, max_model_error = 0.0;
  int i = 0;
  for (; i < i_release + static_cast<int>(13 * tau / kTick); ++i) {
    const Vec3 sn = Ramp(i * kTick, Vec3(0.01, -0.1, 0.0));
    const Vec3 sd = s.Step(i * kTick, sn, i >= ic && i < i_release ? force : Vec3::Zero());
    const double e_y = s.state().e.y();
    ASSERT_NEAR((sd - sn).y(), e_y, 1e-15);
    peak = std::max(peak, std::abs(e_y));
    if (i == i_release - 1) {
      e0 = e_y;
      v0 = s.state().e_dot.y();
    }
    if (i >= i_release) {
      const double ts = (i - i_release + 1) * kTick;
      const double analytic = (e0 + (v0 + wn * e0) * ts) * std::exp(-wn * ts);
      max_model_error = std::max(max_model_error, std::abs(e_y - analytic));
    }
  }
  EXPECT_NEAR(peak, 1.5 / 100.0, 1e-4);  // ~ F/K
  // Semi-implicit Euler vs the closed form: a first-order scheme, error ~ 0.3 dt wn of the peak
  // (1.25e-3 of it at 1 kHz).
  EXPECT_LT(max_model_error, 2e-3 * peak);
  const Vec3 sn_end = Ramp((i - 1) * kTick, Vec3(0.01, -0.1, 0.0));
  EXPECT_LT((s.state().sd - sn_end).norm(), 1e-4 * peak);
  EXPECT_TRUE(s.detected());  // still latched: the return is the strategy's law, not a re-arm
}

// The stability bound of the semi-implicit Euler step, (dt wn)^2 + 2 dt D/M < 4, is the real one: a
// step just inside stays bounded, one just outside grows without bound.
TEST(ImpedanceStrategy, SamplingBoundIsTheRealStabilityLimit) {
  EXPECT_EQ(ValidateImpedanceSampling(ImpedanceParams{}, kTick), "");
  auto params = [](double sum) {  // d/m = 10 1/s; k/m chosen so that the sum is `sum` at 1 kHz
    ImpedanceParams p;
    p.m = Vec3::Constant(1.0);
    p.d = Vec3::Constant(10.0);
    p.k = Vec3(100.0, (sum - 2.0 * kTick * 10.0) / (kTick * kTick), 100.0);
    return p;
  };
  auto peak_response = [](const ImpedanceParams& p) {
    ImpedanceStrategy s(kFth, p);
    double peak = 0.0;
    for (int i = 0; i < 3000; ++i) {
      s.Step(i * kTick, Vec3::Zero(), Vec3(0.0, 1.0, 0.0));
      peak = std::max(peak, std::abs(s.state().e.y()));
    }
    return peak * p.k.y();  // in units of the static deflection F/K
  };
  EXPECT_EQ(ValidateImpedanceSampling(params(3.9), kTick), "");
  EXPECT_LT(peak_response(params(3.9)), 10.0);
  const std::string message = ValidateImpedanceSampling(params(4.1), kTick);
  EXPECT_EQ(message.rfind("impedance m[1] = 1 kg, d[1] = 10 N*s/m, k[1] = ", 0), 0u) << message;
  EXPECT_NE(message.find("is unstable at dt = 0.001 s: needs (dt wn)^2 + 2 dt d/m = 4.1"),
            std::string::npos)
      << message;
  EXPECT_GT(peak_response(params(4.1)), 1e6);
  EXPECT_EQ(ValidateImpedanceSampling(ImpedanceParams{}, 0.0),
            "dt = 0 is out of range: must be a finite number > 0 (s)");
}

TEST(ImpedanceStrategy, ReferenceIsC1AtDetection) {
  ImpedanceStrategy s(kFth, ImpedanceParams{});
  const Vec3 force(0.0, 2.0, 0.0);
  std::vector<Vec3> sd;
  for (int i = 0; i < 600; ++i)
    sd.push_back(s.Step(i * kTick, Ramp(i * kTick), i >= 300 ? force : Vec3::Zero()));
  // Only the acceleration jumps (by F/M): the velocity change over one sample is dt F/M = 3.2e-4
  // m/s, against 0.14 m/s for admittance on the same log.
  EXPECT_NEAR(VelocityJump(sd, 300), kTick * 2.0 / 6.25, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// retract

TEST(RetractStrategy, RetractsAlongTheForceAtDetectionThenFreezes) {
  const RetractParams p;  // 0.02 m over 0.2 s
  RetractStrategy s(kFth, p);
  const Vec3 f_tc(0.3, 2.0, -0.4);  // x and z below fth: n still uses the raw F(tc)
  const Vec3 n = f_tc.normalized();
  const int ic = 500, n_retract = static_cast<int>(p.duration / kTick);
  const Vec3 start = Ramp(ic * kTick);
  std::vector<Vec3> sd;
  for (int i = 0; i < 2000; ++i) {
    Vec3 force = Vec3::Zero();
    if (i == ic) force = f_tc;
    if (i > ic) force = Vec3(-4.0, 0.0, 3.0);  // later forces change nothing
    sd.push_back(s.Step(i * kTick, Ramp(i * kTick), force));
  }
  ASSERT_EQ(s.t_detect(), ic * kTick);
  EXPECT_LT((s.state().direction - n).norm(), 1e-15);
  const Vec3 end = start + p.distance * n;
  for (int i = ic + n_retract + 2; i < 2000; ++i) ASSERT_EQ(sd[i], end) << "sample " << i;
  EXPECT_NEAR((end - start).norm(), p.distance, 1e-15);
  EXPECT_EQ(s.state().progress, 1.0);

  // Velocity along the path: zero at both ends, peak 1.875 d_r / T_r, acceleration bounded by the
  // quintic's (10 / sqrt 3) d_r / T_r^2 (no jump inside the retract: C1).
  std::vector<double> v;
  for (int i = ic; i < ic + n_retract + 5; ++i) {
    const Vec3 step = sd[i + 1] - sd[i];
    EXPECT_LT((step - step.dot(n) * n).norm(), 1e-14);  // a straight line along n
    v.push_back(step.dot(n) / kTick);
  }
  const double v_peak = 1.875 * p.distance / p.duration;
  const double a_peak = 10.0 / std::sqrt(3.0) * p.distance / (p.duration * p.duration);
  // Starts and arrives at rest: over the first and the last sample S moves by 10 (dt/T_r)^3, i.e. a
  // mean velocity of O(dt^2) (2.5e-5 m/s here), which vanishes with dt.
  const double v_end_bound = 10.0 * p.distance * std::pow(kTick / p.duration, 3) / kTick;
  EXPECT_LT(std::abs(v.front()), v_end_bound * 1.001);
  EXPECT_LT(std::abs(v[n_retract - 1]), v_end_bound * 1.001);
  EXPECT_EQ(v.back(), 0.0);  // then frozen
  EXPECT_NEAR(*std::max_element(v.begin(), v.end()), v_peak, 1e-4 * v_peak);
  double max_dv = 0.0;
  for (std::size_t k = 1; k < v.size(); ++k) max_dv = std::max(max_dv, std::abs(v[k] - v[k - 1]));
  EXPECT_LT(max_dv, a_peak * kTick * 1.001);
  EXPECT_GT(max_dv, a_peak * kTick * 0.99);  // the bound is tight: the check would see a jump
}

// ---------------------------------------------------------------------------------------------
// All strategies against a persistent obstacle: an ideal plant (the robot is at sd), a stiff wall
// at y_w, F_y = k_env (y_w - y) while y < y_w; the nominal drives 2 cm into the wall at 0.1 m/s and
// stays. Only impedance returns to press on it again; the others end where they leave it.
TEST(AllStrategies, PersistentWallSeparatesTheBehaviours) {
  constexpr double k_env = 5000.0, y_w = 0.05;  // N/m, m
  auto nominal = [](double t) { return Vec3(0.0, std::max(0.1 - 0.1 * t, y_w - 0.02), 0.0); };
  double t_detect_first = std::numeric_limits<double>::quiet_NaN();
  for (StrategyType type : kAllTypes) {
    auto s = Make(type);
    Vec3 y = nominal(0.0), f = Vec3::Zero();
    double f_peak = 0.0;
    for (int i = 0; i < 4000; ++i) {
      y = s->Step(i * kTick, nominal(i * kTick), f);
      f = Vec3(0.0, y.y() < y_w ? k_env * (y_w - y.y()) : 0.0, 0.0);
      f_peak = std::max(f_peak, f.y());
    }
    SCOPED_TRACE(std::string(s->name()));
    // Touch at 0.5 s; 0.5 N needs 0.1 mm of depth (1 ms) and the force is one sample late.
    EXPECT_GT(s->t_detect(), 0.5);
    EXPECT_LT(s->t_detect(), 0.504);
    if (std::isnan(t_detect_first)) t_detect_first = s->t_detect();
    EXPECT_EQ(s->t_detect(), t_detect_first);  // sd = sn for all until detection: same log
    switch (type) {
      case StrategyType::kNone:
        EXPECT_NEAR(f.y(), k_env * 0.02, 1e-6);  // 100 N: it kept pushing
        break;
      case StrategyType::kStop:
        // Holds sn(tc), one sample deeper than the detecting one: ~0.5 N + k_env 0.1 m/s dt = 1 N.
        EXPECT_EQ(f.y(), f_peak);
        EXPECT_LT(f.y(), 1.01);
        break;
      case StrategyType::kShaper:
      case StrategyType::kAdmittance:
        EXPECT_LT(f.y(), kFth);  // yielded until the gate closed, then stays
        EXPECT_LT(y.y(), y_w + 0.01);
        break;
      case StrategyType::kImpedance:
        // Back on the wall: K e = k_env (y_w - y), e = y - sn  =>  F = K k_env/(K + k_env) * 0.02
        // m. (Lightly damped on the wall, zeta = 0.14, decay rate D/2M = 4 1/s: 3.3 s leave ~1e-5.)
        EXPECT_NEAR(f.y(), 100.0 * k_env / (100.0 + k_env) * 0.02, 1e-3);
        break;
      case StrategyType::kRetract:
        EXPECT_EQ(f.y(), 0.0);  // 2 cm clear of the wall
        EXPECT_NEAR(y.y(), nominal(s->t_detect()).y() + 0.02, 1e-12);
        break;
    }
  }
}

}  // namespace
}  // namespace refshape::shaper
