// Cross-engine runs: the shipped wood and forearm scenarios, run as shipped on every engine, agree with
// the default engine's run (Bullet) in the peak contact force and every displacement reading, within
// the bounds stated here and in docs/simulator.md "Conformance":
//   wood    peak force within 5 %, every displacement reading within 10 % but the lateral one,
//           disp_lateral_from_detect, within 15 % (measured -11.4 %, 1.65 mm against 1.86 mm: the
//           fingertip's slide along the face during the yield is set by each engine's friction, a
//           per-direction box on Bullet, an elliptic cone on MuJoCo);
//   forearm peak force and every displacement reading within 10 %;
// a reading within 0.05 mm of the other engine's agrees whatever its size (a sub-0.1 mm lateral
// drift has no meaningful ratio). Each pair is printed, so the suite's log states what was measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "plant_conformance_rig.h"
#include "refshape/sim/simulation.h"

namespace refshape::sim {
namespace {
namespace fs = std::filesystem;

const fs::path kCrossEngineScenarios = fs::path(REFSHAPE_SOURCE_DIR) / "scenarios";

struct Reading {
  const char* name;
  double run_folder::RunMetrics::*member;
};
// The displacement readings of metrics.json (run_folder/README.md), every one compared.
const std::vector<Reading>& DisplacementReadings() {
  static const std::vector<Reading> r{
      {"disp_3d_from_detect", &run_folder::RunMetrics::disp_3d_from_detect},
      {"disp_normal_from_detect", &run_folder::RunMetrics::disp_normal_from_detect},
      {"disp_normal_from_touch", &run_folder::RunMetrics::disp_normal_from_touch},
      {"disp_lateral_from_detect", &run_folder::RunMetrics::disp_lateral_from_detect},
      {"rest_displacement", &run_folder::RunMetrics::rest_displacement},
      {"penetration_max", &run_folder::RunMetrics::penetration_max},
      {"tissue_depth_max", &run_folder::RunMetrics::tissue_depth_max},
      {"dome_compression_max", &run_folder::RunMetrics::dome_compression_max},
      {"yield_after_detect", &run_folder::RunMetrics::yield_after_detect},
      {"disp_after_release", &run_folder::RunMetrics::disp_after_release},
  };
  return r;
}

constexpr double kDisplacementFloor = 5e-5;  // [m]

void ExpectAgree(const std::string& what, double ours, double reference, double tolerance, double floor) {
  const double diff = std::abs(ours - reference), scale = std::max(std::abs(ours), std::abs(reference));
  std::printf("  %-26s bullet %.6g  other %.6g  (%+.2f %%)\n", what.c_str(), reference, ours,
              reference != 0 ? 100 * (ours / reference - 1) : 0.0);
  if (std::isnan(ours) || std::isnan(reference)) {
    EXPECT_EQ(std::isnan(ours), std::isnan(reference)) << what;
    return;
  }
  EXPECT_TRUE(diff <= tolerance * scale || diff <= floor)
      << what << ": " << ours << " against Bullet's " << reference << " (bound " << 100 * tolerance << " %)";
}

class CrossEngine : public ::testing::TestWithParam<std::string> {
 protected:
  void Compare(const std::string& file, double force_tolerance, double displacement_tolerance,
               double lateral_tolerance) {
    if (!conformance::EngineAvailable(GetParam()))
      GTEST_SKIP() << "physics.engine: " << GetParam() << " has no plant in this build yet";
    const Scenario reference_s = conformance::LoadOnEngine(kCrossEngineScenarios / file, "bullet", {ParseOverride("record.pose_rate=0")});
    const Scenario other_s = conformance::LoadOnEngine(kCrossEngineScenarios / file, GetParam(), {ParseOverride("record.pose_rate=0")});
    const SimulationResult reference = Simulation(reference_s).Run(), other = Simulation(other_s).Run();
    ASSERT_TRUE(reference.ok()) << reference.status;
    ASSERT_TRUE(other.ok()) << other.status;
    std::printf("[%s] %s against bullet:\n", GetParam().c_str(), file.c_str());
    ExpectAgree("peak force |F| [N]", other.metrics.true_sensors.norm, reference.metrics.true_sensors.norm,
                force_tolerance, 0.0);
    for (const Reading& r : DisplacementReadings())
      ExpectAgree(std::string(r.name) + " [m]", other.metrics.*r.member, reference.metrics.*r.member,
                  std::string(r.name) == "disp_lateral_from_detect" ? lateral_tolerance : displacement_tolerance,
                  kDisplacementFloor);
  }
};

TEST_P(CrossEngine, WoodRunAgreesWithBullet) { Compare("wood_contact.yaml", 0.05, 0.10, 0.15); }
TEST_P(CrossEngine, ForearmRunAgreesWithBullet) { Compare("human_contact.yaml", 0.10, 0.10, 0.10); }

// Every engine but the reference.
std::vector<std::string> OtherEngines() {
  std::vector<std::string> e = conformance::Engines();
  e.erase(e.begin());
  return e;
}
INSTANTIATE_TEST_SUITE_P(Engines, CrossEngine, ::testing::ValuesIn(OtherEngines()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace refshape::sim
