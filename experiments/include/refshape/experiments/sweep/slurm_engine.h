// `refshape sweep SWEEP.yaml --out DIR --engine slurm [--tasks N] [--throttle T] [--sbatch ARG]...
// [--wait]`: the sweep's unfinished points as one Slurm job array plus a merge job.
//
//   DIR/slurm/shard.sh   array task I runs `EXE sweep SWEEP --out DIR --shard I/N --submission K
//                        --jobs $SLURM_CPUS_PER_TASK` (absolute paths: sbatch runs a spooled copy
//                        of the script, so nothing may be found relative to it); K is the
//                        submission the plan just made, so a merge or a --plan while tasks wait
//                        in the queue changes no task's points. The user's --job-setup lines come
//                        first, --job-prefix goes before the command (both scripts).
//   DIR/slurm/merge.sh   `EXE sweep SWEEP --out DIR --merge`, submitted with
//                        --dependency=afterany:<array>: it runs when every task has ended, however
//                        it ended, and is then the only writer of summary.csv
//   DIR/slurm/jobs.txt   the ids of the last submission (array, merge)
//   DIR/slurm/shard-<array>_<task>.out, merge-<job>.out   the jobs' output
//
// Before submitting, the plan is made (sweep_engine.h --plan): complete folders are verified and
// kept, so running the same command again submits only the points without a result; it is refused
// while a job of the last submission is still pending or running (squeue). N = --tasks, or one
// task per 10 unfinished points, at most 1000 (many clusters keep MaxArraySize = 1001); never more
// tasks than points. A task's exit is 0 when each of its runs has a result (a diverged run is a
// result), 1 when a run failed (Slurm shows the task FAILED; the merge names the point).
// --wait blocks until the merge has ended and returns its exit code, as a local sweep would: 0 if
// every point is ok, 1 otherwise (130 if interrupted; the jobs go on).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "refshape/experiments/sweep/sweep_engine.h"

namespace refshape::experiments {

// The scale-out options together: throws io::InputError for a combination that means nothing
// (--tasks without --engine slurm, --engine slurm with --shard, an unknown engine, ...).
void CheckScaleOutOptions(const SweepOptions& o);

// Throws io::InputError if a job of DIR's last submission is still pending or running.
void CheckNoActiveSlurmJobs(const std::filesystem::path& dir);

// Writes the scripts and submits the array of `unfinished` points of submission `submission`
// (DIR/submissions/K.txt) and the merge; the exit code of RunSweep (0 once submitted
// without --wait). With --dry-run: writes the scripts, prints the sbatch commands, submits nothing.
int SubmitSweepToSlurm(const SweepOptions& o, const std::filesystem::path& dir,
                       const std::filesystem::path& sweep_file, const std::string& exe,
                       std::size_t unfinished, int submission);

// `name` on PATH, or "".
std::string FindProgramOnPath(const std::string& name);

}  // namespace refshape::experiments
