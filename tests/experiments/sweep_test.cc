// The sweep engine (experiments/sweep/sweep_engine.h) end to end, against the fake `refshape run` of
// fake_runner.cc: summary contents, failing, diverging, crashing and hanging runs, resume, SIGTERM,
// SIGKILL of the sweep itself (and of its runs in the middle of writing) followed by a restart, and
// earlier run folders that were damaged afterwards (detected, reported, run again).
#include "refshape/experiments/sweep/sweep_engine.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/temporary.h"
#include "refshape/run_folder/writer.h"
#include "refshape/experiments/sweep/child_process.h"
#include "refshape/experiments/sweep/folder_lock.h"
#include "refshape/experiments/sweep/run_summary.h"
#include "sweep_test_util.h"

int FakeRunnerMain(int argc, char** argv);  // fake_runner_in_process.cc

namespace refshape::experiments {
namespace {
namespace fs = std::filesystem;
using testing::FreshDir;
using testing::ReadText;
using testing::WriteText;

using Row = std::map<std::string, std::string>;

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

// summary.csv as rows of column -> cell; checks that every row has every column.
std::vector<Row> ReadSummary(const fs::path& file, std::vector<std::string>* header_out = nullptr) {
  std::istringstream in(ReadText(file));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsvLine(line);
  if (header_out) *header_out = header;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsvLine(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    Row r;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) r[header[i]] = cells[i];
    rows.push_back(r);
  }
  return rows;
}

double Num(const std::string& s) { return std::stod(s); }

// Lines of the fake runner's side file equal to `what` (e.g. "done 0003"), or starting with it.
int CountLines(const fs::path& file, const std::string& prefix) {
  std::istringstream in(ReadText(file));
  int n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

bool HasPartials(const fs::path& runs) {
  for (const auto& e : fs::directory_iterator(runs))
    if (e.path().filename().string().find(".partial-") != std::string::npos) return true;
  return false;
}

// Sets the fake runner's environment for one test and restores it after.
class FakeEnv {
 public:
  FakeEnv(const fs::path& log, int sleep_ms, int work = 0, bool ignore_term = false) {
    ::setenv("FAKE_RUN_LOG", log.c_str(), 1);
    ::setenv("FAKE_RUN_SLEEP_MS", std::to_string(sleep_ms).c_str(), 1);
    ::setenv("FAKE_RUN_WORK", std::to_string(work).c_str(), 1);
    ::setenv("FAKE_RUN_IGNORE_TERM", ignore_term ? "1" : "0", 1);
  }
  ~FakeEnv() {
    for (const char* v : {"FAKE_RUN_LOG", "FAKE_RUN_SLEEP_MS", "FAKE_RUN_WORK",
                          "FAKE_RUN_IGNORE_TERM", "FAKE_RUN_WRITE_PAUSE_MS", "FAKE_RUN_CORRUPT",
                          "FAKE_RUN_LINGER_MS", "FAKE_RUN_SILENT_SLEEP_MS", "FAKE_RUN_SEED_METRIC",
                          "FAKE_RUN_FAIL_SEED", "FAKE_RUN_DIVERGE_SEED"})
      ::unsetenv(v);
    std::vector<std::string> holds;  // FAKE_RUN_HOLD_<NAME>
    for (char** e = environ; *e; ++e)
      if (std::string v = *e; v.rfind("FAKE_RUN_HOLD_", 0) == 0)
        holds.push_back(v.substr(0, v.find('=')));
    for (const std::string& v : holds) ::unsetenv(v.c_str());
  }
};

// A guard against a real hang, never what a test measures: each wait ends on an event (a line in
// the fake's log, a process's exit), which a loaded or sanitized host only delays.
constexpr double kGuardSeconds = 120.0;

// Polls `ready` every 5 ms until it holds (true) or `seconds` passed (false).
bool WaitUntilTrue(const std::function<bool()>& ready, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    if (ready()) return true;
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// The CPU seconds (user + system) the process `pid` has used; -1 if it cannot be read.
double CpuSecondsOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return -1.0;
  const std::size_t close = stat.rfind(')');
  if (close == std::string::npos) return -1.0;
  std::istringstream rest(stat.substr(close + 1));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && (rest >> field); ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// Whether the process `pid` still runs (a zombie has ended).
bool ProcessRuns(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!std::getline(in, stat)) return false;
  const std::size_t close = stat.rfind(')');
  return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] != 'Z';
}

std::string RunName(std::size_t i) {
  char name[24];
  std::snprintf(name, sizeof name, "%04zu", i);
  return name;
}

// The pids of the runs that started ("start NAME PID") and have not finished ("done NAME").
std::vector<pid_t> UnfinishedRuns(const fs::path& log) {
  std::istringstream in(ReadText(log));
  std::map<std::string, pid_t> started;
  std::set<std::string> done;
  for (std::string what, name; in >> what >> name;) {
    if (what == "start") {
      long pid = 0;
      in >> pid;
      started[name] = static_cast<pid_t>(pid);
    } else if (what == "done") {
      done.insert(name);
    }
  }
  std::vector<pid_t> out;
  for (const auto& [name, pid] : started)
    if (!done.count(name)) out.push_back(pid);
  return out;
}

// Every point's result exactly once: one summary row per point, in order, ok, with the metric of
// its own point (peak_force_measured = k v, v = 0.1); in runs/ exactly one intact folder and one log per
// point and nothing else (no duplicate, no temporary folder).
void ExpectEveryPointExactlyOnce(const fs::path& out, const std::vector<double>& k) {
  const std::vector<Row> rows = ReadSummary(out / "summary.csv");
  ASSERT_EQ(rows.size(), k.size());
  std::set<std::string> expected;
  for (std::size_t i = 0; i < k.size(); ++i) {
    EXPECT_EQ(rows[i].at("index"), std::to_string(i));
    EXPECT_EQ(rows[i].at("run"), "runs/" + RunName(i));
    EXPECT_EQ(rows[i].at("status"), "ok") << i;
    EXPECT_DOUBLE_EQ(Num(rows[i].at("peak_force_measured")), k[i] * 0.1) << i;
    EXPECT_EQ(run_folder::VerifyRunFolder(out / "runs" / RunName(i)), "") << i;
    expected.insert(RunName(i));
    expected.insert(RunName(i) + ".log");
  }
  std::set<std::string> found;
  for (const auto& e : fs::directory_iterator(out / "runs")) found.insert(e.path().filename().string());
  EXPECT_EQ(found, expected);
}

class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir();
    WriteText(dir_ / "base.yaml", testing::kBaseScenario);
    log_ = dir_ / "invocations.log";
  }
  void TearDown() override { testing::RemoveIfPassed(dir_); }

  // Writes a sweep over strategy.shaper.k (and optionally the contact velocity).
  fs::path SweepFile(const std::string& k_values, const std::string& v_values = "",
                     const std::string& extra = "") {
    std::string text = "base: base.yaml\nset: {record.pose_rate: 0}\n" + extra +
                       "axes:\n  - {key: strategy.shaper.k, values: " + k_values + "}\n";
    if (!v_values.empty())
      text += "  - {key: trajectory.contact_velocity, values: " + v_values + "}\n";
    WriteText(dir_ / "s.yaml", text);
    return dir_ / "s.yaml";
  }

  SweepOptions Options(int jobs = 2) const {
    SweepOptions o;
    o.sweep_file = (dir_ / "s.yaml").string();
    o.out = (dir_ / "out").string();
    o.jobs = jobs;
    o.executable = SWEEP_FAKE_RUNNER;
    o.grace_period = 0.3;
    return o;
  }

  fs::path out() const { return dir_ / "out"; }

  // Starts the sweep as its own process (sweep_driver).
  std::unique_ptr<ChildProcess> StartDriver(int jobs, double grace = 0.3) const {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{SWEEP_DRIVER, (dir_ / "s.yaml").string(), out().string(),
                                 std::to_string(jobs), SWEEP_FAKE_RUNNER, std::to_string(grace)},
        dir_ / "driver.log");
  }

  static std::optional<ChildExit> WaitFor(ChildProcess& p, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      if (std::optional<ChildExit> e = p.Poll()) return e;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return std::nullopt;
  }

  bool WaitForLine(const std::string& prefix, int count, double seconds) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      if (CountLines(log_, prefix) >= count) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  fs::path dir_, log_;
};

TEST_F(SweepTest, TinySweepWritesEveryRunAndACompleteSummary) {
  SweepFile("[5, 10, 20]", "[0.1, 0.3]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);

  std::vector<std::string> header;
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv", &header);
  ASSERT_EQ(rows.size(), 6u);
  // Fixed columns, one per axis, then the flattened numeric metrics (strings left out).
  const std::vector<std::string> expected = {"index",
                                             "run",
                                             "status",
                                             "strategy.shaper.k",
                                             "trajectory.contact_velocity",
                                             "t_detect",
                                             "peak_force_measured",
                                             "peak_force_measured_axis_x",
                                             "peak_force_measured_axis_y",
                                             "peak_force_measured_axis_z",
                                             "disp_3d_from_detect",
                                             "recontacts",
                                             "iso15066.transient_force_limit",
                                             "iso15066.transient_force_margin",
                                             "iso15066.pass"};
  EXPECT_EQ(header, expected);
  const double k[] = {5, 5, 10, 10, 20, 20}, v[] = {0.1, 0.3, 0.1, 0.3, 0.1, 0.3};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    char name[24];
    std::snprintf(name, sizeof name, "%04zu", i);
    EXPECT_EQ(r.at("index"), std::to_string(i));
    EXPECT_EQ(r.at("run"), std::string("runs/") + name);
    EXPECT_EQ(r.at("status"), "ok");
    EXPECT_EQ(Num(r.at("strategy.shaper.k")), k[i]);
    EXPECT_EQ(Num(r.at("trajectory.contact_velocity")), v[i]);
    EXPECT_DOUBLE_EQ(Num(r.at("peak_force_measured")), k[i] * v[i]);  // the fake's metric: read the point
    EXPECT_DOUBLE_EQ(Num(r.at("disp_3d_from_detect")), v[i] / k[i]);
    EXPECT_EQ(Num(r.at("peak_force_measured_axis_x")), k[i]);
    EXPECT_EQ(Num(r.at("peak_force_measured_axis_y")), v[i]);
    EXPECT_EQ(r.at("peak_force_measured_axis_z"), "");  // null
    EXPECT_EQ(r.at("t_detect"), "");
    EXPECT_EQ(r.at("iso15066.pass"), "1");
    EXPECT_TRUE(fs::exists(out() / "runs" / name / "manifest.json"));
    EXPECT_TRUE(fs::exists(out() / "runs" / (std::string(name) + ".log")));
    // The point file is the resolved scenario with the point's values, and is what the run read.
    const std::string point = ReadText(out() / "points" / (std::string(name) + ".yaml"));
    EXPECT_NE(point.find("pose_rate: 0"), std::string::npos);
    EXPECT_EQ(ReadText(out() / "runs" / name / "scenario.resolved.yaml"), point);
  }
  const std::string record = ReadText(out() / "sweep.resolved.yaml");
  EXPECT_NE(
      record.find(
          "\"record.pose_rate=0\", \"strategy.shaper.k=20\", \"trajectory.contact_velocity=0.3\""),
      std::string::npos)
      << record;
  EXPECT_EQ(CountLines(log_, "done"), 6);
  EXPECT_FALSE(HasPartials(out() / "runs"));
}

TEST_F(SweepTest, FailingAndDivergingRunsAreRecordedAndTheOthersComplete) {
  SweepFile("[5, 7, 13, 10]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_EQ(rows[1].at("status"), "failed: exit code 3: fake_runner: boom at k = 7");
  EXPECT_EQ(rows[1].at("peak_force_measured"), "");  // no results: empty cells, same columns
  EXPECT_EQ(rows[2].at("status"), "diverged: fake divergence");
  EXPECT_DOUBLE_EQ(Num(rows[2].at("peak_force_measured")), 1.3);  // a diverged run keeps its metrics
  EXPECT_EQ(rows[3].at("status"), "ok");
  EXPECT_DOUBLE_EQ(Num(rows[3].at("peak_force_measured")), 1.0);
  EXPECT_FALSE(fs::exists(out() / "runs" / "0001"));
  EXPECT_NE(ReadText(out() / "runs" / "0001.log").find("boom"), std::string::npos);
}

TEST_F(SweepTest, ACrashingRunIsRecordedWithItsSignal) {
  SweepFile("[666, 5]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status").rfind("failed: signal SIGSEGV", 0), 0u) << rows[0].at("status");
  EXPECT_NE(rows[0].at("status").find("fake_runner: about to crash"), std::string::npos);
  EXPECT_EQ(rows[1].at("status"), "ok");
  EXPECT_FALSE(HasPartials(out() / "runs"));  // the crashed run's temp folder is cleaned up
}

TEST_F(SweepTest, ARunOverTheTimeoutIsKilledEvenIfItIgnoresSigterm) {
  SweepFile("[999, 5]", "", "timeout: 0.3\n");
  FakeEnv env(log_, 0, 0, /*ignore_term=*/true);
  // The run ignores SIGTERM and never ends by itself: that the sweep returns at all, with the
  // timeout as the run's status, is the SIGKILL after the grace period (no wall-clock bound).
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  for (pid_t pid : UnfinishedRuns(log_)) EXPECT_FALSE(ProcessRuns(pid)) << pid;
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status"), "failed: timeout after 0.3 s: fake_runner: k = 999, v = 0.1");
  EXPECT_EQ(rows[1].at("status"), "ok");
  EXPECT_FALSE(HasPartials(out() / "runs"));
}

// What the library's run of a point is to the fork runner: the fake's main, with the argv exec
// would pass.
int CallFake(const PointRun& point) {
  const std::vector<std::string>& args = point.argv;
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  return FakeRunnerMain(static_cast<int>(args.size()), argv.data());
}

TEST_F(SweepTest, ForkRunnerGivesTheExecRunnersSummaryByteForByte) {
  // ok, failed (exit 3), diverged (exit 1 with a folder), crashed (SIGSEGV), ok; two velocities.
  SweepFile("[5, 7, 13, 666, 10]", "[0.1, 0.3]");
  FakeEnv env(log_, 0);
  SweepOptions exec = Options();
  exec.out = (dir_ / "exec").string();
  exec.runner = "exec";
  exec.run_point = CallFake;  // ignored by the exec runner
  SweepOptions fork = Options();
  fork.out = (dir_ / "fork").string();
  fork.runner = "fork";
  fork.run_point = CallFake;
  ASSERT_EQ(RunSweep(exec), kSweepExitRunsFailed);
  const int exec_starts = CountLines(log_, "start");
  ASSERT_EQ(RunSweep(fork), kSweepExitRunsFailed);
  EXPECT_EQ(CountLines(log_, "start"), 2 * exec_starts);  // every fork point ran the fake
  const std::string summary = ReadText(dir_ / "exec" / "summary.csv");
  ASSERT_FALSE(summary.empty());
  EXPECT_EQ(ReadText(dir_ / "fork" / "summary.csv"), summary);
  const std::vector<Row> rows = ReadSummary(dir_ / "fork" / "summary.csv");
  ASSERT_EQ(rows.size(), 10u);
  EXPECT_EQ(rows[2].at("status"), "failed: exit code 3: fake_runner: boom at k = 7");
  EXPECT_EQ(rows[6].at("status").rfind("failed: signal SIGSEGV", 0), 0u) << rows[6].at("status");
  EXPECT_EQ(rows[9].at("status"), "ok");
  for (const char* name : {"0002.log", "0004.log"})  // the same log, written by the forked child
    EXPECT_EQ(ReadText(dir_ / "fork" / "runs" / name), ReadText(dir_ / "exec" / "runs" / name)) << name;
  EXPECT_EQ(run_folder::VerifyRunFolder(dir_ / "fork" / "runs" / "0000"), "");
  EXPECT_FALSE(HasPartials(dir_ / "fork" / "runs"));
}

TEST_F(SweepTest, ForkRunnerRecordsAChildThatAbortsOrThrowsAndGoesOn) {
  SweepFile("[5, 10, 20]");
  FakeEnv env(log_, 0);
  SweepOptions o = Options();
  o.runner = "fork";
  o.run_point = [](const PointRun& point) -> int {
    const std::vector<std::string>& args = point.argv;
    if (args.at(2).find("0000.yaml") != std::string::npos) std::abort();
    if (args.at(2).find("0001.yaml") != std::string::npos) throw std::runtime_error("thrown in the child");
    return CallFake(point);
  };
  ASSERT_EQ(RunSweep(o), kSweepExitRunsFailed);
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("status").rfind("failed: signal SIGABRT", 0), 0u) << rows[0].at("status");
  EXPECT_EQ(rows[1].at("status"), "failed: exit code 1: refshape: failed: thrown in the child");
  EXPECT_EQ(rows[2].at("status"), "ok");
  EXPECT_DOUBLE_EQ(Num(rows[2].at("peak_force_measured")), 2.0);
  EXPECT_EQ(CountLines(log_, "done"), 1);
}

TEST_F(SweepTest, ForkRunnerKillsAChildOverTheTimeoutEvenIfItIgnoresSigterm) {
  SweepFile("[999, 5]", "", "timeout: 0.3\n");
  FakeEnv env(log_, 0, 0, /*ignore_term=*/true);
  SweepOptions o = Options();
  o.runner = "fork";
  o.run_point = CallFake;
  ASSERT_EQ(RunSweep(o), kSweepExitRunsFailed);  // returns at all: the child was SIGKILLed (above)
  for (pid_t pid : UnfinishedRuns(log_)) EXPECT_FALSE(ProcessRuns(pid)) << pid;
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("status"), "failed: timeout after 0.3 s: fake_runner: k = 999, v = 0.1");
  EXPECT_EQ(rows[1].at("status"), "ok");
  EXPECT_FALSE(HasPartials(out() / "runs"));
}

TEST_F(SweepTest, AnUnknownRunnerIsBadInput) {
  SweepFile("[5]");
  SweepOptions o = Options();
  o.runner = "thread";
  try {
    RunSweep(o);
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'--runner'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out()));
}

std::optional<ChildExit> WaitForChild(ChildProcess& p, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (std::optional<ChildExit> e = p.Poll()) return e;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return std::nullopt;
}

// The forked child starts as a fresh process would: not stopped by the parent's pending stop
// request, without the parent's temporaries (removing "its" registered ones leaves the parent's),
// in its own process group, with its output in the log.
TEST_F(SweepTest, AForkedChildStartsWithoutTheParentsStopStateAndTemporaries) {
  std::optional<io::StopSignalGuard> guard;
  guard.emplace(io::SecondSignal::kCount);
  ASSERT_EQ(::raise(SIGINT), 0);
  ASSERT_TRUE(io::StopRequested());
  const fs::path temp = dir_ / "parent.tmp";
  WriteText(temp, "x");
  io::ScopedTemporary registered(temp);
  ChildProcess child(
      [] {
        io::RemoveRegisteredTemporaries();
        std::printf("to stdout\n");
        std::fprintf(stderr, "to stderr\n");
        return (io::StopRequested() ? 10 : 0) + (::getpgrp() == ::getpid() ? 0 : 20) + 7;
      },
      dir_ / "child.log");
  const std::optional<ChildExit> e = WaitForChild(child, kGuardSeconds);
  ASSERT_TRUE(e);
  EXPECT_FALSE(e->signaled);
  EXPECT_EQ(e->code, 7);
  EXPECT_TRUE(fs::exists(temp));
  // Both streams, each once (stdout is block-buffered into a file: flushed at the child's _exit).
  const std::string log = ReadText(dir_ / "child.log");
  EXPECT_EQ(log.size(), std::string("to stdout\nto stderr\n").size()) << log;
  EXPECT_NE(log.find("to stdout\n"), std::string::npos) << log;
  EXPECT_NE(log.find("to stderr\n"), std::string::npos) << log;
  guard.reset();
  io::StopSignalGuard fresh;  // an outermost guard clears the count: not left to the next tests
  EXPECT_FALSE(io::StopRequested());
}

// A signal sent at once, before the child has had a chance to run (the sweep's stop right after
// it launched a run), is not caught by the parent's handler inherited across the fork (a stop
// request the child would then forget, running its point to the end): SIGTERM's default action
// ends the child. Many times, since the window is at the child's very start.
TEST_F(SweepTest, ASignalRightAfterTheForkEndsTheChildByItsDefaultAction) {
  io::StopSignalGuard guard(io::SecondSignal::kCount);
  for (int i = 0; i < 50; ++i) {
    ChildProcess child(
        [] {
          for (int k = 0; k < 100; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(100));
          return 0;  // 10 s: only if SIGTERM was lost
        },
        dir_ / "child.log");
    child.Signal(SIGTERM);
    const std::optional<ChildExit> e = WaitForChild(child, kGuardSeconds);
    ASSERT_TRUE(e) << i;
    ASSERT_TRUE(e->signaled) << "child " << i << " ran to its end: exit " << e->code;
    ASSERT_EQ(e->code, SIGTERM) << i;
  }
  EXPECT_FALSE(io::StopRequested());  // sent to the children's groups only
}

// The parent's SIGTERM handler (a StopSignalGuard) is not the child's: SIGTERM ends it.
TEST_F(SweepTest, AForkedChildHasDefaultSignalDispositions) {
  io::StopSignalGuard guard(io::SecondSignal::kCount);
  // The child says when it is set up (a signal before that would test the fork, not the child);
  // then it waits far longer than any host needs, and only SIGTERM's default action ends it early.
  ChildProcess child(
      [] {
        std::printf("ready\n");
        std::fflush(stdout);
        for (int i = 0; i < 3000; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        return 0;
      },
      dir_ / "child.log");
  ASSERT_TRUE(
      WaitUntilTrue([&] { return ReadText(dir_ / "child.log") == "ready\n"; }, kGuardSeconds));
  child.Signal(SIGTERM);
  const std::optional<ChildExit> e = WaitForChild(child, kGuardSeconds);
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->signaled);
  EXPECT_EQ(e->code, SIGTERM);
  EXPECT_FALSE(io::StopRequested());  // sent to the child's group only
}

// A forked child shares the sweep's lock (one open file description, folder_lock.h): its exit,
// whatever it did with its own objects, leaves the parent holding it.
TEST_F(SweepTest, AForkedChildsExitLeavesTheSweepsLockHeld) {
  FolderLock lock(dir_);
  ASSERT_TRUE(lock.TryLock());
  ChildProcess child(
      [this] {
        FolderLock other(dir_);
        return other.TryLock() ? 1 : 0;  // excluded, as any other process is
      },
      dir_ / "child.log");
  const std::optional<ChildExit> e = WaitForChild(child, kGuardSeconds);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->Describe(), "exit code 0");
  FolderLock after(dir_);
  EXPECT_FALSE(after.TryLock());
}

TEST_F(SweepTest, ResumeRedoesOnlyWhatIsMissingAndCleansTempFolders) {
  SweepFile("[5, 10, 20, 40]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  ASSERT_EQ(CountLines(log_, "start"), 4);
  // Make it look as if the sweep had stopped during runs 1 and 3: one had not started, the other
  // was being assembled.
  fs::remove_all(out() / "runs" / "0001");
  fs::remove_all(out() / "runs" / "0003");
  fs::create_directories(out() / "runs" / ".0003.partial-12345");
  WriteText(out() / "runs" / ".0003.partial-12345" / "metrics.json", "{");
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 6);
  EXPECT_EQ(CountLines(log_, "start 0000"), 1);
  EXPECT_EQ(CountLines(log_, "start 0001"), 2);
  EXPECT_EQ(CountLines(log_, "start 0003"), 2);
  EXPECT_FALSE(HasPartials(out() / "runs"));
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const Row& r : rows) EXPECT_EQ(r.at("status"), "ok");
  EXPECT_DOUBLE_EQ(Num(rows[3].at("peak_force_measured")), 4.0);
  // A third start has nothing left to do.
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 6);
}

TEST_F(SweepTest, FailedRunsAreRetriedOnResumeButDivergedOnesAreKept) {
  SweepFile("[7, 13]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  EXPECT_EQ(CountLines(log_, "start 0000"), 2);  // failed: no result, tried again
  EXPECT_EQ(CountLines(log_, "start 0001"), 1);  // diverged: a complete run folder
  EXPECT_EQ(ReadSummary(out() / "summary.csv")[1].at("status"), "diverged: fake divergence");
}

TEST_F(SweepTest, ADifferentSweepOnTheSameFolderIsRefused) {
  SweepFile("[5, 10]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  SweepFile("[5, 11]");
  try {
    RunSweep(Options());
    FAIL() << "a different sweep was mixed into the folder";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds a different sweep: point 1 was 'record.pose_rate=0 "
                                         "strategy.shaper.k=10', in this sweep it is "
                                         "'record.pose_rate=0 strategy.shaper.k=11'"),
              std::string::npos)
        << e.what();
  }
  // Same points, but the base scenario was edited after the runs.
  SweepFile("[5, 10]");
  WriteText(dir_ / "base.yaml", "seed: 4\n");
  EXPECT_THROW(RunSweep(Options()), io::InputError);
  EXPECT_EQ(CountLines(log_, "start"), 2);
}

TEST_F(SweepTest, AFolderThatIsNotASweepIsNotWrittenInto) {
  SweepFile("[5]");
  fs::create_directories(out());
  WriteText(out() / "thesis.tex", "precious");
  FakeEnv env(log_, 0);
  try {
    RunSweep(Options());
    FAIL() << "a sweep was written into a foreign folder";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exists and is not a sweep folder"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(out() / "runs"));
  EXPECT_EQ(CountLines(log_, "start"), 0);
}

TEST_F(SweepTest, BadPointsStopTheSweepBeforeAnyRun) {
  SweepFile("[5, 10, -4]");
  FakeEnv env(log_, 0);
  EXPECT_THROW(RunSweep(Options()), io::InputError);
  EXPECT_FALSE(fs::exists(out()));
  EXPECT_EQ(CountLines(log_, "start"), 0);
}

TEST_F(SweepTest, SigtermStopsTheSweepLeavingAConsistentFolder) {
  SweepFile("[5, 999, 10, 20, 40]");
  FakeEnv env(log_, 0, 0, /*ignore_term=*/true);  // the hung run needs the SIGKILL
  // Run 0002 (started when 0000 is done) is held until killed: with 0001 hung, no slot frees, so
  // whenever the signal comes, 0003 and 0004 cannot have started.
  ::setenv("FAKE_RUN_HOLD_0002", (dir_ / "never").c_str(), 1);
  std::unique_ptr<ChildProcess> sweep = StartDriver(2);
  ASSERT_TRUE(WaitForLine("start 0001", 1, kGuardSeconds));
  ASSERT_TRUE(WaitForLine("done 0000", 1, kGuardSeconds));
  ::kill(sweep->pid(), SIGTERM);
  const std::optional<ChildExit> e = WaitFor(*sweep, kGuardSeconds);
  ASSERT_TRUE(e.has_value());
  EXPECT_FALSE(e->signaled);
  EXPECT_EQ(e->code, kSweepExitInterrupted) << ReadText(dir_ / "driver.log");
  EXPECT_NE(ReadText(dir_ / "driver.log").find("SIGTERM received"), std::string::npos);

  // Consistent: every row present; each run either complete (folder with manifest) or pending
  // (no folder); no temp folders left; no run still going.
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_EQ(rows[1].at("status"), "pending");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const bool complete = fs::exists(out() / rows[i].at("run") / "manifest.json");
    EXPECT_EQ(rows[i].at("status") == "ok", complete) << i;
    if (!complete) {
      EXPECT_EQ(rows[i].at("status"), "pending");
    }
  }
  EXPECT_FALSE(HasPartials(out() / "runs"));
  // Nothing launched after the stop, and no run left going: each run that started and did not
  // finish has ended (the hung and the held one ignore SIGTERM: SIGKILLed after the grace).
  EXPECT_LE(CountLines(log_, "start"), 3);
  EXPECT_EQ(CountLines(log_, "start 0003"), 0);
  EXPECT_EQ(CountLines(log_, "done"), 1);
  const std::vector<pid_t> unfinished = UnfinishedRuns(log_);
  EXPECT_GE(unfinished.size(), 1u);
  for (pid_t pid : unfinished) EXPECT_FALSE(ProcessRuns(pid)) << pid;
}

// Ctrl-C of a sweep: a run that had finished writing when the SIGTERM reached it was
// reported "failed: signal SIGTERM ... after writing its run folder" (and kept as ok on resume), a
// run stopped before its first line left an empty log, and the summary said "1 failed".
TEST_F(SweepTest, SigtermAfterARunFinishedWritingKeepsItOkAndLeavesNoEmptyLog) {
  SweepFile("[5, 555, 10]");
  FakeEnv env(log_, 0);
  // Both far longer than a loaded host needs to get here: only the SIGTERM ends them.
  ::setenv("FAKE_RUN_LINGER_MS", "120000", 1);        // run 0000: folder in place, then lingers
  ::setenv("FAKE_RUN_SILENT_SLEEP_MS", "120000", 1);  // run 0001: silent until killed
  std::unique_ptr<ChildProcess> sweep = StartDriver(2);
  ASSERT_TRUE(WaitForLine("done 0000", 1, kGuardSeconds));
  ASSERT_TRUE(WaitForLine("start 0001", 1, kGuardSeconds));
  ::kill(sweep->pid(), SIGTERM);
  const std::optional<ChildExit> e = WaitFor(*sweep, kGuardSeconds);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code, kSweepExitInterrupted);
  const std::string said = ReadText(dir_ / "driver.log");
  EXPECT_NE(said.find("refshape sweep: 1 ok, 0 diverged, 0 failed, 2 not run (1 interrupted)"),
            std::string::npos)
      << said;
  EXPECT_EQ(said.find("failed:"), std::string::npos) << said;
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("status"), "ok");  // killed by SIGTERM after its folder was complete
  EXPECT_DOUBLE_EQ(Num(rows[0].at("peak_force_measured")), 0.5);
  EXPECT_EQ(rows[1].at("status"), "pending");  // interrupted: left for resume
  EXPECT_EQ(rows[2].at("status"), "pending");  // never started
  EXPECT_FALSE(fs::exists(out() / "runs" / "0001.log"));  // it was empty
  for (const auto& f : fs::directory_iterator(out() / "runs"))
    if (f.is_regular_file()) {
      EXPECT_GT(f.file_size(), 0u) << f.path();
    }
  EXPECT_FALSE(HasPartials(out() / "runs"));

  // Resume: 0000 is kept (not run again), the others run.
  ::setenv("FAKE_RUN_LINGER_MS", "0", 1);
  ::setenv("FAKE_RUN_SILENT_SLEEP_MS", "0", 1);
  ::testing::internal::CaptureStderr();
  const int rc = RunSweep(Options());
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, kSweepExitOk) << err;
  EXPECT_NE(err.find("3 runs (1 already complete)"), std::string::npos) << err;
  EXPECT_EQ(CountLines(log_, "start 0000"), 1);
  EXPECT_EQ(CountLines(log_, "start 0001"), 2);
  for (const Row& r : ReadSummary(out() / "summary.csv")) EXPECT_EQ(r.at("status"), "ok");
}

TEST_F(SweepTest, SigkillOfTheSweepThenRestartCompletesEveryPointExactlyOnce) {
  SweepFile("[1, 2, 3, 4, 5, 6, 8, 9]");
  FakeEnv env(log_, 0);
  // Runs 0002 and 0003 are held until the restarted sweep has seen them running (released below).
  const fs::path release = dir_ / "release";
  ::setenv("FAKE_RUN_HOLD_0002", release.c_str(), 1);
  ::setenv("FAKE_RUN_HOLD_0003", release.c_str(), 1);
  std::unique_ptr<ChildProcess> first = StartDriver(2);
  // Kill it while runs are in flight: two finished, the next two held.
  ASSERT_TRUE(WaitForLine("done", 2, kGuardSeconds));
  ASSERT_TRUE(WaitForLine("writing 0002", 1, kGuardSeconds));
  ASSERT_TRUE(WaitForLine("writing 0003", 1, kGuardSeconds));
  ::kill(first->pid(), SIGKILL);
  const std::optional<ChildExit> e1 = WaitFor(*first, kGuardSeconds);
  ASSERT_TRUE(e1 && e1->signaled && e1->code == SIGKILL);
  EXPECT_EQ(CountLines(log_, "done"), 2);
  EXPECT_EQ(CountLines(log_, "start"), 4);

  // Restarted: its orphaned runs are still going; it waits for them and keeps their results.
  std::unique_ptr<ChildProcess> second = StartDriver(2);
  EXPECT_TRUE(WaitUntilTrue(
      [&] {
        return ReadText(dir_ / "driver.log").find("are still running; waiting for them to end") !=
               std::string::npos;
      },
      kGuardSeconds));
  WriteText(release, "");
  const std::optional<ChildExit> e2 = WaitFor(*second, kGuardSeconds);
  ASSERT_TRUE(e2.has_value());
  EXPECT_EQ(e2->code, kSweepExitOk) << ReadText(dir_ / "driver.log");
  EXPECT_NE(ReadText(dir_ / "driver.log").find("are still running; waiting for them to end"),
            std::string::npos);
  for (int i = 0; i < 8; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d", i);
    EXPECT_EQ(CountLines(log_, std::string("start ") + name), 1) << name;
    EXPECT_EQ(CountLines(log_, std::string("done ") + name), 1) << name;
  }
  ExpectEveryPointExactlyOnce(out(), {1, 2, 3, 4, 5, 6, 8, 9});
}

TEST_F(SweepTest, SigkillOfTheSweepAndItsRunsWhileWritingThenRestartRedoesThoseRunsOnce) {
  // As if the machine had gone down: the sweep and its running runs die at once, two of them with
  // their folder half-written (data files in .NNNN.partial-PID, no manifest yet).
  const std::vector<double> k = {1, 2, 3, 4, 5, 6};
  SweepFile("[1, 2, 3, 4, 5, 6]");
  FakeEnv env(log_, 0);
  // Runs 0002 and 0003 stop between their data files and the manifest until they are killed.
  ::setenv("FAKE_RUN_HOLD_0002", (dir_ / "never").c_str(), 1);
  ::setenv("FAKE_RUN_HOLD_0003", (dir_ / "never").c_str(), 1);
  std::unique_ptr<ChildProcess> first = StartDriver(2);
  ASSERT_TRUE(WaitForLine("done", 2, kGuardSeconds));
  ASSERT_TRUE(WaitForLine("writing", 4, kGuardSeconds));  // runs 2 and 3 are held half-written
  ::kill(first->pid(), SIGKILL);
  ASSERT_TRUE(WaitFor(*first, kGuardSeconds).has_value());
  int killed = 0;
  for (pid_t pid : UnfinishedRuns(log_)) killed += ::kill(pid, SIGKILL) == 0 ? 1 : 0;
  ASSERT_EQ(killed, 2);
  EXPECT_TRUE(HasPartials(out() / "runs"));  // the half-written folders are there
  const int done_before = CountLines(log_, "done"), started_before = CountLines(log_, "start");

  ::unsetenv("FAKE_RUN_HOLD_0002");  // the restart's runs of them go through
  ::unsetenv("FAKE_RUN_HOLD_0003");
  std::unique_ptr<ChildProcess> second = StartDriver(2);
  const std::optional<ChildExit> e2 = WaitFor(*second, kGuardSeconds);
  ASSERT_TRUE(e2.has_value());
  EXPECT_EQ(e2->code, kSweepExitOk) << ReadText(dir_ / "driver.log");
  for (std::size_t i = 0; i < k.size(); ++i)
    EXPECT_EQ(CountLines(log_, "done " + RunName(i)), 1) << i;  // each result made once
  EXPECT_EQ(CountLines(log_, "done"), 6);
  // The restart ran exactly the points without a complete folder, the killed ones among them.
  EXPECT_EQ(CountLines(log_, "start"), started_before + (6 - done_before)) << ReadText(log_);
  ExpectEveryPointExactlyOnce(out(), k);
}

TEST_F(SweepTest, ASecondSweepOnABusyFolderIsRefused) {
  SweepFile("[5, 10]");
  FakeEnv env(log_, 0);
  // Its first run is held until the second sweep has been refused: the folder is busy throughout.
  ::setenv("FAKE_RUN_HOLD_0000", (dir_ / "release").c_str(), 1);
  std::unique_ptr<ChildProcess> first = StartDriver(1);
  ASSERT_TRUE(WaitForLine("start 0000", 1, kGuardSeconds));
  try {
    RunSweep(Options());
    ADD_FAILURE() << "two sweeps ran on one folder";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is in use by sweep on " + FolderLock::HostName() + " (pid " +
                                         std::to_string(first->pid()) + ", since "),
              std::string::npos)
        << e.what();
  }
  WriteText(dir_ / "release", "");
  const std::optional<ChildExit> e = WaitFor(*first, kGuardSeconds);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code, kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 2);  // the refused sweep ran nothing
}

// A complete sweep whose run 0001 is damaged afterwards, then resumed: the damage is reported on
// stderr (run and reason), the run is made again, and the summary has every point ok exactly once.
class DamagedRunTest : public SweepTest {
 protected:
  void ResumeAfter(const std::function<void(const fs::path& run)>& damage,
                   const std::string& reason) {
    SweepFile("[5, 10, 20]");
    FakeEnv env(log_, 0);
    ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
    const fs::path run = out() / "runs" / "0001";
    auto snapshot = [&] {
      std::map<std::string, std::string> files;
      for (const auto& e : fs::directory_iterator(run))
        files[e.path().filename().string()] = ReadText(e.path());
      return files;
    };
    const auto before = snapshot();
    damage(run);
    ASSERT_NE(snapshot(), before) << "the damage was not done";
    ::testing::internal::CaptureStderr();
    const int rc = RunSweep(Options());
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(rc, kSweepExitOk) << err;
    const std::string line = "refshape sweep: run 0001 is not intact, it runs again: ";
    const std::size_t at = err.find(line);
    ASSERT_NE(at, std::string::npos) << err;
    const std::string said = err.substr(at + line.size(), err.find('\n', at) - at - line.size());
    EXPECT_NE(said.find(reason), std::string::npos) << said;
    EXPECT_NE(err.find("(2 already complete, 1 damaged, run again)"), std::string::npos) << err;
    EXPECT_EQ(CountLines(log_, "start 0000"), 1);
    EXPECT_EQ(CountLines(log_, "start 0001"), 2);
    EXPECT_EQ(CountLines(log_, "start 0002"), 1);
    ExpectEveryPointExactlyOnce(out(), {5, 10, 20});
  }
};

TEST_F(DamagedRunTest, TruncatedMetricsAreRunAgain) {
  ResumeAfter([](const fs::path& run) { fs::resize_file(run / "metrics.json", 40); },
              "runs/0001/metrics.json: size 40 bytes, manifest.json says ");
}

TEST_F(DamagedRunTest, AFlippedByteInTheTimeSeriesIsRunAgain) {
  ResumeAfter(
      [](const fs::path& run) {
        std::string ts = ReadText(run / "timeseries.csv");
        ts[ts.size() - 2] ^= 0x04;
        WriteText(run / "timeseries.csv", ts);
      },
      "runs/0001/timeseries.csv: CRC-32 ");
}

TEST_F(DamagedRunTest, AMissingPoseFileIsRunAgain) {
  ResumeAfter([](const fs::path& run) { fs::remove(run / "poses.bin"); },
              "runs/0001/poses.bin: does not exist");
}

TEST_F(DamagedRunTest, ACorruptManifestIsRunAgain) {
  ResumeAfter(
      [](const fs::path& run) {
        const std::string m = ReadText(run / "manifest.json");
        WriteText(run / "manifest.json", m.substr(0, m.size() / 2));
      },
      "runs/0001/manifest.json: is not valid JSON");
}

TEST_F(DamagedRunTest, AManifestWithoutChecksumsIsRunAgain) {
  ResumeAfter([](const fs::path& run) { WriteText(run / "manifest.json", "{\"tool\": \"refshape\"}\n"); },
              "runs/0001/manifest.json: has no file checksums (written by an older refshape");
}

TEST_F(DamagedRunTest, MetricsThatMatchTheManifestButDoNotParseAreRunAgain) {
  // A writer that wrote garbage and recorded its checksum: the folder verifies, the metrics do not.
  ResumeAfter(
      [](const fs::path& run) {
        WriteText(run / "metrics.json", "{\"status\": ");
        std::vector<std::pair<std::string, run_folder::FileDigest>> files;
        for (const std::string& f : run_folder::RequiredRunFolderFiles()) files.emplace_back(f, run_folder::DigestFile(run / f));
        WriteText(run / "manifest.json", "{\"files\": " + run_folder::ManifestFilesJson(files) + "}\n");
        ASSERT_EQ(run_folder::VerifyRunFolder(run), "");
      },
      "runs/0001/metrics.json:1: is not valid JSON");
}

TEST_F(SweepTest, ARunWhoseFolderDoesNotVerifyIsAFailureAndIsRedoneOnResume) {
  SweepFile("[5, 10]");
  FakeEnv env(log_, 0);
  ::setenv("FAKE_RUN_CORRUPT", "1", 1);
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const Row& r : rows) {
    EXPECT_EQ(r.at("status").rfind("failed: its run folder is not intact: ", 0), 0u) << r.at("status");
    EXPECT_NE(r.at("status").find("metrics.json: CRC-32 "), std::string::npos) << r.at("status");
    EXPECT_EQ(r.count("peak_force_measured"), 0u);  // no metrics were read: not even their columns
  }
  ::unsetenv("FAKE_RUN_CORRUPT");
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 4);
  ExpectEveryPointExactlyOnce(out(), {5, 10});
}

}  // namespace
}  // namespace refshape::experiments

namespace refshape::experiments {
namespace {

// ---- streaming plans

// A combination of two values that are each valid (checked up front, one by one) but not together
// (duration / physics.dt over the step limit) is that point's failure, found just before it runs;
// the other points run.
TEST_F(SweepTest, AnInvalidCombinationIsRecordedAsFailedAndTheSweepGoesOn) {
  WriteText(dir_ / "s.yaml",
            "base: base.yaml\nset: {record.pose_rate: 0}\naxes:\n"
            "  - {key: duration, values: [1, 100]}\n"
            "  - {key: physics.dt, values: [0.001, 0.00001]}\n");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options(1)), kSweepExitRunsFailed);
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_EQ(rows[1].at("status"), "ok");
  EXPECT_EQ(rows[2].at("status"), "ok");
  EXPECT_EQ(rows[3].at("status").rfind("failed: invalid point: ", 0), 0u) << rows[3].at("status");
  EXPECT_NE(rows[3].at("status").find("point 3 (duration=100, physics.dt=0.00001)"),
            std::string::npos)
      << rows[3].at("status");
  EXPECT_EQ(rows[3].at("status").find('\n'), std::string::npos);  // one line
  EXPECT_EQ(CountLines(log_, "start"), 3);
  EXPECT_FALSE(fs::exists(out() / "points" / "0003.yaml"));  // never started: no point file
  EXPECT_TRUE(fs::exists(out() / "points" / "0002.yaml"));
}

// sweep.resolved.yaml holds the plan, not the points: its size does not grow with their number.
TEST_F(SweepTest, TheRecordIsThePlanAndAnOldFormatRecordOfTheSamePointsIsAccepted) {
  SweepFile("[5, 10]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  const std::string record = ReadText(out() / "sweep.resolved.yaml");
  EXPECT_NE(record.find("format: refshape-sweep-2"), std::string::npos) << record;
  EXPECT_NE(record.find("points: 2"), std::string::npos) << record;
  EXPECT_NE(record.find("base_digest: crc32:"), std::string::npos) << record;
  // The record of an earlier refshape listed every point: the same points resume (and the record
  // is rewritten as a plan) ...
  const std::string old_record =
      "format: refshape-sweep-1\npoints:\n"
      "  - {index: 0, overrides: [\"record.pose_rate=0\", \"strategy.shaper.k=5\"]}\n"
      "  - {index: 1, overrides: [\"record.pose_rate=0\", \"strategy.shaper.k=10\"]}\n";
  WriteText(out() / "sweep.resolved.yaml", old_record);
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 2);  // nothing ran again
  EXPECT_EQ(ReadText(out() / "sweep.resolved.yaml"), record);
  // ... other points are a different sweep, named by the first difference.
  WriteText(out() / "sweep.resolved.yaml",
            "format: refshape-sweep-1\npoints:\n"
            "  - {index: 0, overrides: [\"record.pose_rate=0\", \"strategy.shaper.k=5\"]}\n"
            "  - {index: 1, overrides: [\"record.pose_rate=0\", \"strategy.shaper.k=11\"]}\n");
  try {
    RunSweep(Options());
    FAIL() << "an old record of other points was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds a different sweep: point 1 was 'record.pose_rate=0 "
                                         "strategy.shaper.k=11'"),
              std::string::npos)
        << e.what();
  }
  // An old record carried no digest of the base: its complete runs' point files are compared.
  WriteText(out() / "sweep.resolved.yaml", old_record);
  WriteText(dir_ / "base.yaml", "seed: 4\n");
  try {
    RunSweep(Options());
    FAIL() << "runs of an edited base were kept";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("was made from a different scenario"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(ReadText(out() / "sweep.resolved.yaml"), old_record);  // not rewritten
  EXPECT_EQ(CountLines(log_, "start"), 2);
}

// The peak memory (VmHWM) of a sweep driver of `points` = side^3 points, measured once its first
// run has started and it has run for a while; also returns the seconds to the first run's start.
struct DriverMeasure {
  double first_run_s = -1;
  double first_run_cpu_s = -1;  // the driver's CPU seconds (user + system) by then
  long hwm_kb = -1;
};

class StreamingSweepTest : public SweepTest {
 protected:
  DriverMeasure Measure(int side, const std::string& name) {
    const fs::path sweep = dir_ / "s.yaml";
    const std::string c = std::to_string(side);
    WriteText(sweep, "base: base.yaml\nset: {record.pose_rate: 0}\nruns_limit: 100000000\naxes:\n"
                     "  - {key: seed, range: {from: 1, to: " + c + ", count: " + c + "}}\n"
                     "  - {key: strategy.shaper.k, range: {from: 10, to: " +
                     std::to_string(9 + side) + ", count: " + c + "}}\n"
                     "  - {key: trajectory.contact_velocity, range: {from: 0.1, to: 0.3, count: " +
                     c + "}}\n");
    const fs::path log = dir_ / (name + ".log");
    FakeEnv env(log, 100);  // 0.1 s a run: the small sweep is not over before it is measured
    const auto t0 = std::chrono::steady_clock::now();
    ChildProcess driver({SWEEP_DRIVER, sweep.string(), (dir_ / name).string(), "1",
                         SWEEP_FAKE_RUNNER, "0.3"},
                        dir_ / (name + ".driver.log"));
    DriverMeasure m;
    while (std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(kGuardSeconds)) {
      if (CountLines(log, "start") >= 1) {
        m.first_run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        m.first_run_cpu_s = CpuSecondsOf(driver.pid());
        break;
      }
      if (driver.Poll()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // runs finish, summaries written
    std::ifstream status("/proc/" + std::to_string(driver.pid()) + "/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("VmHWM:", 0) == 0) m.hwm_kb = std::stol(line.substr(6));
    driver.Signal(SIGTERM);
    std::optional<ChildExit> e = WaitFor(driver, kGuardSeconds);
    EXPECT_TRUE(e.has_value());
    if (e) {
      EXPECT_EQ(e->code, kSweepExitInterrupted) << ReadText(dir_ / (name + ".driver.log"));
    }
    return m;
  }
};

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kUnderAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kUnderAddressSanitizer = true;
#else
constexpr bool kUnderAddressSanitizer = false;
#endif
#else
constexpr bool kUnderAddressSanitizer = false;
#endif

TEST_F(StreamingSweepTest, AMillionPointsStartAtOnceInTheMemoryOfAThousand) {
  const DriverMeasure small = Measure(10, "small");     // 1e3 points
  const DriverMeasure large = Measure(100, "large");  // 1e6 points
  std::printf(
      "first run after %.3f s, %.3f s of CPU (1e3 points), %.3f s, %.3f s of CPU (1e6); "
      "VmHWM %ld kB, %ld kB\n",
      small.first_run_s, small.first_run_cpu_s, large.first_run_s, large.first_run_cpu_s,
      small.hwm_kb, large.hwm_kb);
  ASSERT_GE(small.first_run_cpu_s, 0.0);
  ASSERT_GE(large.first_run_cpu_s, 0.0);
  // Planning does not depend on the number of points (the old engine resolved and wrote every
  // point first: minutes for 1e6). 300 axis values are checked up front, a few ms each.
  // The driver's CPU time, not the wall clock: a loaded host delays the driver, it does not make
  // it plan more.
  EXPECT_LT(large.first_run_cpu_s, 5.0);
  ASSERT_GT(small.hwm_kb, 0);
  ASSERT_GT(large.hwm_kb, 0);
  // Under AddressSanitizer freed memory sits in its quarantine (256 MB) instead of being reused, so
  // peak memory says nothing about what the sweep keeps; the Release build checks it.
  if (!kUnderAddressSanitizer) {
    EXPECT_LT(large.hwm_kb - small.hwm_kb, 4 * 1024) << "kB more for 1e6 points than for 1e3";
  }
  // Point files are written only for the runs that started.
  std::size_t files = 0;
  for (const auto& f : fs::directory_iterator(dir_ / "large" / "points")) files += f.is_regular_file();
  EXPECT_GE(files, 1u);
  EXPECT_LT(files, 1000u);
}

// ---- cases and replicates

const Row& StatsRow(const std::vector<Row>& rows, const std::string& c, const std::string& v,
                    const std::string& metric) {
  for (const Row& r : rows)
    if (r.at("case") == c && r.at("trajectory.contact_velocity") == v && r.at("metric") == metric)
      return r;
  static const Row none;
  ADD_FAILURE() << "no row " << c << " " << v << " " << metric;
  return none;
}

// Two cases (k = 5, k = 10) x two velocities x 4 replicates (seeds 3..6, base seed 3); the fake
// run's `seeded` metric is seed * k. Seed 4 fails and seed 6 diverges: each point has 2 ok runs
// (seeds 3, 5), 1 failed, 1 diverged. On resume the failed runs (only) run again and succeed.
TEST_F(SweepTest, CasesAndReplicatesWriteCaseColumnsAndStatisticsAndResume) {
  WriteText(dir_ / "s.yaml",
            "base: base.yaml\nset: {record.pose_rate: 0}\n"
            "cases:\n  k5: {strategy.shaper.k: 5}\n  k10: {strategy.shaper.k: 10}\n"
            "axes:\n  - {key: trajectory.contact_velocity, values: [0.1, 0.2]}\n"
            "replicates: 4\n");
  FakeEnv env(log_, 0);
  ::setenv("FAKE_RUN_SEED_METRIC", "1", 1);
  ::setenv("FAKE_RUN_FAIL_SEED", "4", 1);
  ::setenv("FAKE_RUN_DIVERGE_SEED", "6", 1);
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  EXPECT_EQ(CountLines(log_, "start"), 16);

  std::vector<std::string> header;
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv", &header);
  ASSERT_EQ(rows.size(), 16u);
  // The case, the axis, the replicate; no strategy.shaper.k column (a case's key).
  ASSERT_GE(header.size(), 6u);
  EXPECT_EQ(std::vector<std::string>(header.begin(), header.begin() + 6),
            (std::vector<std::string>{"index", "run", "status", "case",
                                      "trajectory.contact_velocity", "replicate"}));
  EXPECT_EQ(std::count(header.begin(), header.end(), "strategy.shaper.k"), 0);
  for (std::size_t i = 0; i < 16; ++i) {
    const Row& r = rows[i];
    const int rep = static_cast<int>(i % 4);
    EXPECT_EQ(r.at("run"), "runs/" + RunName(i));
    EXPECT_EQ(r.at("case"), i < 8 ? "k5" : "k10") << i;
    EXPECT_EQ(r.at("trajectory.contact_velocity"), (i / 4) % 2 == 0 ? "0.1" : "0.2") << i;
    EXPECT_EQ(r.at("replicate"), std::to_string(rep)) << i;
    if (rep != 1) {
      EXPECT_EQ(r.at("seed"), std::to_string(3 + rep)) << i;  // the run's metric
    }
    const std::string expect_status =
        rep == 1 ? "failed" : rep == 3 ? "diverged: fake divergence" : "ok";
    EXPECT_EQ(r.at("status").substr(0, expect_status.size()), expect_status) << i;
    if (rep == 0 || rep == 2) {
      EXPECT_EQ(r.at("seeded"), std::to_string((3 + rep) * (i < 8 ? 5 : 10))) << i;
    }
  }

  std::vector<Row> stats = ReadSummary(out() / "summary_stats.csv");
  ASSERT_FALSE(stats.empty());
  // seeded over seeds {3, 5}: k5 {15, 25}: mean 20, sd sqrt(50), 20 -+ t_1 sqrt(50) / sqrt(2).
  {
    const Row& r = StatsRow(stats, "k5", "0.2", "seeded");
    EXPECT_EQ(r.at("n"), "2");
    EXPECT_EQ(r.at("mean"), "20");
    EXPECT_DOUBLE_EQ(Num(r.at("sd")), std::sqrt(50.0));
    EXPECT_NEAR(Num(r.at("ci95_low")), -43.531023680873474, 1e-8);
    EXPECT_NEAR(Num(r.at("ci95_high")), 83.53102368087347, 1e-8);
    EXPECT_EQ(r.at("ok") + r.at("diverged") + r.at("failed") + r.at("pending"), "2110");
  }
  // peak_force_measured = k v is the same in every replicate: sd 0, the interval is the mean.
  {
    const Row& r = StatsRow(stats, "k10", "0.1", "peak_force_measured");
    EXPECT_EQ(r.at("n"), "2");
    EXPECT_DOUBLE_EQ(Num(r.at("mean")), 1.0);
    EXPECT_EQ(r.at("sd"), "0");
    EXPECT_EQ(r.at("ci95_low"), r.at("mean"));
  }
  // One row per point (2 x 2) and metric; the metrics are summary.csv's but the seed.
  const std::size_t metrics = header.size() - 6 - 1;
  for (const Row& r : stats) EXPECT_NE(r.at("metric"), "seed");
  EXPECT_EQ(stats.size(), 4 * metrics);

  // Resume: only the failed runs run again (now ok); the diverged ones are kept.
  ::unsetenv("FAKE_RUN_FAIL_SEED");
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);  // the diverged runs remain
  EXPECT_EQ(CountLines(log_, "start"), 20);
  for (std::size_t i = 1; i < 16; i += 4) EXPECT_EQ(CountLines(log_, "start " + RunName(i)), 2) << i;
  stats = ReadSummary(out() / "summary_stats.csv");
  {
    // seeded over seeds {3, 4, 5}: k5 {15, 20, 25}: mean 20, sd 5, 20 -+ t_2 5 / sqrt(3).
    const Row& r = StatsRow(stats, "k5", "0.1", "seeded");
    EXPECT_EQ(r.at("n"), "3");
    EXPECT_EQ(r.at("mean"), "20");
    EXPECT_DOUBLE_EQ(Num(r.at("sd")), 5.0);
    EXPECT_NEAR(Num(r.at("ci95_low")), 7.579311441248343, 1e-9);
    EXPECT_NEAR(Num(r.at("ci95_high")), 32.42068855875166, 1e-9);
    EXPECT_EQ(r.at("ok") + r.at("diverged") + r.at("failed") + r.at("pending"), "3100");
  }
  // A third start has nothing left to run.
  ASSERT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  EXPECT_EQ(CountLines(log_, "start"), 20);

  // Other replicates, or a case with other overrides, is another sweep: refused, nothing runs.
  const std::string text = ReadText(dir_ / "s.yaml");
  WriteText(dir_ / "s.yaml", text.substr(0, text.find("replicates")) + "replicates: 2\n");
  EXPECT_THROW(RunSweep(Options()), io::InputError);
  std::string other = text;
  other.replace(other.find("k10: {strategy.shaper.k: 10}"), 28, "k10: {strategy.shaper.k: 11}");
  WriteText(dir_ / "s.yaml", other);
  try {
    RunSweep(Options());
    ADD_FAILURE() << "a sweep with another case was mixed into the folder";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds a different sweep: point 8 was 'record.pose_rate=0 "
                                         "strategy.shaper.k=10 trajectory.contact_velocity=0.1 "
                                         "seed=3', in this sweep it is 'record.pose_rate=0 "
                                         "strategy.shaper.k=11"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(CountLines(log_, "start"), 20);
}

// A sweep without cases and replicates writes no summary_stats.csv and no case column, and its
// plan record has neither (it is the record an earlier refshape wrote for it).
TEST_F(SweepTest, WithoutCasesOrReplicatesNothingChanges) {
  SweepFile("[5, 10]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  EXPECT_FALSE(fs::exists(out() / "summary_stats.csv"));
  std::vector<std::string> header;
  ReadSummary(out() / "summary.csv", &header);
  ASSERT_GE(header.size(), 4u);
  EXPECT_EQ(header[3], "strategy.shaper.k");
  const std::string record = ReadText(out() / "sweep.resolved.yaml");
  EXPECT_EQ(record.find("cases"), std::string::npos);
  EXPECT_EQ(record.find("replicates"), std::string::npos);
}

// ---- scale-out: --plan, --shard I/N, --merge (sweep_engine.h)

class ShardTest : public SweepTest {
 protected:
  SweepOptions Step(SweepAction action, const std::string& shard = "") const {
    SweepOptions o = Options();
    o.action = action;
    o.shard = shard;
    return o;
  }
  std::vector<std::string> Lines(const fs::path& file) const {
    std::istringstream in(ReadText(file));
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  }
  // The rows of every shard file: index -> statuses (one per time the point was run by a shard).
  std::map<std::string, std::vector<std::string>> ShardRows() const {
    std::map<std::string, std::vector<std::string>> rows;
    for (const auto& e : fs::directory_iterator(out() / "shards")) {
      const std::vector<std::string> lines = Lines(e.path());
      if (lines.empty()) {
        ADD_FAILURE() << e.path() << " is empty";
        continue;
      }
      EXPECT_EQ(lines[0], "index,status,started,ended");
      for (std::size_t k = 1; k < lines.size(); ++k) {
        const std::vector<std::string> cells = SplitCsvLine(lines[k]);
        rows[cells.at(0)].push_back(cells.at(1));
      }
    }
    return rows;
  }
};

TEST_F(ShardTest, PlanRunsNothingAndListsEveryPointAsUnfinished) {
  SweepFile("[5, 10, 20]", "[0.1, 0.3]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Step(SweepAction::kPlan)), kSweepExitOk);
  EXPECT_EQ(Lines(out() / "unfinished.txt"), (std::vector<std::string>{"0", "1", "2", "3", "4", "5"}));
  const std::vector<std::string> plan = Lines(out() / "plan.csv");
  ASSERT_EQ(plan.size(), 7u);
  EXPECT_EQ(plan[0], "index,run,strategy.shaper.k,trajectory.contact_velocity");
  EXPECT_EQ(plan[6], "5,runs/0005,20,0.3");
  EXPECT_FALSE(fs::exists(log_));  // nothing ran
  EXPECT_FALSE(fs::exists(out() / "summary.csv"));
  EXPECT_TRUE(fs::exists(out() / "sweep.resolved.yaml"));
  EXPECT_EQ(SweepFolderOwnership(out()), "");  // still a sweep folder: resumable, mergeable
}

// Three shards and a merge give the summary a local sweep gives, byte for byte, each point run
// exactly once; no shard writes summary.csv (the merge is its one writer).
TEST_F(ShardTest, ShardsThenMergeGiveTheLocalSweepsSummaryByteForByte) {
  SweepFile("[5, 10, 20, 30, 40, 50, 60, 70]");
  FakeEnv env(log_, 0);
  SweepOptions local = Options();
  local.out = (dir_ / "local").string();
  ASSERT_EQ(RunSweep(local), kSweepExitOk);
  const int local_runs = CountLines(log_, "done");
  ASSERT_EQ(local_runs, 8);

  ASSERT_EQ(RunSweep(Step(SweepAction::kPlan)), kSweepExitOk);
  for (const char* shard : {"0/3", "1/3", "2/3"}) {
    ASSERT_EQ(RunSweep(Step(SweepAction::kShard, shard)), kSweepExitOk) << shard;
    EXPECT_FALSE(fs::exists(out() / "summary.csv")) << shard;
  }
  EXPECT_EQ(CountLines(log_, "done"), local_runs + 8);
  // Strided: shard I has the entries k of unfinished.txt with k mod 3 = I.
  const auto rows = ShardRows();
  ASSERT_EQ(rows.size(), 8u);
  for (const auto& [i, statuses] : rows) EXPECT_EQ(statuses, std::vector<std::string>{"ok"}) << i;
  EXPECT_EQ(fs::exists(out() / "shards"), true);
  ASSERT_EQ(RunSweep(Step(SweepAction::kMerge)), kSweepExitOk);
  EXPECT_EQ(ReadText(out() / "summary.csv"), ReadText(dir_ / "local" / "summary.csv"));
  EXPECT_EQ(Lines(out() / "unfinished.txt"), std::vector<std::string>{});
  ExpectEveryPointExactlyOnce(out(), {5, 10, 20, 30, 40, 50, 60, 70});
  // A merged folder is still a sweep folder: a local sweep on it finds everything done.
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "done"), local_runs + 8);
}

// Only shard 0 of 2 ran: the merge exits 1 with the other half pending and listed as unfinished;
// shards of that list (here a single one, 0/1) then run exactly those points.
TEST_F(ShardTest, AMissingShardIsNamedByTheMergeAndTheNextShardsRunExactlyIt) {
  SweepFile("[5, 10, 20, 30, 40, 50]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Step(SweepAction::kPlan)), kSweepExitOk);
  ASSERT_EQ(RunSweep(Step(SweepAction::kShard, "0/2")), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 3);
  for (const char* ran : {"start 0000", "start 0002", "start 0004"}) EXPECT_EQ(CountLines(log_, ran), 1);
  ::testing::internal::CaptureStderr();
  const int rc = RunSweep(Step(SweepAction::kMerge));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, kSweepExitRunsFailed);
  EXPECT_NE(err.find("3 ok, 0 diverged, 0 failed, 3 not run"), std::string::npos) << err;
  EXPECT_NE(err.find("not run: 0001, 0003, 0005"), std::string::npos) << err;
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(rows[i].at("status"), i % 2 ? "pending" : "ok") << i;
  EXPECT_EQ(Lines(out() / "unfinished.txt"), (std::vector<std::string>{"1", "3", "5"}));

  ASSERT_EQ(RunSweep(Step(SweepAction::kShard, "0/1")), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 6);  // the three missing ones, nothing twice
  ASSERT_EQ(RunSweep(Step(SweepAction::kMerge)), kSweepExitOk);
  ExpectEveryPointExactlyOnce(out(), {5, 10, 20, 30, 40, 50});
}

// A failed run fails its shard (exit 1) and the merge names it with the shard's reason; a diverged
// run is a result: its shard succeeds and it is not listed as unfinished.
TEST_F(ShardTest, AFailedRunFailsItsShardADivergedOneIsAResult) {
  SweepFile("[5, 7, 13, 10]");
  FakeEnv env(log_, 0);
  SweepOptions local = Options();
  local.out = (dir_ / "local").string();
  ASSERT_EQ(RunSweep(local), kSweepExitRunsFailed);

  ASSERT_EQ(RunSweep(Step(SweepAction::kPlan)), kSweepExitOk);
  EXPECT_EQ(RunSweep(Step(SweepAction::kShard, "0/2")), kSweepExitOk);         // 5, 13
  EXPECT_EQ(RunSweep(Step(SweepAction::kShard, "1/2")), kSweepExitRunsFailed);  // 7, 10
  EXPECT_EQ(RunSweep(Step(SweepAction::kMerge)), kSweepExitRunsFailed);
  const std::vector<Row> rows = ReadSummary(out() / "summary.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1].at("status"), "failed: exit code 3: fake_runner: boom at k = 7");
  EXPECT_EQ(rows[2].at("status"), "diverged: fake divergence");
  EXPECT_EQ(ReadText(out() / "summary.csv"), ReadText(dir_ / "local" / "summary.csv"));
  EXPECT_EQ(Lines(out() / "unfinished.txt"), std::vector<std::string>{"1"});
  // Run again, only the failed point runs (and fails again, with the same row).
  EXPECT_EQ(RunSweep(Step(SweepAction::kShard, "0/1")), kSweepExitRunsFailed);
  EXPECT_EQ(CountLines(log_, "start 0001"), 3);  // local, shard 1/2, shard 0/1
  EXPECT_EQ(CountLines(log_, "start 0002"), 2);  // local, shard 0/2: the diverged one not again
  EXPECT_EQ(RunSweep(Step(SweepAction::kMerge)), kSweepExitRunsFailed);
  EXPECT_EQ(ReadText(out() / "summary.csv"), ReadText(dir_ / "local" / "summary.csv"));
}

// A shard on its own (no plan, no unfinished.txt) takes every N-th point; a shard that finds its
// points done runs nothing; a half-written run of its own point whose process is dead is removed,
// and what is not its own (another point's temporary, which may be another shard's) is left alone.
TEST_F(ShardTest, AShardWithoutAPlanTakesEveryNthPointAndTouchesOnlyItsOwn) {
  SweepFile("[5, 10, 20, 30]");
  FakeEnv env(log_, 0);
  fs::create_directories(out() / "runs");
  WriteText(out() / ".sweep.lock", "");  // the folder of a sweep stopped before its plan
  io::ProcessIdentity dead = io::ThisProcess();
  dead.start += 1;  // this pid, but started at another time: that process is gone
  const std::string own = io::TemporaryName("0001", "partial", dead);
  const std::string other = io::TemporaryName("0002", "partial", dead);  // shard 0's point
  fs::create_directories(out() / "runs" / own);
  fs::create_directories(out() / "runs" / other);
  ASSERT_EQ(RunSweep(Step(SweepAction::kShard, "1/2")), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 2);
  EXPECT_EQ(CountLines(log_, "start 0001"), 1);
  EXPECT_EQ(CountLines(log_, "start 0003"), 1);
  EXPECT_FALSE(fs::exists(out() / "runs" / own));
  EXPECT_TRUE(fs::exists(out() / "runs" / other));
  ASSERT_EQ(RunSweep(Step(SweepAction::kShard, "1/2")), kSweepExitOk);
  EXPECT_EQ(CountLines(log_, "start"), 2);  // its points verify: nothing again
}

TEST_F(ShardTest, BadShardsAndEngineOptionsAreRefusedBeforeAnythingIsWritten) {
  SweepFile("[5, 10]");
  for (const char* bad : {"2/2", "1", "a/2", "-1/2", "0/0", "/2", "1/", "0/2x"}) {
    try {
      RunSweep(Step(SweepAction::kShard, bad));
      ADD_FAILURE() << bad;
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(bad) + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("0 <= I < N"), std::string::npos) << e.what();
    }
  }
  SweepOptions o = Options();
  o.tasks = 4;  // local engine
  EXPECT_THROW(RunSweep(o), io::InputError);
  o = Options();
  o.engine = "pbs";
  EXPECT_THROW(RunSweep(o), io::InputError);
  o = Step(SweepAction::kMerge);
  o.engine = "slurm";
  EXPECT_THROW(RunSweep(o), io::InputError);
  WriteText(dir_ / "s2.yaml", ReadText(dir_ / "s.yaml"));
  EXPECT_FALSE(fs::exists(out()));
  // a submission's list that does not list points of this sweep
  ASSERT_EQ(RunSweep(Step(SweepAction::kPlan)), kSweepExitOk);
  WriteText(out() / "submissions" / "1.txt", "# submission 1\n7\n");
  try {
    RunSweep(Step(SweepAction::kShard, "0/1"));
    ADD_FAILURE() << "a point outside the sweep was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("submissions/1.txt:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'7'"), std::string::npos) << e.what();
  }
}

// The lock: a shard is refused beside a sweep holding the folder; a sweep is refused beside a lock
// recorded by another host (its pid cannot be checked from here), whatever that pid is here.
TEST_F(ShardTest, TheLockExcludesShardsFromASweepAndNamesAnotherHostsHolder) {
  SweepFile("[5, 10]");
  FakeEnv env(log_, 0);
  fs::create_directories(out());
  {
    FolderLock held(out());
    ASSERT_TRUE(held.TryLock());
    held.WritePid();  // as an older refshape records itself: no holder record
    try {
      RunSweep(Step(SweepAction::kShard, "0/2"));
      ADD_FAILURE() << "a shard ran beside a sweep";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("is in use by a sweep, plan or merge (pid " +
                                           std::to_string(::getpid())),
                std::string::npos)
          << e.what();
    }
    WriteText(out() / ".sweep.lock", "1 some-other-node\n");
    try {
      RunSweep(Step(SweepAction::kMerge));
      ADD_FAILURE() << "a merge ran beside a sweep of another host";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("is in use by a sweep on host some-other-node (pid 1)"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(log_));
  // Shards hold it shared: two at once are fine.
  FolderLock a(out()), b(out());
  EXPECT_EQ(a.TryLockShared(), FolderLock::Shared::kHeld);
  EXPECT_EQ(b.TryLockShared(), FolderLock::Shared::kHeld);
  FolderLock c(out());
  EXPECT_FALSE(c.TryLock());
}

// Two sweeps of the same points give the same summary.csv, byte for byte, and timing.csv beside it.
TEST_F(SweepTest, TwoIdenticalSweepsGiveByteIdenticalSummaries) {
  SweepFile("[5, 10, 20]", "[0.1, 0.3]");
  FakeEnv env(log_, 0);
  ASSERT_EQ(RunSweep(Options(2)), kSweepExitOk);
  SweepOptions again = Options(1);
  again.out = (dir_ / "again").string();
  ASSERT_EQ(RunSweep(again), kSweepExitOk);
  const std::string a = ReadText(out() / "summary.csv");
  EXPECT_EQ(a, ReadText(dir_ / "again" / "summary.csv"));
  // The fake's 0.1 / 5 is written "%.17g" (0.020000000000000001); the summary has the shortest.
  EXPECT_NE(a.find(",0.02,"), std::string::npos) << a;
  EXPECT_EQ(a.find("0.0200000"), std::string::npos) << a;
  EXPECT_EQ(ReadText(out() / "timing.csv").substr(0, 39), "index,run,wall_time,real_time_factor\n0,");
}

}  // namespace
}  // namespace refshape::experiments
