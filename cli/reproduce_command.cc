// `refshape reproduce [--out DIR] [--jobs N] [--no-video] [--suite DIR] [--full]`: the reproduction
// protocol (SUITE/protocol.yaml): the calibration, the paper's Figs. 4-6 with replicates and bands,
// the strategy comparison and report.md (experiments/reproduce/reproduce.h).
#include <CLI/CLI.hpp>

#include <string>

#include "command.h"
#include "refshape/experiments/reproduce/reproduce.h"
#include "version.h"

namespace refshape::cli {
namespace {

class ReproduceCommand final : public Command {
 public:
  CLI::App* Add(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand(
        "reproduce", "Reproduce the paper's Figs. 4-6, the strategy comparison and the report");
    sub->add_option("--out", options_.out, "Output folder (default: reproduce)");
    sub->add_option("--jobs", options_.jobs, "Parallel runs (default: the machine's cores)")
        ->check(CLI::Range(0, 1024));
    sub->add_flag("--no-video", no_video_, "Skip the human-contact video");
    sub->add_option("--suite", options_.suite,
                    "Folder with protocol.yaml and its sweep files (default: the shipped scenarios/paper)");
    sub->add_flag("--full", full_,
                  "Run the whole protocol: every band point and unknown, the full replicates (minutes; "
                  "the default scope is the protocol's quick one)");
    return sub;
  }

  int Run(const CommandContext&) override {
    options_.video = !no_video_;
    options_.scope = full_ ? experiments::ProtocolScope::kFull : experiments::ProtocolScope::kDefault;
    // Its sweeps fork their runs, each calling the library's run of a point (sweep_launch.h).
    options_.run_point = experiments::RunPointInThisProcess(kVersion, kGitRevision);
    options_.tool_version = std::string(kVersion) + " (" + kGitRevision + ")";
    return experiments::Reproduce(options_);
  }

 private:
  experiments::ReproduceOptions options_;
  bool no_video_ = false;
  bool full_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeReproduceCommand() { return std::make_unique<ReproduceCommand>(); }

}  // namespace refshape::cli
