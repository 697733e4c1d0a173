#include "refshape/io/stop_signal.h"

#include <unistd.h>

#include "refshape/io/temporary.h"

namespace refshape::io {
namespace {

volatile sig_atomic_t g_stop_signals = 0;  // SIGINT/SIGTERM received while a guard lives
volatile sig_atomic_t g_last_signal = 0;
volatile sig_atomic_t g_exit_on_second = 0;  // the innermost guard's SecondSignal is kExitNow
int g_depth = 0;                             // guards alive (nesting)

extern "C" void OnStopSignal(int signal) {
  g_last_signal = signal;
  g_stop_signals = g_stop_signals + 1;
  if (g_stop_signals >= 2 && g_exit_on_second) {
    detail::EmergencyCleanup();
    ::_exit(128 + signal);
  }
}

}  // namespace

StopSignalGuard::StopSignalGuard(SecondSignal second) {
  old_second_ = g_exit_on_second;
  g_exit_on_second = second == SecondSignal::kExitNow ? 1 : 0;
  outermost_ = g_depth++ == 0;
  if (!outermost_) return;
  g_stop_signals = 0;
  g_last_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a signal cuts the poll sleep short
  ::sigaction(SIGINT, &sa, &old_int_);
  ::sigaction(SIGTERM, &sa, &old_term_);
}

StopSignalGuard::~StopSignalGuard() {
  --g_depth;
  g_exit_on_second = old_second_;
  if (!outermost_) return;
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
  // The request was this guard's: its Interrupted has unwound the work it guarded (or the work
  // finished first). Work that runs after it, in a process that goes on (a test program, a library
  // user), starts without a stale request, as the next outermost guard would make it.
  g_stop_signals = 0;
  g_last_signal = 0;
}

bool StopRequested() noexcept { return g_stop_signals > 0; }
int StopSignalCount() noexcept { return g_stop_signals; }
int LastStopSignal() noexcept { return g_last_signal; }

void ResetStopStateAfterFork() noexcept {
  g_depth = 0;
  g_stop_signals = 0;
  g_last_signal = 0;
  g_exit_on_second = 0;
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  detail::ForgetTemporariesAfterFork();
}

void ThrowInterrupted() { throw Interrupted{g_last_signal != 0 ? static_cast<int>(g_last_signal) : SIGINT}; }

}  // namespace refshape::io
