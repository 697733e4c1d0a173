// The sweep engine, what `refshape sweep SWEEP.yaml [--jobs N] [--out DIR]` runs (the subcommand:
// cli/sweep_command.cc): every point of a sweep (sweep_spec.h) as a child process, forked (calling
// the library's run of a point, sim/run_point.h) or spawned (`EXE run DIR/points/NNNN.yaml --out
// DIR/runs/NNNN`), N at a time (SweepOptions::runner; sweep_launch.h), keeping DIR/summary.csv
// current (sweep_summary.h). Its parts: the plan and its check (sweep_plan.h), resume
// (sweep_resume.h), launch (sweep_launch.h), the summary (sweep_summary.h); this file's engine
// runs them, with the folder lock, parallel runs, signals and progress. The folder
// (scenarios/README.md "Sweeps"):
//
//   DIR/sweep.resolved.yaml   the plan (base, base digest, mode, set, axes, count): a resumed
//                             sweep must have the same plan
//   DIR/points/NNNN.yaml      each point's fully resolved scenario, written when its run starts
//   DIR/runs/NNNN/            each run's folder, written by `refshape run` (complete iff
//                             manifest.json)
//   DIR/runs/NNNN.log         the run's stdout and stderr
//   DIR/summary.csv           one row per point, rewritten atomically after every finished run
//                             (no timing: byte-identical for identical sweeps, run_summary.h)
//   DIR/timing.csv            each run's wall_time and real_time_factor, written with summary.csv
//   DIR/.sweep.lock           held (flock) by the sweep and inherited by its runs
//   DIR/.sweep.holders/       one record per process holding the lock (folder_lock.h)
//   DIR/plan.csv              index, run and axis values of every point (--plan)
//   DIR/unfinished.txt        the points without a result that verifies, one index a line
//                             (--plan, --merge, --engine slurm; kept current by a local sweep)
//   DIR/submissions/K.txt     submission K: the unfinished points when --plan made it, never
//                             rewritten: what the shards of that submission share out
//   DIR/shards/*.csv          each shard's rows (index, status, started, ended), one file per
//                             shard process (named by host, PID namespace, pid and start time)
//   DIR/slurm/                the batch scripts, the tasks' output and the submitted job ids
//
// Beside the local engine (one process runs every point and keeps summary.csv), the same folder is
// filled by shards (scale-out, e.g. a Slurm array or GNU parallel):
//   --plan       writes sweep.resolved.yaml, plan.csv, unfinished.txt and a new submission;
//                runs nothing
//   --shard I/N  runs the entries k of its submission (the latest, or --submission K) with
//                k mod N = I (all points with i mod N = I if there is none), skips folders that
//                verify and points another live process or host has claimed, claims each point it
//                runs (runs/.claim-NNNN.claim-...), appends its rows to its own shards/ file;
//                never writes summary.csv. Exit 0 if every run it made has a result (ok or
//                diverged), 1 if one failed.
//   --merge      verifies every run folder, removes what killed runs of this host left, writes
//                summary.csv, timing.csv and unfinished.txt; names points computed twice at once
//                and the leftovers of other hosts; exit 0 if every point is ok, 1 naming what is not.
//   --clean-host HOST  removes what HOST (down) left: its temporaries, claims and holder records.
// A damaged run folder is removed (to run again) only if refshape wrote all of it; anything else in
// it is exit 2 naming it, with nothing touched.
// summary.csv has one writer at a time: the local sweep or the merge, each holding the lock
// exclusively; a shard holds it shared (so no sweep or merge runs beside it on a host, or on a
// shared filesystem whose flock reaches every host; without such a lock, run the merge after
// the shards, as the Slurm engine does). Shards write disjoint points: their run folders, point
// files and temporaries (host-unique names, io/temporary.h) never meet.
//
// Planning streams: a point is decoded from its index (PointAt) and resolved just before its run,
// so memory and start-up do not depend on the number of points. Before any run starts, the base
// and each axis value once are validated (bad input: InputError, nothing written); a combination
// that is invalid only together is recorded as `failed: invalid point: ...`. A run that exits
// non-zero, dies of a signal or exceeds the per-run timeout is recorded with its reason and the sweep goes on. Started again on
// the same DIR, the sweep resumes: complete runs are kept, the others are redone. SIGINT/SIGTERM
// stop the launching, terminate the running runs (SIGTERM, then SIGKILL after the grace period),
// write the summary and return 130. If the sweep itself is SIGKILLed, its runs go on (they hold the
// lock); a restart waits for them to end and keeps what they completed, so no point is computed
// twice.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "refshape/experiments/sweep/sweep_launch.h"
#include "refshape/io/output_path.h"

namespace refshape::experiments {

enum class SweepAction { kRun, kPlan, kShard, kMerge, kCleanHost };

struct SweepOptions {
  std::string sweep_file;
  int jobs = 0;               // parallel runs; 0 = std::thread::hardware_concurrency()
  std::string out;            // default: sweeps/<sweep file stem>
  bool yes = false;           // allow more runs than the sweep's runs_limit
  std::string executable;     // what runs a point (`EXE run ...`); default: this program
  double run_timeout = -1.0;  // per-run limit [s]; < 0: the sweep file's `timeout` (0 = none)
  double grace_period = 5.0;  // between SIGTERM and SIGKILL [s]
  SweepAction action = SweepAction::kRun;
  std::string shard;          // --shard I/N (0-based)
  int submission = 0;         // --submission K with --shard: that plan's list; 0 = the latest
  std::string clean_host;     // --clean-host HOST: remove what that (dead) host left in the folder
  // --engine slurm (slurm_engine.h): submit the unfinished points as a job array, then a merge.
  std::string engine = "local";        // local | slurm
  int tasks = 0;                       // array tasks; 0 = ceil(unfinished / 10), at most 1000
  int throttle = 0;                    // at most this many tasks at once (sbatch --array=...%T)
  std::vector<std::string> sbatch;     // passed to every sbatch (e.g. --partition=x, --time=1:00:00)
  bool wait = false;                   // block until the merge ends; exit as a local sweep would
  bool dry_run = false;                // write the job scripts, print the sbatch commands, submit nothing
  std::vector<std::string> job_setup;  // lines run first in every job script (module load ..., source ...)
  std::string job_prefix;              // words before the refshape command (apptainer exec IMAGE)
  // Progress on a non-terminal: a line every this many seconds, or every tenth of the runs,
  // whichever comes first (a failed or diverged run always gets its own line).
  double progress_seconds = 30.0;
  // How a run is started (local sweep and shards). "fork": this process, having loaded what every
  // point shares (the robot: sim/robot_cache.h), forks a child per point that calls `run_point`
  // with the point (its scenario file, its run folder and the argv the exec runner would pass,
  // {EXE, "run", POINT.yaml, "--out", DIR}) and _exits with what it returns: no process start-up
  // and no model loading per run, the same exit codes, log, process group, timeouts and signals
  // (child_process.h). "exec": a fresh `EXE run ...` process per point (posix_spawn), isolation by
  // exec. Fork needs `run_point` (the cli sets it to RunPointInThisProcess, the library's run of a
  // point, sweep_launch.h; a test, a stand-in); without it the exec runner is used.
  std::string runner = "fork";  // fork | exec
  PointRunner run_point;
};

constexpr int kSweepExitOk = 0;
constexpr int kSweepExitRunsFailed = 1;  // some run failed or diverged (the others completed)
constexpr int kSweepExitInterrupted = 130;

// "I/N" -> {I, N} with 0 <= I < N; throws io::InputError naming --shard otherwise.
std::pair<std::size_t, std::size_t> ParseShard(const std::string& text);

// The proof that `dir` is a sweep folder refshape wrote: a sweep.resolved.yaml of refshape's (or
// only the lock of a sweep stopped before writing it) and nothing but the sweep's own entries
// (sweep.resolved.yaml, .sweep.lock, points/, runs/, summary.csv, timing.csv, plan.csv,
// unfinished.txt, shards/, slurm/). "" or why not (io::OutputRequest).
std::string SweepFolderOwnership(const std::filesystem::path& dir);
// What a sweep's --out must be (io::CheckOutput): new, empty or a sweep folder; written in place.
io::OutputRequest SweepFolderOutput(std::vector<std::filesystem::path> inputs = {});

// Throws refshape::io::InputError for bad input (nothing has been run then); otherwise returns 0
// when every run completed ok, 1 if any run failed or diverged, 130 if interrupted.
int RunSweep(const SweepOptions& options);

}  // namespace refshape::experiments
