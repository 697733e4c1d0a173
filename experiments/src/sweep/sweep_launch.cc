#include "refshape/experiments/sweep/sweep_launch.h"

#include <cstdio>
#include <utility>

#include "refshape/io/command_exit.h"
#include "refshape/io/stop_signal.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/sim/run_point.h"
#include "refshape/sim/scenario.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

PointRunner RunPointInThisProcess(std::string tool_version, std::string git_revision) {
  return [tool_version = std::move(tool_version), git_revision = std::move(git_revision)](const PointRun& p) {
    return io::ExitCodeOfCommand([&] {
      // As `refshape run` in a process of its own: a stop signal unwinds the run, removing its
      // temporaries; a second one exits at once.
      io::StopSignalGuard stop_signals;
      const sim::Scenario scenario = sim::LoadScenario(p.scenario);
      sim::RunPointOptions options;
      options.info.tool_version = tool_version;
      options.info.git_revision = git_revision;
      for (std::size_t k = 0; k < p.argv.size(); ++k) options.info.command_line += (k ? " " : "") + p.argv[k];
      options.inputs = {p.scenario};
      return sim::RunPointExitCode(sim::RunPoint(scenario, p.out, options));
    });
  };
}

std::unique_ptr<ChildProcess> StartPointRun(const PointRun& run, const fs::path& log,
                                            const PointRunner* fork_runner) {
  if (fork_runner) return std::make_unique<ChildProcess>([&] { return (*fork_runner)(run); }, log);
  return std::make_unique<ChildProcess>(run.argv, log);
}

EndedRun ClassifyEndedRun(const fs::path& run, bool folder, const fs::path& log, const RunEnd& end,
                          const std::string& name, bool tty) {
  EndedRun r;
  const std::string damage = folder ? run_folder::VerifyRunFolder(run) : std::string();
  if (folder && !damage.empty()) {
    r.status = "failed: its run folder is not intact: " + damage;  // redone on resume
  } else if (folder) {
    try {
      r.metrics = ReadFlatMetrics(run / "metrics.json");
      r.status = r.metrics.status;
      if (r.status.empty()) r.status = "failed: metrics.json has no status";
      // A folder that verifies is the run's complete result (manifest.json is written last): a
      // signal that came after it (the sweep's own SIGTERM on Ctrl-C or a timeout, while the run
      // was exiting) does not undo it, and resume keeps it too. Only a non-zero exit the run chose
      // itself, unasked, makes an "ok" folder a failure.
      if (r.status == "ok" && !end.exit.signaled && end.exit.code != 0 && !end.stopped_by_sweep)
        r.status = "failed: " + end.exit.Describe() + " after writing its run folder";
      else if (end.exit.signaled && !end.stopped_by_sweep)
        std::fprintf(stderr,
                     "%srefshape sweep: run %s ended by %s after writing a complete run folder; "
                     "its result is kept\n",
                     tty ? "\r\033[K" : "", name.c_str(), end.exit.Describe().c_str());
    } catch (const std::exception& e) {
      r.metrics = {};
      r.status = std::string("failed: ") + e.what();
    }
  } else {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", end.timeout);
    std::string reason = end.timed_out ? std::string("timeout after ") + limit + " s" : end.exit.Describe();
    if (!end.exit.signaled && end.exit.code == 0) reason += " without writing its run folder";
    const std::string last = LastLine(log);
    r.status = "failed: " + reason + (last.empty() ? "" : ": " + last);
  }
  return r;
}

}  // namespace refshape::experiments
