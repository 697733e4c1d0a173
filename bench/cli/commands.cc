#include "commands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "refshape/sim/io/input_error.h"
#include "refshape/sim/replay.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation.h"
#include "version.h"

namespace refshape::cli {
namespace fs = std::filesystem;

namespace {

std::vector<sim::Override> ParseSets(const std::vector<std::string>& sets) {
  std::vector<sim::Override> out;
  for (const std::string& s : sets) out.push_back(sim::ParseOverride(s));
  return out;
}

std::string Num(double v, const char* fmt) {
  if (!std::isfinite(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

int Shape(const ShapeArgs& a) {
  const shaper::ShaperParams p = sim::LoadShaperParamsFile(a.params);
  const sim::ReplaySummary s = sim::ReplayForceLog(p, a.input, a.output);
  std::fprintf(stderr, "refshape shape: %zu samples -> %s (%s)\n", s.rows, a.output.c_str(),
               s.latched ? ("latched at t = " + std::to_string(s.t_contact) + " s").c_str()
                         : "never latched");
  return 0;
}

int Run(const RunArgs& a) {
  const sim::Scenario scenario = sim::LoadScenario(a.scenario, ParseSets(a.sets));
  const fs::path out = a.out.empty() ? fs::path("runs") / fs::path(a.scenario).stem() : fs::path(a.out);
  sim::RunInfo info;
  info.tool_version = kVersion;
  info.git_revision = kGitRevision;
  info.command_line = a.command_line;
  const sim::SimulationResult r = sim::RunScenario(scenario, out, info);
  const sim::RunMetrics& m = r.metrics;
  std::fprintf(stderr,
               "refshape run: %s, %s: peak force %s N, after-contact displacement %s m, "
               "recontacts %d, %.2f s simulated in %.2f s (%.1fx real time) -> %s\n",
               scenario.strategy.type.c_str(), r.status.c_str(), Num(m.peak_force, "%.3f").c_str(),
               Num(m.after_contact_displacement, "%.4f").c_str(), m.recontacts, r.simulated_time,
               r.wall_time, r.wall_time > 0 ? r.simulated_time / r.wall_time : 0.0, out.c_str());
  return r.ok() ? 0 : 1;
}

int Validate(const ValidateArgs& a) {
  const sim::Scenario scenario = sim::LoadScenario(a.file, ParseSets(a.sets));
  sim::Simulation sim(scenario);  // builds the robot and checks reachability, runs nothing
  std::fprintf(stderr, "refshape validate: %s is a valid scenario (%d joints, motion %.3f s)\n",
               a.file.c_str(), sim.facts().num_dofs, sim.facts().motion_duration);
  return 0;
}

}  // namespace refshape::cli
