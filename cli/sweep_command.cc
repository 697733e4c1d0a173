// `refshape sweep SWEEP.yaml [--jobs N] [--out DIR] [--yes] [--plan | --shard I/N | --merge]
// [--runner fork|exec] [--engine slurm [--tasks N] [--throttle T] [--sbatch ARG]... [--wait]]`: every point of a sweep,
// in parallel, resumable; or one step of a scale-out (experiments/include/refshape/experiments/sweep/sweep_engine.h,
// slurm_engine.h).
#include <CLI/CLI.hpp>

#include <cstdint>

#include "command.h"
#include "refshape/experiments/sweep/sweep_engine.h"
#include "refshape/io/stop_signal.h"
#include "version.h"

namespace refshape::cli {
namespace {

class SweepCommand final : public Command {
 public:
  CLI::App* Add(CLI::App& app) override {
    CLI::App* sub = app.add_subcommand("sweep", "Run a parameter sweep in parallel, resumable");
    sub->add_option("sweep", options_.sweep_file, "Sweep YAML (base scenario + axes)")->required();
    sub->add_option("--jobs", options_.jobs,
                    "Parallel runs: 1 to 1024, or 0 for one per hardware thread (the default: the machine's cores)")
        ->check(CLI::Range(0, 1024));
    sub->add_option("--out", options_.out, "Output folder (default: sweeps/<sweep name>)");
    sub->add_flag("--yes", options_.yes, "Allow more runs than the sweep's runs_limit");
    CLI::Option* plan = sub->add_flag_function(
        "--plan", [this](std::int64_t) { options_.action = experiments::SweepAction::kPlan; },
        "Write the plan (plan.csv, unfinished.txt) and run nothing");
    CLI::Option* shard =
        sub->add_option("--shard", options_.shard, "Run only shard I of N (0-based) of the unfinished points")
            ->each([this](const std::string&) { options_.action = experiments::SweepAction::kShard; });
    CLI::Option* merge = sub->add_flag_function(
        "--merge", [this](std::int64_t) { options_.action = experiments::SweepAction::kMerge; },
        "Verify the runs, write summary.csv and unfinished.txt (exit 1 if any point is not ok)");
    CLI::Option* clean = sub->add_option("--clean-host", options_.clean_host,
                                         "Remove the temporaries and lock records that HOST (another host, down) left")
                             ->each([this](const std::string&) { options_.action = experiments::SweepAction::kCleanHost; });
    plan->excludes(shard)->excludes(merge)->excludes(clean);
    shard->excludes(merge)->excludes(clean);
    merge->excludes(clean);
    sub->add_option("--submission", options_.submission,
                    "With --shard: the submission (numbered by --plan) whose list it shares out; default the latest")
        ->check(CLI::Range(1, 1000000000));
    sub->add_option("--engine", options_.engine, "local (default) or slurm (a job array and a merge job)");
    sub->add_option("--tasks", options_.tasks, "Slurm array tasks (default: one per 10 unfinished points, <= 1000)")
        ->check(CLI::Range(0, 1000000));
    sub->add_option("--throttle", options_.throttle, "At most this many array tasks at once")
        ->check(CLI::Range(0, 1000000));
    sub->add_option("--sbatch", options_.sbatch, "An argument for sbatch (repeatable), e.g. --sbatch=--time=1:00:00")
        ->allow_extra_args(false);
    sub->add_flag("--wait", options_.wait, "Wait for the merge job; exit as a local sweep would");
    sub->add_flag("--dry-run", options_.dry_run,
                  "With --engine slurm: plan, write the job scripts, print the sbatch commands; submit nothing");
    sub->add_option("--job-setup", options_.job_setup,
                    "A shell line run first in every job script (repeatable), e.g. --job-setup='module load gcc'")
        ->allow_extra_args(false);
    sub->add_option("--job-prefix", options_.job_prefix,
                    "Words put before the refshape command in every job script, e.g. 'apptainer exec IMAGE.sif'");
    sub->add_option("--progress-seconds", options_.progress_seconds,
                    "Not on a terminal: a progress line every T seconds or every tenth of the runs (default 30)");
    sub->add_option("--runner", options_.runner,
                    "fork (default: a child forked per run, the robot loaded once) or exec (a new "
                    "`refshape run` process per run)")
        ->check(CLI::IsMember({"fork", "exec"}));
    return sub;
  }

  int Run(const CommandContext&) override {
    options_.run_point = experiments::RunPointInThisProcess(kVersion, kGitRevision);
    const int rc = experiments::RunSweep(options_);
    if (rc == experiments::kSweepExitInterrupted) io::ThrowInterrupted();  // exit 130 / 143
    return rc;
  }

 private:
  experiments::SweepOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakeSweepCommand() { return std::make_unique<SweepCommand>(); }

}  // namespace refshape::cli
