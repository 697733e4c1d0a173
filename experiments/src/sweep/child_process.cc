#include "refshape/experiments/sweep/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "refshape/io/file_read.h"
#include "refshape/io/stop_signal.h"

extern char** environ;

namespace refshape::experiments {

std::string SignalName(int signal) {
  const char* abbrev = ::sigabbrev_np(signal);  // "SEGV" (glibc >= 2.32)
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal);
}

std::string ChildExit::Describe() const {
  if (!signaled) return "exit code " + std::to_string(code);
  const char* text = ::strsignal(code);
  return "signal " + SignalName(code) + (text ? std::string(" (") + text + ")" : std::string());
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error(log.string() + ": cannot be written (" + std::strerror(errno) + ")");
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_init(&attr);
  // dup2 clears close-on-exec on the copies; stdin reads nothing.
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fd, STDERR_FILENO);
  // Own process group; default signal dispositions and an empty mask whatever the sweep installed.
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setflags(&attr,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int rc = ::posix_spawn(&pid_, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(fd);
  if (rc != 0) {
    pid_ = -1;
    throw std::runtime_error(argv[0] + ": cannot be started (" + std::strerror(rc) + ")");
  }
}

ChildProcess::ChildProcess(const std::function<int()>& body, const std::filesystem::path& log) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error(log.string() + ": cannot be written (" + std::strerror(errno) + ")");
  // What the parent has buffered is written once, by the parent, not again by the child.
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  // Every signal is blocked across the fork: one sent to the new child before it has reset its
  // dispositions would otherwise run the parent's handler there (a stop request that
  // ResetStopStateAfterFork then erases: the run would go on to its end). Blocked, it stays
  // pending until the child unblocks with default dispositions, and then acts as it would on a
  // fresh process; the parent's own signals wait until it restores its mask.
  sigset_t all, parent_mask;
  sigfillset(&all);
  ::pthread_sigmask(SIG_SETMASK, &all, &parent_mask);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::pthread_sigmask(SIG_SETMASK, &parent_mask, nullptr);
    ::close(fd);
    throw std::runtime_error(std::string("fork failed (") + std::strerror(err) + ")");
  }
  if (pid == 0) {
    ::setpgid(0, 0);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    for (int sig = 1; sig < NSIG; ++sig)
      if (sig != SIGKILL && sig != SIGSTOP) ::sigaction(sig, &dfl, nullptr);
    io::ResetStopStateAfterFork();
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) {
      ::dup2(null, STDIN_FILENO);
      if (null != STDIN_FILENO) ::close(null);
    }
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::close(fd);
    std::clearerr(stdin);
    int rc = 1;
    try {
      rc = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "refshape: failed: %s\n", e.what());
    } catch (...) {
      std::fprintf(stderr, "refshape: failed: unknown error\n");
    }
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    ::_exit(rc & 0xff);
  }
  ::pthread_sigmask(SIG_SETMASK, &parent_mask, nullptr);
  // Also here: the parent may signal the group before the child has run setpgid.
  ::setpgid(pid, pid);
  ::close(fd);
  pid_ = pid;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !reaped_) {
    Signal(SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

std::optional<ChildExit> ChildProcess::Poll() {
  if (reaped_ || pid_ <= 0) return std::nullopt;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r != pid_) return std::nullopt;
  reaped_ = true;
  ChildExit e;
  if (WIFSIGNALED(status)) {
    e.signaled = true;
    e.code = WTERMSIG(status);
  } else {
    e.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return e;
}

void ChildProcess::Signal(int signal) {
  if (pid_ <= 0 || reaped_) return;
  // The group may already be gone (or not yet formed): fall back to the process itself.
  if (::kill(-pid_, signal) != 0) ::kill(pid_, signal);
}

std::string LastLine(const std::filesystem::path& file) {
  const std::string tail = io::ReadFileTail(file, 4096);
  std::size_t end = tail.size();
  while (end > 0 && std::isspace(static_cast<unsigned char>(tail[end - 1]))) --end;
  const std::size_t newline = end > 0 ? tail.rfind('\n', end - 1) : std::string::npos;
  const std::size_t begin = newline == std::string::npos ? 0 : newline + 1;
  return tail.substr(begin, end - begin);
}

}  // namespace refshape::experiments
