// One run of a resolved scenario into its run folder: what `refshape run` does and what each point
// of a sweep does in its forked child (experiments/sweep/sweep_launch.h), the one code path of both.
// A function of (scenario, folder, options) -> result, so that a long-lived worker can call it again.
#pragma once

#include <filesystem>
#include <vector>

#include "refshape/run_folder/writer.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation_result.h"

namespace refshape::sim {

struct RunPointOptions {
  run_folder::RunInfo info;  // tool version, git revision and command line, for manifest.json
  // The files the run read that the output must not replace (io::CheckOutput): the scenario file.
  std::vector<std::filesystem::path> inputs;
};

// Checks that `out` may be written (io::CheckOutput with run_folder::RunFolderOutput: throws
// io::InputError before any work, nothing touched), simulates `scenario`, writes its run folder
// (sim::RunScenario) and prints the run's one-line report on stderr ("refshape run: ...").
// A diverged run is a result (its folder is written, its status says why); anything else that
// fails throws.
SimulationResult RunPoint(const Scenario& scenario, const std::filesystem::path& out,
                          const RunPointOptions& options);

// The exit code of a run that returned: 0 ok, 1 diverged (README.md "Exit codes").
inline int RunPointExitCode(const SimulationResult& r) { return r.ok() ? 0 : 1; }

}  // namespace refshape::sim
