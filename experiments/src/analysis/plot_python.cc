#include "refshape/experiments/analysis/plot_python.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdlib>

#include "refshape/sim/scenario.h"

extern char** environ;

namespace refshape::experiments {

namespace {

// posix_spawnp of argv; `quiet` sends stdout and stderr to /dev/null. The exit status, or -1.
int Spawn(const std::vector<std::string>& argv, bool quiet) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

std::string FindPlotPython(std::string* tried) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("REFSHAPE_PYTHON"); env && *env) {
    candidates.push_back(env);
  } else {
    candidates = {"/usr/bin/python3", "python3"};
  }
  std::string names;
  for (const std::string& py : candidates) {
    if (Spawn({py, "-c", "import matplotlib"}, true) == 0) return py;
    names += (names.empty() ? "" : ", ") + py;
  }
  if (tried) *tried = std::getenv("REFSHAPE_PYTHON") ? names + " (from REFSHAPE_PYTHON)" : names;
  return {};
}

std::string MissingMatplotlibMessage(const std::string& tried) {
  return "no python3 with matplotlib (tried " + tried +
         "): install python3-matplotlib (Debian: apt-get install python3-matplotlib, or run "
         "scripts/setup.sh), or set REFSHAPE_PYTHON to a python3 that has matplotlib";
}

std::filesystem::path PlotScript(const std::string& name) { return sim::DataDir() / "scripts" / name; }

int RunPython(const std::string& python, const std::filesystem::path& script,
              const std::vector<std::string>& args) {
  std::vector<std::string> argv = {python, script.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return Spawn(argv, false);
}

}  // namespace refshape::experiments
