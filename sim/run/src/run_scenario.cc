#include "refshape/sim/run_scenario.h"

#include <string>
#include <utility>

#include "refshape/sim/obstacle_kind.h"
#include "refshape/sim/simulation.h"

namespace refshape::sim {

SimulationResult RunScenario(const Scenario& scenario, const std::filesystem::path& out_dir,
                             const run_folder::RunInfo& info_template) {
  Simulation sim(scenario);
  return RunScenario(scenario, sim, out_dir, info_template);
}

SimulationResult RunScenario(const Scenario& scenario, Simulation& sim, const std::filesystem::path& out_dir,
                             const run_folder::RunInfo& info_template) {
  SimulationResult result = sim.Run();
  run_folder::RunOutput out;
  out.info = info_template;
  out.info.strategy = sim.strategy_name();
  out.info.status = result.status;
  out.info.wall_time = result.wall_time;
  out.info.simulated_time = result.simulated_time;
  out.info.seed = scenario.seed;
  if (!scenario.file.empty()) out.info.inputs.emplace_back("scenario", scenario.file);
  out.info.inputs.emplace_back("robot_profile", scenario.robot);
  out.info.inputs.emplace_back("urdf", sim.facts().urdf);
  // Every mesh the URDF names (collision and visual), by its path from the URDF's folder.
  for (const std::filesystem::path& mesh : sim.facts().mesh_files)
    out.info.inputs.emplace_back("mesh:" + mesh.lexically_relative(sim.facts().urdf.parent_path()).generic_string(),
                                 mesh);
  for (const std::filesystem::path& file : ObstacleKindOf(scenario.obstacle.type).inputs(scenario.obstacle))
    out.info.inputs.emplace_back("obstacle_motion", file);
  out.resolved_scenario_yaml = ResolvedScenarioYaml(scenario);
  // The record and the poses are lent to the writer and taken back, not copied: the copy of a 6 s
  // run's was ~1050 of the process's 4770 page faults (bench/README.md).
  const bool metrics_only = scenario.record.level == RecordLevel::kMetrics;
  if (metrics_only) {
    // The metrics were computed from every tick; the folder keeps only them (scenario.h).
    out.record.joint_names = result.record.joint_names;
    out.record.dt = result.record.dt;
  } else {
    out.record = std::move(result.record);
  }
  out.metrics = result.metrics;
  out.scene = sim.scene();
  out.poses = std::move(result.poses);
  out.decimation = scenario.record.decimation;
  run_folder::WriteRunFolder(out_dir, out);  // if it throws, `result` is not returned at all
  if (!metrics_only) result.record = std::move(out.record);
  result.poses = std::move(out.poses);
  return result;
}

}  // namespace refshape::sim
