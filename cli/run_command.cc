// `refshape run SCENARIO.yaml [--set key.path=VALUE]... [--out DIR] [--video [RENDER OPTIONS]]`:
// simulates one scenario and writes its run folder (run_folder/README.md); with --video also
// RUN_DIR/video.mp4, rendered with the options `refshape render` takes (--size, --camera, ...).
// Without --out the folder is a new one, runs/<scenario stem> or the first free
// runs/<scenario stem>-N (N = 2, 3, ...): a run without --out never replaces an earlier one.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "command.h"
#include "render_command.h"
#include "refshape/io/output_path.h"
#include "refshape/io/temporary.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/writer.h"
#include "refshape/sim/scenario.h"
#include "refshape/sim/run_scenario.h"
#include "refshape/sim/simulation.h"
#include "version.h"

namespace refshape::cli {
namespace {
namespace fs = std::filesystem;

std::string Num(double v, const char* fmt) {
  if (!std::isfinite(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// runs/<stem> if nothing is there, else the first free runs/<stem>-N: neither a folder nor a
// temporary of a writer still at work (io/temporary.h) holds that name.
fs::path NewRunFolder(const fs::path& parent, const std::string& stem) {
  std::vector<std::string> busy;  // names a live writer is assembling
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::optional<io::ParsedTemporary> t = io::ParseTemporaryName(it->path().filename().string());
    if (t && io::StateOf(t->owner) != io::OwnerState::kDead) busy.push_back(t->stem);
  }
  for (long n = 1;; ++n) {
    const std::string name = n == 1 ? stem : stem + "-" + std::to_string(n);
    std::error_code exists_ec;
    if (fs::symlink_status(parent / name, exists_ec).type() != fs::file_type::not_found) continue;
    if (std::find(busy.begin(), busy.end(), name) != busy.end()) continue;
    return parent / name;
  }
}

class RunCommand final : public Command {
 public:
  CLI::App* Add(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("run", "Simulate one scenario and write its run folder");
    sub->add_option("scenario", scenario_, "Scenario YAML")->required();
    sub->add_option("--set", sets_, "Override a scenario key: key.path=VALUE (YAML flow value)");
    sub->add_option("--out", out_,
                    "Output folder (default: a new folder runs/<scenario name>[-N], never an earlier run's)");
    CLI::Option* video = sub->add_flag("--video", video_,
                                       "Also render RUN_DIR/video.mp4 (as `refshape render` does, same options)");
    render_.size = "640x480";  // a run's video: quick to render (render's own default is 1280x720)
    for (CLI::Option* o : AddRenderLookOptions(sub, &render_)) o->needs(video);
    return sub;
  }

  int Run(const CommandContext& context) override {
    const sim::Scenario scenario = sim::LoadScenario(scenario_, sim::ParseOverrides(sets_));
    if (video_) {  // bad render options are refused before the simulation, not after it
      RenderCommandOptions v = render_;
      v.out = "video.mp4";
      CheckRenderCommandOptions(v);
    }
    const fs::path out =
        out_.empty() ? NewRunFolder("runs", fs::path(scenario_).stem().string()) : fs::path(out_);
    // The output before the work: refused now (exit 2, nothing touched) rather than after the run.
    io::CheckOutput(out, run_folder::RunFolderOutput({scenario_}));
    run_folder::RunInfo info;
    info.tool_version = kVersion;
    info.git_revision = kGitRevision;
    info.command_line = context.command_line;
    const sim::SimulationResult r = sim::RunScenario(scenario, out, info);
    const run_folder::RunMetrics& m = r.metrics;
    std::fprintf(stderr,
                 "refshape run: %s, %s: peak force %s N (peak_force_true_sensors), displacement %s m "
                 "(disp_3d_from_detect), "
                 "recontacts %d, %.2f s simulated in %.2f s (%.1fx real time) -> %s\n",
                 std::string(sim::StrategyTypeName(scenario.strategy.type)).c_str(), r.status.c_str(), Num(m.true_sensors.norm, "%.3f").c_str(),
                 Num(m.disp_3d_from_detect, "%.4f").c_str(), m.recontacts, r.simulated_time,
                 r.wall_time, r.wall_time > 0 ? r.simulated_time / r.wall_time : 0.0, out.c_str());
    if (video_) {
      RenderCommandOptions v = render_;
      v.run_dir = out.string();
      v.out = (out / "video.mp4").string();
      RunRenderCommand(v);
      run_folder::AddToManifest(out, {"video.mp4"});  // the folder stays exactly what it lists
    }
    return r.ok() ? 0 : 1;
  }

 private:
  std::string scenario_;
  std::vector<std::string> sets_;  // key.path=VALUE
  std::string out_;                // default: NewRunFolder("runs", <scenario stem>)
  bool video_ = false;
  RenderCommandOptions render_;    // --video's picture options (run_dir and out are set in Run)
};

}  // namespace

std::unique_ptr<Command> MakeRunCommand() { return std::make_unique<RunCommand>(); }

}  // namespace refshape::cli
