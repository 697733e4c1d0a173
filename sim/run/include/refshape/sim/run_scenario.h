// RunScenario: a scenario simulated and written as its run folder, what `refshape run` does. The one
// place where the simulator (refshape::sim) meets the folder format (refshape::run_folder): a library
// of its own, refshape::sim_run, so that the simulator itself links only the record
// (refshape::run_record).
#pragma once

#include <filesystem>

#include "refshape/run_folder/writer.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation.h"
#include "refshape/sim/simulation_result.h"

namespace refshape::sim {

// Runs a scenario and writes its folder; returns the result (status tells divergence).
SimulationResult RunScenario(const Scenario& scenario, const std::filesystem::path& out_dir,
                             const run_folder::RunInfo& info_template);
// The same with a Simulation already set up from `scenario` (e.g. with its strategy overridden).
SimulationResult RunScenario(const Scenario& scenario, Simulation& sim, const std::filesystem::path& out_dir,
                             const run_folder::RunInfo& info_template);

}  // namespace refshape::sim
