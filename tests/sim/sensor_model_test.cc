// The fingertip sensor model: noise statistics, resolution, sampling, filter, delay, determinism.
#include "refshape/sim/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace refshape::sim {
namespace {

SensorConfig Clean() {
  SensorConfig c;
  c.noise = 0.0;
  c.resolution = 0.0;
  return c;
}

TEST(SensorModel, CleanSensorIsTheIdentity) {
  SensorModel s(Clean(), 1e-3, 1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d f(0.1 * i, -0.2, std::sin(i));
    EXPECT_EQ(s.Update(f), f);
  }
}

TEST(SensorModel, NoiseHasTheConfiguredDeviationAndResolution) {
  SensorConfig c;  // OptoForce defaults: 5 mN noise, 2.5 mN resolution
  SensorModel s(c, 1e-3, 42);
  const int n = 20000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double m = s.Update(Eigen::Vector3d(1.0, 0, 0)).x();
    const double q = m / c.resolution;
    ASSERT_NEAR(q, std::round(q), 1e-9) << "not on the resolution grid";
    sum += m;
    sum2 += m * m;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 3 * c.noise / std::sqrt(n) + 1e-4);
  EXPECT_NEAR(sd, std::hypot(c.noise, c.resolution / std::sqrt(12.0)), 0.0005);
}

TEST(SensorModel, SampleAndHoldAtTheRate) {
  SensorConfig c = Clean();
  c.rate = 100.0;  // every 10 ticks at 1 kHz
  SensorModel s(c, 1e-3, 1);
  for (int i = 0; i < 50; ++i) {
    const double m = s.Update(Eigen::Vector3d(i, 0, 0)).x();
    EXPECT_EQ(m, 10.0 * (i / 10)) << i;
  }
}

TEST(SensorModel, DelayShiftsBySamples) {
  SensorConfig c = Clean();
  c.delay = 0.005;
  SensorModel s(c, 1e-3, 1);
  EXPECT_EQ(s.delay_ticks(), 5);
  for (int i = 0; i < 30; ++i) {
    const double m = s.Update(Eigen::Vector3d(i + 1, 0, 0)).x();
    EXPECT_EQ(m, i >= 5 ? i + 1 - 5 : 0.0) << i;
  }
}

TEST(SensorModel, LowPassStepResponseMatchesTheTimeConstant) {
  SensorConfig c = Clean();
  c.filter = 15.0;  // Hz, the OptoForce default internal filter
  SensorModel s(c, 1e-3, 1);
  const double tau = 1.0 / (2 * M_PI * 15.0);
  double m = 0;
  const int n = static_cast<int>(std::lround(tau / 1e-3));
  for (int i = 0; i < n; ++i) m = s.Update(Eigen::Vector3d(1, 0, 0)).x();
  EXPECT_NEAR(m, 1.0 - std::exp(-n * 1e-3 / tau), 1e-12);  // the exact discrete step response
  EXPECT_NEAR(m, 1.0 - std::exp(-1.0), 0.02);               // ~63 % after one time constant
}

TEST(SensorModel, SameSeedSameNoise) {
  SensorModel a(SensorConfig{}, 1e-3, 9), b(SensorConfig{}, 1e-3, 9), c(SensorConfig{}, 1e-3, 10);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d f(0.3, 0.2, 0.1);
    const Eigen::Vector3d ma = a.Update(f), mb = b.Update(f), mc = c.Update(f);
    ASSERT_EQ(ma, mb);
    differs = differs || ma != mc;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace refshape::sim
