// ChildProcess: one child started with posix_spawn (or forked, see the second constructor) in its own process group (so a terminal's Ctrl-C
// reaches only the sweep, and terminating a run also reaches anything the run started), with stdout
// and stderr appended to a log file. The caller polls it; nothing here blocks or throws after
// Spawn.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace refshape::experiments {

struct ChildExit {
  bool signaled = false;
  int code = 0;  // exit status, or the signal number when `signaled`
  // "exit code 3" / "signal SIGSEGV (Segmentation fault)"
  std::string Describe() const;
};

class ChildProcess {
 public:
  // Starts argv[0] with `argv` (argv[0] is the executable path) and the current environment;
  // stdout and stderr go to `log` (created or truncated). Open descriptors marked close-on-exec are
  // not inherited. Throws std::runtime_error if the process cannot be started.
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log);
  // Forks (no exec) a child that calls `body` and _exits with what it returns (1 if it throws;
  // a crash is the child's signal): the sweep's fork runner, which shares what the parent has
  // already loaded instead of paying process start-up per run. The child is set up as the spawned
  // one is: its own process group, stdin /dev/null, stdout and stderr to `log`, an empty signal
  // mask and default dispositions, and io::ResetStopStateAfterFork (the parent's temporaries and
  // children are not its own). It never returns into the caller's stack and runs no atexit
  // handler or static destructor (_exit after flushing stdio and the iostreams). Descriptors are
  // inherited as they are (a FolderLock's on purpose: folder_lock.h). Throws std::runtime_error if
  // the log cannot be opened or fork fails.
  ChildProcess(const std::function<int()>& body, const std::filesystem::path& log);
  ~ChildProcess();  // kills (SIGKILL) and reaps a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  // Non-blocking: the exit once the child has ended (reaped), otherwise nullopt.
  std::optional<ChildExit> Poll();
  // Sends `signal` to the child's process group.
  void Signal(int signal);

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
};

// The last non-empty line of a text file (at most its last 4 KiB are read); "" if none.
std::string LastLine(const std::filesystem::path& file);

// "SIGSEGV" etc.; "signal N" for one without a name here.
std::string SignalName(int signal);

}  // namespace refshape::experiments
