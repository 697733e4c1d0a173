// Fuzz target: a robot profile (sim/robot_profile.h) -- and, when it loads, the checks of the
// profile against its URDF that a run makes (sim/simulation.cc: arm joints after freezing, the
// controlled link, the sensor links, the home posture), by building the whole simulation of the
// shipped wood scenario with this profile as its robot.
// Input: YAML text, written as robots/lwr4plus_shadow_lite/fuzz_profile.yaml in a scratch copy of
// robots/ (symbolic links to the shipped URDFs and meshes), so `urdf: lwr4plus_shadow_lite.urdf`
// and `urdf: ../lwr4plus/lwr4plus_tool.urdf` resolve.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "fuzz_util.h"
#include "refshape/sim/robot_profile.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation.h"

namespace {

const refshape::sim::Scenario& WoodScenario() {
  static const refshape::sim::Scenario s =
      refshape::sim::LoadScenario(refshape::fuzz::SourceDir() / "scenarios" / "wood_contact.yaml");
  return s;
}


}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace refshape;
  fuzz::PrepareScratchTree();
  const auto file = fuzz::WriteInput("robots/lwr4plus_shadow_lite/fuzz_profile.yaml", data, size);
  fuzz::ExpectOnlyInputErrors("robot profile", [&] {
    const sim::RobotProfile profile = sim::LoadRobotProfile(file);
    sim::Scenario s = WoodScenario();
    s.robot = file;
    s.duration = 0.01;
    sim::Simulation simulation(s);
  });
  return 0;
}
