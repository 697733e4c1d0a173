// Launch (sweep_engine.h): how the run of one point is started and what its end means. Each point
// runs as a child process, so a crash of one run never takes the sweep down: forked from the sweep
// (the fork runner: the child calls the library's one run of a point, sim/run_point.h, no exec), or
// a new `EXE run POINT.yaml --out RUN` process (the exec runner); either way in its own process
// group with its output in its log (child_process.h).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "refshape/experiments/sweep/child_process.h"
#include "refshape/experiments/sweep/run_summary.h"

namespace refshape::experiments {

// A point's run: its resolved scenario file, its run folder, and the command line that runs it as a
// process of its own (`EXE run POINT.yaml --out RUN`: what the exec runner starts, and what the
// forked child records in manifest.json as its command line).
struct PointRun {
  std::filesystem::path scenario;
  std::filesystem::path out;
  std::vector<std::string> argv;
};

// What a forked child does with a point: returns its exit code (0 ok, 1 failed or diverged, 2 bad
// input, 130 / 143 stopped); a crash is the child's signal.
using PointRunner = std::function<int(const PointRun&)>;

// The fork runner's child for refshape's own points: the point's scenario loaded and run into its
// folder by sim::RunPoint, with the exit codes and stderr lines of refshape's main
// (io/command_exit.h) and SIGINT / SIGTERM handled as `refshape run` handles them. The run
// folder's manifest records `tool_version` and `git_revision` (the executable's own).
PointRunner RunPointInThisProcess(std::string tool_version, std::string git_revision);

// Starts the point's run, its stdout and stderr to `log`: forked and calling `fork_runner` if one
// is given, else spawned from `run.argv`. Throws std::runtime_error if it cannot be started.
std::unique_ptr<ChildProcess> StartPointRun(const PointRun& run, const std::filesystem::path& log,
                                            const PointRunner* fork_runner);

// What a run's end means, from what it left: its folder (which must verify), its exit, its log.
struct EndedRun {
  std::string status;   // ok, diverged: ..., failed: ...
  FlatMetrics metrics;  // when its folder verifies and its metrics read
};
struct RunEnd {
  ChildExit exit;
  bool timed_out = false;         // the sweep stopped it over the per-run limit
  bool stopped_by_sweep = false;  // the sweep sent it SIGTERM (an interrupt or the limit)
  double timeout = 0.0;           // the per-run limit [s], for the message
};
// `run` has a manifest.json in place (`folder`) or not. A folder that verifies is the run's complete
// result whatever signal came after it (then a warning line on stderr naming `name`); only a
// non-zero exit the run chose itself, unasked, makes an "ok" folder a failure.
EndedRun ClassifyEndedRun(const std::filesystem::path& run, bool folder, const std::filesystem::path& log,
                          const RunEnd& end, const std::string& name, bool tty);

}  // namespace refshape::experiments
