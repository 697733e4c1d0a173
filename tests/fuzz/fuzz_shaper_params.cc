// Fuzz target: a shaper parameter file (sim/replay.h LoadShaperParamsFile, `refshape shape
// --params`). Input: YAML text. Checked beyond "only InputError": accepted parameters pass the
// shaper's own validation (a ReferenceShaper can be built from them).
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_util.h"
#include "refshape/shaper/reference_shaper.h"
#include "refshape/sim/replay.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace refshape;
  const auto file = fuzz::WriteInput("params/params.yaml", data, size);
  fuzz::ExpectOnlyInputErrors("shaper params", [&] {
    const shaper::ShaperParams p = sim::LoadShaperParamsFile(file);
    try {
      shaper::ReferenceShaper s(p);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "shaper params: accepted parameters do not build a shaper: %s\n", e.what());
      std::abort();
    }
  });
  return 0;
}
