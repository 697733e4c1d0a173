// Fuzz target: the replay of a force log through the shaper (sim/replay.h ReplayForceLog, what
// `refshape shape --input` runs). Input: CSV text; the shaper parameters are fixed and valid.
// Checked beyond "only InputError": a failed replay leaves no output file.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "fuzz_util.h"
#include "refshape/sim/replay.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace refshape;
  namespace fs = std::filesystem;
  const auto input = fuzz::WriteInput("replay/force_log.csv", data, size);
  const fs::path output = fuzz::ScratchDir() / "replay" / "shaped.csv";
  std::error_code ec;
  fs::remove(output, ec);
  shaper::ShaperParams params;
  params.fth = 1.0;
  params.k = Eigen::Vector3d::Constant(50.0);
  params.ko = Eigen::Vector3d::Constant(50.0);
  bool ok = false;
  fuzz::ExpectOnlyInputErrors("replay", [&] {
    sim::ReplayForceLog(params, input, output);
    ok = true;
  });
  if (!ok && fs::exists(output, ec)) {
    std::fprintf(stderr, "replay: a failed replay left %s behind\n", output.c_str());
    std::abort();
  }
  return 0;
}
