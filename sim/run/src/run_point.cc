#include "refshape/sim/run_point.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "refshape/io/output_path.h"
#include "refshape/sim/run_scenario.h"
#include "refshape/sim/strategy_config.h"

namespace refshape::sim {
namespace {

std::string RunReportNumber(double v, const char* fmt) {
  if (!std::isfinite(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

SimulationResult RunPoint(const Scenario& scenario, const std::filesystem::path& out,
                          const RunPointOptions& options) {
  // The output before the work: refused now (exit 2, nothing touched) rather than after the run.
  io::CheckOutput(out, run_folder::RunFolderOutput(options.inputs));
  const SimulationResult r = RunScenario(scenario, out, options.info);
  const run_folder::RunMetrics& m = r.metrics;
  std::fprintf(stderr,
               "refshape run: %s, %s: peak force %s N (peak_force_true_sensors), displacement %s m "
               "(disp_3d_from_detect), "
               "recontacts %d, %.2f s simulated in %.2f s (%.1fx real time) -> %s\n",
               std::string(scenario.strategy.name()).c_str(), r.status.c_str(),
               RunReportNumber(m.true_sensors.norm, "%.3f").c_str(),
               RunReportNumber(m.disp_3d_from_detect, "%.4f").c_str(), m.recontacts,
               r.simulated_time, r.wall_time, r.wall_time > 0 ? r.simulated_time / r.wall_time : 0.0,
               out.c_str());
  return r;
}

}  // namespace refshape::sim
