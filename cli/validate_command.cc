// `refshape validate FILE.yaml [--set key.path=VALUE]...`: checks a scenario or a sweep file and
// runs nothing, writes nothing.
//   A scenario: parsed, checked and its simulation set up (robot, world, controller, reachability).
//   A sweep file (one with a `base:` key): the sweep read as `refshape sweep` reads it, then every
//   point resolved (the base with the point's overrides, each scenario check) and its simulation
//   set up, so that a point that would fail is named now with its index, axis line, key and value.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "refshape/io/input_error.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/simulation.h"
#include "refshape/experiments/sweep/sweep_spec.h"

namespace refshape::cli {
namespace {

// A sweep file names its base scenario; a scenario has no `base` key.
bool IsSweepFile(const std::string& file) {
  const YAML::Node root = io::LoadYamlFile(file);
  return root.IsMap() && root["base"].IsDefined();
}

int ValidateSweep(const std::string& file) {
  const experiments::SweepSpec spec = experiments::LoadSweepSpec(file);
  experiments::CheckPointCount(spec, /*allow_over_limit=*/true);  // validate only counts, runs none
  experiments::ValidateAxes(spec);  // each value once: the first bad one is named cheaply
  const std::size_t n = experiments::CountPoints(spec);
  for (std::size_t i = 0; i < n; ++i) {
    const experiments::SweepPoint point = experiments::PointAt(spec, i);
    experiments::ResolvePoint(spec, point);  // names the sweep file, axis line, key, value, point
    try {
      sim::Simulation sim(sim::LoadScenario(spec.base, point.overrides));  // set up, not run
    } catch (const io::InputError& e) {
      throw io::InputError({file, 0}, "point " + std::to_string(i) + " (of " + std::to_string(n) +
                                          ") cannot be set up: " + e.what());
    }
  }
  std::fprintf(stderr, "refshape validate: %s is a valid sweep (%zu points, each resolved and set up; "
                       "nothing written)\n", file.c_str(), n);
  return 0;
}

class ValidateCommand final : public Command {
 public:
  CLI::App* Add(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        "validate", "Check a scenario, or a sweep file and every one of its points; run and write nothing");
    sub->add_option("file", file_, "Scenario YAML, or a sweep YAML (a file with `base:`)")->required();
    sub->add_option("--set", sets_, "Override a scenario key: key.path=VALUE (scenarios only)");
    return sub;
  }

  int Run(const CommandContext&) override {
    if (IsSweepFile(file_)) {
      if (!sets_.empty())
        throw io::InputError({}, "--set", sets_[0], "is for a scenario, and " + file_ + " is a sweep file",
                             "the sweep's own `set:` key, or --set with a scenario");
      return ValidateSweep(file_);
    }
    const sim::Scenario scenario = sim::LoadScenario(file_, sim::ParseOverrides(sets_));
    sim::Simulation sim(scenario);  // builds the robot and checks reachability, runs nothing
    std::fprintf(stderr, "refshape validate: %s is a valid scenario (%d joints, motion %.3f s)\n",
                 file_.c_str(), sim.facts().num_dofs, sim.facts().motion_duration);
    return 0;
  }

 private:
  std::string file_;
  std::vector<std::string> sets_;
};

}  // namespace

std::unique_ptr<Command> MakeValidateCommand() { return std::make_unique<ValidateCommand>(); }

}  // namespace refshape::cli
