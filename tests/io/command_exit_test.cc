// io/command_exit.h: the exit code and the one stderr line of what a command throws, the rule that
// refshape's main and each run a sweep forks share (README.md "Exit codes").
#include "refshape/io/command_exit.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/temporary.h"

namespace refshape::io {
namespace {

int ExitOf(const std::function<int()>& command, std::string* err) {
  ::testing::internal::CaptureStderr();
  const int rc = ExitCodeOfCommand(command);
  *err = ::testing::internal::GetCapturedStderr();
  return rc;
}

TEST(CommandExit, WhatTheCommandReturnsSaysNothing) {
  std::string err;
  EXPECT_EQ(ExitOf([] { return 0; }, &err), 0);
  EXPECT_EQ(ExitOf([] { return 1; }, &err), 1);  // a diverged run: its own report said why
  EXPECT_EQ(err, "");
}

TEST(CommandExit, BadInputIsExitTwoWithOneLine) {
  std::string err;
  EXPECT_EQ(ExitOf([]() -> int { throw InputError({"s.yaml", 3}, "key 'k'", "-1", "is out of range", "> 0"); }, &err),
            kExitBadInput);
  EXPECT_EQ(err.rfind("refshape: error: s.yaml", 0), 0u) << err;
  EXPECT_NE(err.find("-1"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST(CommandExit, AnythingElseThrownIsExitOne) {
  std::string err;
  EXPECT_EQ(ExitOf([]() -> int { throw std::runtime_error("out.csv: write failed: No space left on device (disk full?)"); }, &err),
            kExitRunFailed);
  EXPECT_EQ(err, "refshape: failed: out.csv: write failed: No space left on device (disk full?)\n");
  EXPECT_EQ(ExitOf([]() -> int { throw 42; }, &err), kExitRunFailed);
  EXPECT_EQ(err, "refshape: failed: unknown error\n");
}

TEST(CommandExit, AStopIsOneHundredTwentyEightPlusTheSignalWithItsTemporariesRemoved) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "refshape_command_exit_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path tmp = dir / TemporaryName("result.csv", "tmp");
  std::string err;
  const int rc = ExitOf(
      [&]() -> int {
        // Registered and not removed on the way out (its owner outlives the command): the exit
        // removes it.
        static std::optional<ScopedTemporary> held;
        held.emplace(tmp);
        std::ofstream(tmp) << "half";
        throw Interrupted{SIGTERM};
      },
      &err);
  EXPECT_EQ(rc, 143);
  EXPECT_EQ(err, "refshape: interrupted by SIGTERM; nothing half-written is left\n");
  EXPECT_FALSE(std::filesystem::exists(tmp));
  EXPECT_EQ(ExitOf([]() -> int { throw Interrupted{SIGINT}; }, &err), 130);
  EXPECT_EQ(err, "refshape: interrupted by SIGINT; nothing half-written is left\n");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace refshape::io
