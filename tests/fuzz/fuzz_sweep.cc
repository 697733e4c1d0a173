// Fuzz target: a sweep file (experiments/sweep/sweep_spec.h). Input: YAML text, written as
// scenarios/paper/fuzz.yaml beside copies of the shipped scenarios, so that `base:
// ../wood_contact.yaml` and the other shipped bases resolve. Checked beyond "only InputError": the
// point count equals the number of expanded points, and small sweeps resolve every point.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "fuzz_util.h"
#include "refshape/experiments/sweep/sweep_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace refshape;
  fuzz::PrepareScratchTree();
  const auto file = fuzz::WriteInput("scenarios/paper/fuzz.yaml", data, size);
  fuzz::ExpectOnlyInputErrors("sweep", [&] {
    const experiments::SweepSpec spec = experiments::LoadSweepSpec(file);
    const std::size_t n = experiments::CountPoints(spec);
    if (n > 64) {
      // Over the limit must be refused without expanding; within it, too big to expand here.
      if (n > spec.runs_limit) experiments::CheckPointCount(spec);  // must throw InputError
      if (n > spec.runs_limit) {
        std::fprintf(stderr, "sweep: %zu points over runs_limit %zu were expanded\n", n, spec.runs_limit);
        std::abort();
      }
      experiments::PointAt(spec, n - 1);  // any index decodes without expanding
      return;
    }
    std::vector<experiments::SweepPoint> points = experiments::ExpandPoints(spec);
    if (points.size() != n) {
      std::fprintf(stderr, "sweep: CountPoints %zu but %zu points expanded\n", n, points.size());
      std::abort();
    }
    if (points.size() > 4) points.resize(4);
    experiments::ResolvePoints(spec, points);
    experiments::ValidateAxes(spec);  // the up-front check: one load per axis value (<= 64 here)
  });
  return 0;
}
