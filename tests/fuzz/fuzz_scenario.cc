// Fuzz target: a scenario file (sim/scenario.h LoadScenario), with optional `--set` overrides.
// Input: YAML text. Leading lines of the form "#--set KEY=VALUE" (YAML comments, so the rest is
// unchanged) are also applied as `refshape run --set` overrides, as the command line would.
// Checked beyond "only InputError": a scenario that loads resolves to a text which loads again and
// resolves to the same text (the round trip a run folder's scenario.resolved.yaml relies on).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "refshape/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace refshape;
  fuzz::PrepareScratchTree();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto file = fuzz::WriteInput("scenarios/fuzz.yaml", data, size);

  std::optional<sim::Scenario> scenario;
  fuzz::ExpectOnlyInputErrors("scenario", [&] {
    std::vector<sim::Override> overrides;
    std::size_t at = 0;
    while (text.compare(at, 7, "#--set ") == 0 && overrides.size() < 8) {
      const std::size_t end = text.find('\n', at);
      overrides.push_back(sim::ParseOverride(text.substr(at + 7, end == std::string::npos ? std::string::npos : end - at - 7)));
      if (end == std::string::npos) break;
      at = end + 1;
    }
    scenario = sim::LoadScenario(file, overrides);
  });
  if (!scenario) return 0;

  const std::string resolved = sim::ResolvedScenarioYaml(*scenario);
  const auto again = fuzz::WriteInput("scenarios/fuzz.resolved.yaml",
                                      reinterpret_cast<const std::uint8_t*>(resolved.data()),
                                      resolved.size());
  try {
    const std::string twice = sim::ResolvedScenarioYaml(sim::LoadScenario(again));
    if (twice != resolved) {
      std::fprintf(stderr, "scenario: resolved text does not round-trip\n--- first\n%s--- second\n%s",
                   resolved.c_str(), twice.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scenario: its own resolved text does not load: %s\n%s", e.what(),
                 resolved.c_str());
    std::abort();
  }
  return 0;
}
