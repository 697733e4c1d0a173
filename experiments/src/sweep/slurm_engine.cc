#include "refshape/experiments/sweep/slurm_engine.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "refshape/experiments/sweep/child_process.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"

namespace refshape::experiments {
namespace fs = std::filesystem;
using io::InputError;

namespace {

constexpr std::size_t kPointsPerTask = 10;  // the default chunk (each task pays ~0.5 s of Slurm)
constexpr std::size_t kMaxDefaultTasks = 1000;

std::string ReadAll(const fs::path& file) { return io::ReadFileIfReadable(file).value_or(std::string()); }

}  // namespace

// `name` on PATH (ChildProcess does not search it), or "".
std::string FindProgramOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');) {
    const fs::path p = fs::path(d.empty() ? "." : d) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return {};
}

namespace {

std::string FindProgram(const std::string& name) { return FindProgramOnPath(name); }

struct ToolResult {
  ChildExit exit;
  std::string output;  // stdout and stderr
  bool interrupted = false;
};

// Runs a Slurm client command to its end (its output into `log`); on SIGINT/SIGTERM of refshape it
// is stopped (the jobs it submitted go on).
ToolResult RunTool(std::vector<std::string> argv, const fs::path& log) {
  const std::string program = FindProgram(argv[0]);
  if (program.empty())
    throw InputError({argv[0], 0}, "is not on PATH; allowed: --engine slurm on a host with "
                                   "Slurm's client commands (sbatch, squeue)");
  argv[0] = program;
  ChildProcess child(argv, log);
  ToolResult r;
  for (;;) {
    if (std::optional<ChildExit> e = child.Poll()) {
      r.exit = *e;
      break;
    }
    if (io::StopRequested() && !r.interrupted) {
      r.interrupted = true;
      child.Signal(SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.output = ReadAll(log);
  return r;
}

std::string LastLineOf(const std::string& text) {
  std::istringstream in(text);
  std::string last;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) last = line;
  return last;
}

// The job id sbatch --parsable printed ("123" or "123;cluster"), or "".
std::string JobId(const std::string& output) {
  std::istringstream in(output);
  std::string id;
  for (std::string line; std::getline(in, line);) {
    const std::string head = line.substr(0, line.find(';'));
    if (!head.empty() && head.find_first_not_of("0123456789") == std::string::npos) id = head;
  }
  return id;
}

std::string ShellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string Submit(std::vector<std::string> argv, const fs::path& log, const char* what) {
  const ToolResult r = RunTool(std::move(argv), log);
  const std::string id = JobId(r.output);
  if (r.exit.signaled || r.exit.code != 0 || id.empty())
    throw std::runtime_error(std::string("sbatch of the ") + what + " failed (" + r.exit.Describe() +
                             "): " + LastLineOf(r.output) + " (all in " + log.string() + ")");
  return id;
}

}  // namespace

void CheckScaleOutOptions(const SweepOptions& o) {
  if (o.engine != "local" && o.engine != "slurm")
    throw InputError({"--engine", 0}, "argument '--engine'", o.engine, "is not an engine",
                     "local (this machine) or slurm (a job array)");
  // An option of the Slurm engine without it: the option is what is wrong, not the default engine.
  if (o.engine != "slurm") {
    const std::pair<const char*, std::string> slurm_only[] = {
        {"--tasks", o.tasks > 0 ? std::to_string(o.tasks) : ""},
        {"--throttle", o.throttle > 0 ? std::to_string(o.throttle) : ""},
        {"--sbatch", o.sbatch.empty() ? "" : o.sbatch.front()},
        {"--wait", o.wait ? "given" : ""},
        {"--dry-run", o.dry_run ? "given" : ""},
        {"--job-setup", o.job_setup.empty() ? "" : o.job_setup.front()},
        {"--job-prefix", o.job_prefix}};
    for (const auto& [name, value] : slurm_only)
      if (!value.empty())
        throw InputError({name, 0}, std::string("argument '") + name + "'", value,
                         "needs --engine slurm (it is an option of the Slurm engine)",
                         std::string(name) + " together with --engine slurm");
  }
  for (const std::string& line : o.job_setup)
    if (line.find_first_of("\n\r") != std::string::npos || line.find('\0') != std::string::npos ||
        line.find_first_not_of(" \t") == std::string::npos)
      throw InputError({"--job-setup", 0}, "argument '--job-setup'", line,
                       "is not one non-empty line",
                       "one shell line, e.g. 'module load gcc/12' (repeat the option for more)");
  if (o.job_prefix.find_first_of("\n\r") != std::string::npos || o.job_prefix.find('\0') != std::string::npos)
    throw InputError({"--job-prefix", 0}, "argument '--job-prefix'", o.job_prefix,
                     "is not one line", "words put before the command, e.g. 'apptainer exec /shared/refshape.sif'");
  if (o.tasks < 0)
    throw InputError({"--tasks", 0}, "argument '--tasks'", std::to_string(o.tasks),
                     "is out of range", "a whole number >= 1 (0 = one task per 10 points)");
  if (o.throttle < 0)
    throw InputError({"--throttle", 0}, "argument '--throttle'", std::to_string(o.throttle),
                     "is out of range", "a whole number >= 1 (0 = no limit)");
  if (o.engine == "slurm" && o.action != SweepAction::kRun)
    throw InputError({"--engine", 0}, "argument '--engine'", "slurm",
                     "cannot be combined with --plan, --shard or --merge (it runs them itself)",
                     "--engine slurm alone, or one of them on the local engine");
  if (o.engine == "slurm" && !o.dry_run)
    for (const char* tool : {"sbatch", "squeue"})
      if (FindProgram(tool).empty())
        throw InputError({"--engine", 0}, "argument '--engine'", "slurm",
                         std::string("needs Slurm's ") + tool + ", which is not on PATH",
                         "--engine slurm on a host with Slurm's client commands, or --engine local");
  if (o.dry_run && o.wait)
    throw InputError({"--wait", 0}, "argument '--wait'", "given", "cannot be combined with --dry-run (nothing is submitted)",
                     "--dry-run alone, or --wait without it");
}

void CheckNoActiveSlurmJobs(const fs::path& dir) {
  const fs::path jobs = dir / "slurm" / "jobs.txt";
  std::istringstream in(io::ReadFileIfReadable(jobs).value_or(std::string()));
  std::vector<std::string> active;
  for (std::string kind, id; in >> kind >> id;) {
    // Without accounting, squeue is what knows a job: an unknown id (ended and purged) is an error
    // there, an ended one lists nothing in the default states (pending, running, ...).
    const ToolResult r =
        RunTool({"squeue", "-h", "-o", "%i %T", "-j", id}, dir / "slurm" / "squeue.log");
    if (!r.exit.signaled && r.exit.code == 0 && !LastLineOf(r.output).empty())
      active.push_back(kind + " " + id);
  }
  if (!active.empty()) {
    std::string list;
    for (const std::string& a : active) list += (list.empty() ? "" : ", ") + a;
    throw InputError({dir.string(), 0},
                     "has Slurm jobs of its last submission still pending or running (" + list +
                         "); allowed: wait for them to end (squeue), or scancel them, then run "
                         "the same command again");
  }
}

int SubmitSweepToSlurm(const SweepOptions& o, const fs::path& dir_in,
                       const fs::path& sweep_file, const std::string& exe,
                       std::size_t unfinished, int submission) {
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  const fs::path slurm = dir / "slurm";
  fs::create_directories(slurm);
  const std::size_t tasks =
      o.tasks > 0 ? std::min<std::size_t>(static_cast<std::size_t>(o.tasks), unfinished)
                  : std::min(kMaxDefaultTasks, (unfinished + kPointsPerTask - 1) / kPointsPerTask);
  const std::string common = ShellQuoted(fs::absolute(exe).string()) + " sweep " +
                             ShellQuoted(sweep_file.string()) + " --out " +
                             ShellQuoted(dir.string()) + (o.yes ? " --yes" : "");
  // The user's environment lines first (module load, source venv/bin/activate, ...), then the
  // command, behind the user's prefix (apptainer exec IMAGE, srun, ...), as written.
  std::string setup;
  for (const std::string& line : o.job_setup) setup += line + "\n";
  if (!setup.empty()) setup = "# --job-setup\n" + setup;
  const std::string prefix = o.job_prefix.empty() ? std::string() : o.job_prefix + " ";
  const std::string sub = std::to_string(submission);
  io::WriteFileAtomically(
      slurm / "shard.sh",
      "#!/bin/sh\n"
      "# Task I of the array runs shard I of " + std::to_string(tasks) +
          " of DIR/submissions/" + sub + ".txt (written by `refshape sweep --engine slurm`).\n" +
          setup + "exec " + prefix + common + " --shard \"$SLURM_ARRAY_TASK_ID/" +
          std::to_string(tasks) + "\" --submission " + sub +
          " --jobs \"${SLURM_CPUS_PER_TASK:-1}\"\n");
  io::WriteFileAtomically(slurm / "merge.sh",
                          "#!/bin/sh\n"
                          "# After every task of the array has ended: summary.csv, unfinished.txt.\n" +
                              setup + "exec " + prefix + common + " --merge\n");

  std::string array = "--array=0-" + std::to_string(tasks - 1);
  if (o.throttle > 0) {
    array += '%';  // (not "%" + string: GCC 12's -Wrestrict misfires on it)
    array += std::to_string(o.throttle);
  }
  std::vector<std::string> shard_argv = {"sbatch", "--parsable", "--job-name=refshape-shard", array,
                                         "--output=" + (slurm / "shard-%A_%a.out").string()};
  shard_argv.insert(shard_argv.end(), o.sbatch.begin(), o.sbatch.end());  // the user's win
  shard_argv.push_back((slurm / "shard.sh").string());
  if (o.dry_run) {
    std::vector<std::string> merge_argv = {"sbatch", "--parsable", "--job-name=refshape-merge",
                                           "--dependency=afterany:ARRAY_JOB_ID",
                                           "--output=" + (slurm / "merge-%j.out").string()};
    merge_argv.insert(merge_argv.end(), o.sbatch.begin(), o.sbatch.end());
    merge_argv.push_back((slurm / "merge.sh").string());
    auto line = [](const std::vector<std::string>& argv) {
      std::string text;
      for (const std::string& a : argv)
        text += (text.empty() ? "" : " ") +
                (a.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_=./:,%+@") ==
                         std::string::npos
                     ? a
                     : ShellQuoted(a));
      return text;
    };
    std::fprintf(stderr,
                 "refshape sweep --dry-run: %zu unfinished points (submission %s) as %zu array tasks; "
                 "wrote %s and %s; would run:\n",
                 unfinished, sub.c_str(), tasks, (slurm / "shard.sh").c_str(), (slurm / "merge.sh").c_str());
    std::printf("%s\n%s\n", line(shard_argv).c_str(), line(merge_argv).c_str());
    std::fflush(stdout);
    return kSweepExitOk;
  }
  const std::string array_id = Submit(shard_argv, slurm / "sbatch.log", "array");
  io::WriteFileAtomically(slurm / "jobs.txt", "array " + array_id + "\n");

  std::vector<std::string> merge_argv = {"sbatch", "--parsable", "--job-name=refshape-merge",
                                         "--dependency=afterany:" + array_id,
                                         "--output=" + (slurm / "merge-%j.out").string()};
  if (o.wait) merge_argv.push_back("--wait");
  merge_argv.insert(merge_argv.end(), o.sbatch.begin(), o.sbatch.end());
  merge_argv.push_back((slurm / "merge.sh").string());
  std::fprintf(stderr,
               "refshape sweep: %zu unfinished points as Slurm array %s (%zu tasks%s) -> %s\n",
               unfinished, array_id.c_str(), tasks,
               o.throttle > 0 ? (", at most " + std::to_string(o.throttle) + " at once").c_str() : "",
               dir.c_str());
  if (!o.wait) {
    const std::string merge_id = Submit(merge_argv, slurm / "sbatch.log", "merge");
    io::WriteFileAtomically(slurm / "jobs.txt", "array " + array_id + "\nmerge " + merge_id + "\n");
    std::fprintf(stderr,
                 "refshape sweep: merge job %s runs when the array has ended and writes %s; run "
                 "the same command again then to submit what is still missing\n",
                 merge_id.c_str(), (dir / "summary.csv").c_str());
    return kSweepExitOk;
  }
  // sbatch --wait: the merge's exit code once it has ended (and with it the whole array).
  const ToolResult r = RunTool(merge_argv, slurm / "sbatch.log");
  const std::string merge_id = JobId(r.output);
  if (!merge_id.empty())
    io::WriteFileAtomically(slurm / "jobs.txt", "array " + array_id + "\nmerge " + merge_id + "\n");
  if (r.interrupted) {
    std::fprintf(stderr, "refshape sweep: interrupted; the jobs go on (array %s, merge %s)\n",
                 array_id.c_str(), merge_id.c_str());
    return kSweepExitInterrupted;
  }
  if (merge_id.empty())
    throw std::runtime_error("sbatch of the merge failed (" + r.exit.Describe() +
                             "): " + LastLineOf(r.output) + " (all in " +
                             (slurm / "sbatch.log").string() + ")");
  // The merge's report (counts, failed points, what is missing), as a local sweep prints it.
  std::fputs(ReadAll(slurm / ("merge-" + merge_id + ".out")).c_str(), stderr);
  if (r.exit.signaled) return kSweepExitRunsFailed;
  return r.exit.code == kSweepExitOk ? kSweepExitOk : kSweepExitRunsFailed;
}

}  // namespace refshape::experiments
