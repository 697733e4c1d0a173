// The sweep folder as many processes on many hosts share it (experiments/sweep/sweep_engine.h,
// folder_lock.h), against the fake `refshape run` of fake_runner.cc:
//   - ownership inside the folder: a damaged run folder that holds a file refshape did not write is
//     never removed (exit 2 naming it, nothing touched);
//   - shards take their points from their submission's own list, so merges in between change no
//     split; a local sweep keeps unfinished.txt true to summary.csv;
//   - every holder of the folder's lock is recorded (host, pid, start) and named while it may live;
//   - another host's leftovers are kept, named, and removed by --clean-host; two attempts at one
//     point at once are avoided when seen, and named by the merge when not;
//   - the Slurm engine's job scripts (--job-setup, --job-prefix) and --dry-run; the progress of a
//     sweep whose stderr is not a terminal; the scale-out messages.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli/cli_test_util.h"
#include "refshape/io/input_error.h"
#include "refshape/io/temporary.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/experiments/sweep/child_process.h"
#include "refshape/experiments/sweep/folder_lock.h"
#include "refshape/experiments/sweep/slurm_engine.h"
#include "refshape/experiments/sweep/sweep_engine.h"
#include "sweep_test_util.h"

namespace refshape::experiments {
namespace {
namespace fs = std::filesystem;
using testing::FreshDir;
using testing::ReadText;
using testing::WriteText;

std::vector<std::string> LinesOf(const fs::path& file) {
  std::istringstream in(ReadText(file));
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

int CountPrefix(const fs::path& file, const std::string& prefix) {
  int n = 0;
  for (const std::string& line : LinesOf(file)) n += line.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

int CountSubstring(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Every entry under `dir` with its size (a file) or "dir": to compare a folder before and after.
std::map<std::string, std::string> Listing(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    out[rel] = e.is_directory() ? "dir" : e.is_symlink() ? "link" : ReadText(e.path());
  }
  return out;
}

// A guard against a real hang, never the test's measure: every wait below ends on an event (a
// line in a log, a process's exit, a lock taken), which a loaded or sanitized host only delays.
constexpr double kGuardSeconds = 120.0;

class FakeRunEnv {
 public:
  FakeRunEnv(const fs::path& log, int sleep_ms = 0) {
    ::setenv("FAKE_RUN_LOG", log.c_str(), 1);
    ::setenv("FAKE_RUN_SLEEP_MS", std::to_string(sleep_ms).c_str(), 1);
  }
  ~FakeRunEnv() {
    ::unsetenv("FAKE_RUN_LOG");
    ::unsetenv("FAKE_RUN_SLEEP_MS");
  }
};

class ClusterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir();
    WriteText(dir_ / "base.yaml", testing::kBaseScenario);
    log_ = dir_ / "invocations.log";
  }
  void TearDown() override { testing::RemoveIfPassed(dir_); }

  void SweepFile(const std::string& k_values) {
    WriteText(dir_ / "s.yaml", "base: base.yaml\nset: {record.pose_rate: 0}\naxes:\n"
                               "  - {key: strategy.shaper.k, values: " + k_values + "}\n");
  }
  SweepOptions Options(SweepAction action = SweepAction::kRun, const std::string& shard = "",
                              const fs::path& out = {}) const {
    SweepOptions o;
    o.sweep_file = (dir_ / "s.yaml").string();
    o.out = (out.empty() ? dir_ / "out" : out).string();
    o.jobs = 2;
    o.executable = SWEEP_FAKE_RUNNER;
    o.grace_period = 0.3;
    o.action = action;
    o.shard = shard;
    return o;
  }
  fs::path out() const { return dir_ / "out"; }
  // RunSweep with its stderr.
  int Run(const SweepOptions& o, std::string* err) const {
    ::testing::internal::CaptureStderr();
    int rc = -1;
    try {
      rc = RunSweep(o);
    } catch (...) {
      *err = ::testing::internal::GetCapturedStderr();
      throw;
    }
    *err = ::testing::internal::GetCapturedStderr();
    return rc;
  }
  std::string Refused(const SweepOptions& o) const {
    try {
      RunSweep(o);
    } catch (const io::InputError& e) {
      return e.what();
    }
    return "(not refused)";
  }
  fs::path dir_, log_;
};

// ---- 1. ownership inside the sweep folder

class OwnershipTest : public ClusterTest {
 protected:
  // A complete 4-point sweep whose runs 0001 and 0002 are then damaged (truncated timeseries.csv).
  void MakeDamagedSweep() {
    SweepFile("[5, 10, 20, 30]");
    FakeRunEnv env(log_);
    ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
    for (const char* run : {"0001", "0002"}) fs::resize_file(out() / "runs" / run / "timeseries.csv", 10);
  }
  // A resume (local, merge or shard) is refused naming `foreign`; nothing in the folder changed.
  void ExpectRefusedNaming(const fs::path& foreign) {
    const auto before = Listing(out());
    FakeRunEnv env(log_);
    for (const SweepOptions& o :
         {Options(), Options(SweepAction::kMerge), Options(SweepAction::kShard, "0/1")}) {
      const std::string what = Refused(o);
      EXPECT_NE(what.find(foreign.string()), std::string::npos) << what;
      EXPECT_NE(what.find("allowed:"), std::string::npos) << what;
      const auto after = Listing(out());
      std::string changed;
      for (const auto& [k, v] : before)
        if (!after.count(k) || after.at(k) != v) changed += " " + k;
      for (const auto& [k, v] : after)
        if (!before.count(k)) changed += " +" + k;
      EXPECT_EQ(changed, "") << what;
    }
    EXPECT_EQ(CountPrefix(log_, "start"), 4);  // nothing ran again
  }
};

TEST_F(OwnershipTest, AUsersFileInADamagedRunFolderIsNeverDeleted) {
  MakeDamagedSweep();
  WriteText(out() / "runs" / "0002" / "analysis.md", "my notes\n");
  ExpectRefusedNaming(out() / "runs" / "0002" / "analysis.md");
  EXPECT_EQ(ReadText(out() / "runs" / "0002" / "analysis.md"), "my notes\n");
  // Moved out, the resume runs both damaged points again and completes the sweep.
  fs::rename(out() / "runs" / "0002" / "analysis.md", dir_ / "analysis.md");
  FakeRunEnv env(log_);
  std::string err;
  EXPECT_EQ(Run(Options(), &err), kSweepExitOk) << err;
  EXPECT_EQ(CountPrefix(log_, "start"), 6);
  EXPECT_NE(err.find("2 damaged, run again"), std::string::npos) << err;
}

TEST_F(OwnershipTest, AUsersFolderOrLinkInADamagedRunFolderIsNeverDeleted) {
  MakeDamagedSweep();
  fs::create_directories(out() / "runs" / "0001" / "plots");
  WriteText(out() / "runs" / "0001" / "plots" / "f.png", "png");
  ExpectRefusedNaming(out() / "runs" / "0001" / "plots");
  fs::remove_all(out() / "runs" / "0001" / "plots");
  fs::create_symlink(dir_ / "base.yaml", out() / "runs" / "0001" / "scene.yaml.bak");
  ExpectRefusedNaming(out() / "runs" / "0001" / "scene.yaml.bak");
  // A link where refshape's own file belongs is not refshape's file either.
  fs::remove(out() / "runs" / "0001" / "scene.yaml.bak");
  fs::remove(out() / "runs" / "0001" / "poses.bin");
  fs::create_symlink(dir_ / "base.yaml", out() / "runs" / "0001" / "poses.bin");
  ExpectRefusedNaming(out() / "runs" / "0001" / "poses.bin");
  EXPECT_TRUE(fs::exists(dir_ / "base.yaml"));
}

TEST_F(OwnershipTest, AUsersFileOrLinkNamedLikeARunIsNeverDeleted) {
  MakeDamagedSweep();
  fs::remove_all(out() / "runs" / "0002");
  WriteText(out() / "runs" / "0002", "not a folder\n");
  ExpectRefusedNaming(out() / "runs" / "0002");
  fs::remove(out() / "runs" / "0002");
  fs::create_directories(dir_ / "elsewhere");
  WriteText(dir_ / "elsewhere" / "keep.txt", "keep\n");
  fs::create_directory_symlink(dir_ / "elsewhere", out() / "runs" / "0002");
  ExpectRefusedNaming(out() / "runs" / "0002");
  EXPECT_EQ(ReadText(dir_ / "elsewhere" / "keep.txt"), "keep\n");
}

TEST_F(OwnershipTest, ARunFolderWithoutItsManifestHoldingAUsersFileIsNeverDeleted) {
  MakeDamagedSweep();
  fs::remove(out() / "runs" / "0003" / "manifest.json");
  WriteText(out() / "runs" / "0003" / "notes.txt", "mine\n");
  fs::remove_all(out() / "runs" / "0001");  // the other damaged ones: clean
  fs::remove_all(out() / "runs" / "0002");
  ExpectRefusedNaming(out() / "runs" / "0003" / "notes.txt");
}

// ---- 2. shards stable for a submission; unfinished.txt true after a local sweep

// The sequence that lost points: plan -> shard 1/2 -> merge -> shard 0/2 -> merge. Before, the merge
// rewrote the list the shards index into, and shard 0/2 then missed points 2, 6 and 10.
TEST_F(ClusterTest, AMergeBetweenShardsChangesNoShardsPoints) {
  SweepFile("[5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110]");
  FakeRunEnv env(log_);
  std::string err;
  ASSERT_EQ(Run(Options(SweepAction::kPlan), &err), kSweepExitOk);
  EXPECT_NE(err.find("(submission 1)"), std::string::npos) << err;
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "1/2")), kSweepExitOk);
  EXPECT_EQ(Run(Options(SweepAction::kMerge), &err), kSweepExitRunsFailed);
  EXPECT_EQ(LinesOf(out() / "unfinished.txt"), (std::vector<std::string>{"0", "2", "4", "6", "8", "10"}));
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "0/2")), kSweepExitOk);
  EXPECT_EQ(Run(Options(SweepAction::kMerge), &err), kSweepExitOk) << err;
  EXPECT_NE(err.find("12 ok, 0 diverged, 0 failed, 0 not run"), std::string::npos) << err;
  EXPECT_EQ(CountPrefix(log_, "start"), 12);  // each point once
  for (int i = 0; i < 12; ++i) {
    char name[8];
    std::snprintf(name, sizeof name, "%04d", i);
    EXPECT_EQ(CountPrefix(log_, std::string("start ") + name), 1) << name;
  }
}

// A later --plan is a new submission; a shard of the earlier one (a task still queued, which names
// its submission) keeps its points; without --submission a shard takes the latest.
TEST_F(ClusterTest, AShardKeepsItsSubmissionsListWhenANewPlanIsMade) {
  SweepFile("[5, 10, 20, 30, 40, 50]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "0/3")), kSweepExitOk);  // 0, 3
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);         // 1 2 4 5
  EXPECT_EQ(LinesOf(out() / "submissions" / "2.txt").size(), 5u);  // a comment + 4 points
  SweepOptions old = Options(SweepAction::kShard, "1/3");
  old.submission = 1;  // its list: 0..5, entries 1 and 4
  ASSERT_EQ(RunSweep(old), kSweepExitOk);
  EXPECT_EQ(CountPrefix(log_, "start 0001"), 1);
  EXPECT_EQ(CountPrefix(log_, "start 0004"), 1);
  EXPECT_EQ(CountPrefix(log_, "start"), 4);
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "0/1")), kSweepExitOk);  // latest: 2, 5 left
  EXPECT_EQ(CountPrefix(log_, "start"), 6);
  old.submission = 7;
  const std::string what = Refused(old);
  EXPECT_NE(what.find("argument '--submission': value '7' is not a submission of this folder"), std::string::npos) << what;
  EXPECT_NE(what.find("1 to 2"), std::string::npos) << what;
  EXPECT_EQ(CountSubstring(what, "allowed:"), 1) << what;
}

TEST_F(ClusterTest, ALocalSweepKeepsUnfinishedTxtTrueToItsSummary) {
  SweepFile("[5, 7, 20]");  // k = 7 fails
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  EXPECT_EQ(LinesOf(out() / "unfinished.txt"), (std::vector<std::string>{"0", "1", "2"}));
  EXPECT_EQ(RunSweep(Options()), kSweepExitRunsFailed);
  EXPECT_EQ(LinesOf(out() / "unfinished.txt"), std::vector<std::string>{"1"});
  // A folder never planned gets none (nothing shares it out).
  const fs::path plain = dir_ / "plain";
  EXPECT_EQ(RunSweep(Options(SweepAction::kRun, "", plain)), kSweepExitRunsFailed);
  EXPECT_FALSE(fs::exists(plain / "unfinished.txt"));
}

// ---- 3. every holder of the lock recorded and named; the same decision wherever it is asked

TEST_F(ClusterTest, EveryHolderIsRecordedAndTheLiveOnesAreNamed) {
  SweepFile("[5, 10]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  // The finished plan left .sweep.lock naming it; that is not a holder now.
  WriteText(out() / ".sweep.lock", "6261 vm-that-planned\n");
  // Two shards hold the lock: one of this host (a live process), one of another host.
  FolderLock here(out());
  ASSERT_EQ(here.TryLockShared(), FolderLock::Shared::kHeld);
  ChildProcess live({"/bin/sleep", "30"}, dir_ / "sleep.log");
  const io::ProcessIdentity shard0 = *io::ProcessOnThisHost(live.pid());
  fs::create_directories(out() / ".sweep.holders");
  WriteText(out() / ".sweep.holders" / "shard0",
            "role: shard 0/2\nhost: " + FolderLock::HostName() + "\npid_namespace: " + io::PidNamespace() +
                "\npid: " + std::to_string(shard0.pid) + "\nstart: " + std::to_string(shard0.start) +
                "\nboot: " + shard0.boot + "\nsince: 2026-12-25T08:40:00Z\n");
  const FolderLock::Record mine = here.Records().at(0);
  EXPECT_EQ(mine.role, "shard 0/2");
  EXPECT_EQ(mine.host, FolderLock::HostName());
  EXPECT_EQ(mine.pid, static_cast<long>(live.pid()));
  EXPECT_EQ(FolderLock::StateOf(mine), FolderLock::Liveness::kAlive);
  WriteText(out() / ".sweep.holders" / "node2-4026531836-77-123",
            "role: shard 1/2\nhost: node2\npid_namespace: 4026531836\npid: 77\nstart: 123\n"
            "boot: 0badb00t\nsince: 2026-12-25T08:40:01Z\n");
  // A dead holder of this host (a shard that was SIGKILLed): not named.
  io::ProcessIdentity dead = io::ThisProcess();
  WriteText(out() / ".sweep.holders" / "dead",
            "role: shard 9/10\nhost: " + FolderLock::HostName() + "\npid_namespace: " + io::PidNamespace() +
                "\npid: " + std::to_string(dead.pid) + "\nstart: " + std::to_string(dead.start + 1) +
                "\nboot: " + dead.boot + "\nsince: 2026-12-25T08:00:00Z\n");
  for (SweepAction action : {SweepAction::kMerge, SweepAction::kRun, SweepAction::kPlan}) {
    const std::string what = Refused(Options(action));
    EXPECT_NE(what.find("shard 1/2 on node2 (pid 77, since 2026-12-25T08:40:01Z) "
                        "[another host: not checked from here]"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("is in use by shard 0/2 on " + FolderLock::HostName() + " (pid " + std::to_string(live.pid()) +
                        ", since 2026-12-25T08:40:00Z), shard 1/2 on node2"),
              std::string::npos)
        << what;
    EXPECT_EQ(what.find("vm-that-planned"), std::string::npos) << what;
    EXPECT_EQ(what.find("9/10"), std::string::npos) << what;
    EXPECT_EQ(CountSubstring(what, "allowed:"), 1) << what;
  }
  // A shard beside them is fine, and records itself while it runs; its record goes when it ends.
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "1/2")), kSweepExitOk);
  EXPECT_EQ(here.Records().size(), 3u);  // shard 0/2, node2, the dead one (an exclusive holder cleans)
  live.Signal(SIGKILL);
  while (!live.Poll()) ::usleep(1000);
}

TEST_F(ClusterTest, AnExclusiveHolderIsNamedToAShardAndRemovesDeadRecords) {
  SweepFile("[5, 10]");
  FakeRunEnv env(log_);
  fs::create_directories(out());
  {
    FolderLock sweep(out());
    ASSERT_TRUE(sweep.TryLock());
    sweep.Register("sweep");
    const std::string what = Refused(Options(SweepAction::kShard, "0/2"));
    EXPECT_NE(what.find("is in use by sweep on " + FolderLock::HostName() + " (pid " + std::to_string(::getpid())),
              std::string::npos)
        << what;
  }
  EXPECT_TRUE(FolderLock::RecordsIn(out()).empty());  // released: its record went with it
  io::ProcessIdentity dead = io::ThisProcess();
  fs::create_directories(out() / ".sweep.holders");
  WriteText(out() / ".sweep.holders" / "dead",
            "role: sweep\nhost: " + FolderLock::HostName() + "\npid_namespace: " + io::PidNamespace() +
                "\npid: " + std::to_string(dead.pid) + "\nstart: " + std::to_string(dead.start + 1) +
                "\nboot: " + dead.boot + "\nsince: 2026-12-25T08:00:00Z\n");
  ASSERT_EQ(RunSweep(Options()), kSweepExitOk);
  EXPECT_TRUE(FolderLock::RecordsIn(out()).empty());
}

// A shard that starts while a merge (or a plan) holds the folder waits for it (a user's merge while
// a throttled array's next task starts must not cost that task); beside a local sweep it is refused.
TEST_F(ClusterTest, AShardWaitsForAMergeToEndButIsRefusedBesideASweep) {
  SweepFile("[5, 10]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  std::optional<FolderLock> merge(std::in_place, out());
  ASSERT_TRUE(merge->TryLock());
  merge->Register("sweep");
  EXPECT_NE(Refused(Options(SweepAction::kShard, "0/1")).find("is in use by sweep on "), std::string::npos);
  merge.reset();
  // The merge: another process holding the lock (util-linux flock) until this test creates
  // `release`, with its record.
  const fs::path release = dir_ / "release-merge";
  ChildProcess holder({"/usr/bin/flock", "-x", (out() / ".sweep.lock").string(), "/bin/sh", "-c",
                       "while [ ! -e \"$0\" ]; do sleep 0.01; done", release.string()},
                      dir_ / "flock.log");
  ASSERT_TRUE(
      refshape::testing::WaitUntil([&] { return !FolderLock(out()).TryLock(); }, kGuardSeconds));
  const io::ProcessIdentity m = *io::ProcessOnThisHost(holder.pid());
  WriteText(out() / ".sweep.holders" / "merge",
            "role: merge\nhost: " + FolderLock::HostName() + "\npid_namespace: " + io::PidNamespace() +
                "\npid: " + std::to_string(m.pid) + "\nstart: " + std::to_string(m.start) + "\nboot: " + m.boot +
                "\nsince: 2026-12-25T09:00:00Z\n");
  ::setenv("SWEEP_DRIVER_SHARD", "0/1", 1);
  ChildProcess shard({SWEEP_DRIVER, (dir_ / "s.yaml").string(), out().string(), "1", SWEEP_FAKE_RUNNER},
                     dir_ / "driver.log");
  ::unsetenv("SWEEP_DRIVER_SHARD");
  EXPECT_TRUE(refshape::testing::WaitUntil(
      [&] { return ReadText(dir_ / "driver.log").find("waiting") != std::string::npos; },
      kGuardSeconds));
  EXPECT_NE(ReadText(dir_ / "driver.log").find("in use by merge on " + FolderLock::HostName()), std::string::npos)
      << ReadText(dir_ / "driver.log");
  EXPECT_FALSE(shard.Poll().has_value());  // still waiting: the merge holds the lock until released
  EXPECT_EQ(CountPrefix(log_, "start"), 0);
  WriteText(release, "");
  std::optional<ChildExit> e;
  ASSERT_TRUE(
      refshape::testing::WaitUntil([&] { return (e = shard.Poll()).has_value(); }, kGuardSeconds));
  EXPECT_EQ(e->code, kSweepExitOk) << ReadText(dir_ / "driver.log");
  EXPECT_EQ(CountPrefix(log_, "start"), 2);
}

// ---- 4. leftovers of other hosts, duplicates, shard file names

TEST_F(ClusterTest, AnotherHostsLeftoversAreKeptNamedAndRemovedByCleanHost) {
  SweepFile("[5, 10, 20]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  io::ProcessIdentity node9 = io::ThisProcess();
  node9.host = io::HostToken("node9");
  node9.pid = 4242;
  const fs::path left = out() / "runs" / io::TemporaryName("0001", "partial", node9);
  fs::create_directories(left);
  WriteText(left / "timeseries.csv", "t\n");
  WriteText(out() / ".sweep.holders" / "node9-4026531836-4242-1",
            "role: shard 1/3\nhost: node9\npid_namespace: 4026531836\npid: 4242\nstart: 1\nboot: 12345678\n"
            "since: 2026-12-25T08:00:00Z\n");
  // The shard that owns point 1 does not compute it beside what may be another host's run of it.
  std::string err;
  EXPECT_EQ(Run(Options(SweepAction::kShard, "1/3"), &err), kSweepExitOk) << err;
  EXPECT_NE(err.find("run 0001 is being computed by another process (on another host"), std::string::npos) << err;
  EXPECT_NE(err.find("1 left to the process computing them"), std::string::npos) << err;
  EXPECT_EQ(CountPrefix(log_, "start 0001"), 0);
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "0/3")), kSweepExitOk);
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "2/3")), kSweepExitOk);
  // The merge keeps it and says whose it is and what removes it.
  EXPECT_EQ(Run(Options(SweepAction::kMerge), &err), kSweepExitRunsFailed);
  EXPECT_TRUE(fs::exists(left));
  EXPECT_NE(err.find("kept 1 temporaries"), std::string::npos) << err;
  EXPECT_NE(err.find("1 of host node9 (" + node9.host + ")"), std::string::npos) << err;
  EXPECT_NE(err.find("--clean-host HOST"), std::string::npos) << err;
  // This host is not another host; then node9's leftovers go.
  SweepOptions clean = Options(SweepAction::kCleanHost);
  clean.clean_host = FolderLock::HostName();
  EXPECT_NE(Refused(clean).find("is this host"), std::string::npos);
  clean.clean_host = "node9";
  EXPECT_EQ(Run(clean, &err), kSweepExitOk);
  EXPECT_NE(err.find("removed 1 temporaries and 1 holder records"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(left));
  EXPECT_TRUE(FolderLock::RecordsIn(out()).empty());
  // Then the point runs and the sweep completes.
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "1/3")), kSweepExitOk);
  EXPECT_EQ(Run(Options(SweepAction::kMerge), &err), kSweepExitOk) << err;
}

TEST_F(ClusterTest, AShardSkipsAPointALiveProcessIsComputingAndOneAnotherShardFinished) {
  SweepFile("[5, 10, 20]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  ChildProcess other({"/bin/sleep", "30"}, dir_ / "sleep.log");
  const fs::path busy = out() / "runs" / io::TemporaryName("0002", "partial", *io::ProcessOnThisHost(other.pid()));
  fs::create_directories(busy);
  // Point 0 finished by "another shard" after this one planned its work: kept, not run again.
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "0/3")), kSweepExitOk);
  std::string err;
  SweepOptions all = Options(SweepAction::kShard, "0/1");
  all.jobs = 1;
  EXPECT_EQ(Run(all, &err), kSweepExitOk) << err;
  EXPECT_NE(err.find("run 0002 is being computed by another process (pid " + std::to_string(other.pid())),
            std::string::npos)
      << err;
  EXPECT_EQ(CountPrefix(log_, "start 0000"), 1);
  EXPECT_EQ(CountPrefix(log_, "start 0001"), 1);
  EXPECT_EQ(CountPrefix(log_, "start 0002"), 0);
  other.Signal(SIGKILL);
  while (!other.Poll()) ::usleep(1000);
}

// The same shard in two processes at once (a requeued task beside its original): each claims the
// point it runs (runs/.claim-NNNN.claim-<process>), and the other leaves a claimed point alone.
// The order is enforced, not left to the scheduler: each point's fake run, once started (and so
// claimed), waits for a file this test creates (FAKE_RUN_HOLD_<NAME>), so that
//   A claims 0000 and holds it; B, started then, finds 0000 claimed, claims 0001 and holds it;
//   0000 is released: A, done with it, finds 0001 claimed by B and ends; then 0001 is released.
// One outcome is possible: each names the other's point as being computed, each point runs once.
TEST_F(ClusterTest, TwoProcessesOfOneShardLeaveEachOthersClaimedPointsAlone) {
  SweepFile("[5, 10]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  const fs::path release0 = dir_ / "release-0000", release1 = dir_ / "release-0001";
  ::setenv("FAKE_RUN_HOLD_0000", release0.c_str(), 1);
  ::setenv("FAKE_RUN_HOLD_0001", release1.c_str(), 1);
  ::setenv("SWEEP_DRIVER_SHARD", "0/1", 1);
  const std::vector<std::string> argv = {SWEEP_DRIVER, (dir_ / "s.yaml").string(), out().string(),
                                         "1", SWEEP_FAKE_RUNNER};
  std::optional<ChildProcess> a(std::in_place, argv, dir_ / "a.log");
  const bool a_holds_0 = refshape::testing::WaitUntil(
      [&] { return CountPrefix(log_, "writing 0000") == 1; }, kGuardSeconds);
  std::optional<ChildProcess> b;
  if (a_holds_0) b.emplace(argv, dir_ / "b.log");
  ::unsetenv("SWEEP_DRIVER_SHARD");
  ::unsetenv("FAKE_RUN_HOLD_0000");
  ::unsetenv("FAKE_RUN_HOLD_0001");
  ASSERT_TRUE(a_holds_0) << ReadText(log_);
  ASSERT_TRUE(refshape::testing::WaitUntil([&] { return CountPrefix(log_, "writing 0001") == 1; },
                                           kGuardSeconds))
      << ReadText(log_) << ReadText(dir_ / "b.log");
  WriteText(release0, "");
  std::optional<ChildExit> ea, eb;
  ASSERT_TRUE(
      refshape::testing::WaitUntil([&] { return (ea = a->Poll()).has_value(); }, kGuardSeconds))
      << ReadText(dir_ / "a.log");
  EXPECT_FALSE(b->Poll().has_value());  // still holding 0001
  WriteText(release1, "");
  ASSERT_TRUE(
      refshape::testing::WaitUntil([&] { return (eb = b->Poll()).has_value(); }, kGuardSeconds))
      << ReadText(dir_ / "b.log");
  const std::string a_log = ReadText(dir_ / "a.log"), b_log = ReadText(dir_ / "b.log");
  EXPECT_EQ(ea->code, kSweepExitOk) << a_log;
  EXPECT_EQ(eb->code, kSweepExitOk) << b_log;
  EXPECT_EQ(CountPrefix(log_, "start 0000"), 1);
  EXPECT_EQ(CountPrefix(log_, "start 0001"), 1);
  EXPECT_NE(
      b_log.find("run 0000 is being computed by another process (pid " + std::to_string(a->pid())),
      std::string::npos)
      << b_log;
  EXPECT_NE(
      a_log.find("run 0001 is being computed by another process (pid " + std::to_string(b->pid())),
      std::string::npos)
      << a_log;
  EXPECT_NE(a_log.find("1 left to the process computing them"), std::string::npos) << a_log;
  EXPECT_NE(b_log.find("1 left to the process computing them"), std::string::npos) << b_log;
  std::string names;
  for (const auto& entry : fs::directory_iterator(out() / "runs")) names += entry.path().filename().string() + " ";
  EXPECT_EQ(names.find(".claim-"), std::string::npos) << names;  // both released theirs
  std::string err;
  EXPECT_EQ(Run(Options(SweepAction::kMerge), &err), kSweepExitOk) << err;
  EXPECT_EQ(err.find("computed twice"), std::string::npos) << err;
}

// Two attempts at one point that overlapped in time (a requeued task beside its original, which
// neither could see in time): the merge names them; the summary is the one point's result.
TEST_F(ClusterTest, TheMergeNamesAPointComputedTwiceAtOnceAndItsSummaryIsUnaffected) {
  SweepFile("[5, 10, 20, 30]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kRun, "", dir_ / "local")), kSweepExitOk);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "0/2")), kSweepExitOk);
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "1/2")), kSweepExitOk);
  // The requeued copy of shard 1/2 on another host: it ran point 1 while the original did.
  std::string original;
  for (const auto& e : fs::directory_iterator(out() / "shards"))
    if (e.path().filename().string().rfind("shard-1-of-2-", 0) == 0) original = e.path().filename().string();
  ASSERT_FALSE(original.empty());
  std::string started, ended;
  for (const std::string& line : LinesOf(out() / "shards" / original))
    if (line.rfind("1,ok,", 0) == 0) {
      started = line.substr(5, line.find(',', 5) - 5);
      ended = line.substr(line.rfind(',') + 1);
    }
  ASSERT_FALSE(started.empty());
  WriteText(out() / "shards" / "shard-1-of-2-node2-4026531836-99-5.csv",
            "index,status,started,ended\n1,ok," + started + "," + ended + "\n");
  std::string err;
  EXPECT_EQ(Run(Options(SweepAction::kMerge), &err), kSweepExitOk) << err;
  EXPECT_NE(err.find("run 0001 was computed twice at once"), std::string::npos) << err;
  EXPECT_NE(err.find("shard-1-of-2-node2-4026531836-99-5.csv"), std::string::npos) << err;
  EXPECT_EQ(CountSubstring(err, "computed twice"), 1) << err;
  EXPECT_EQ(ReadText(out() / "summary.csv"), ReadText(dir_ / "local" / "summary.csv"));
}

TEST_F(ClusterTest, AShardFileIsNamedUniquelyAndExistsEvenWhenNothingRan) {
  SweepFile("[5, 10]");
  FakeRunEnv env(log_);
  ASSERT_EQ(RunSweep(Options(SweepAction::kPlan)), kSweepExitOk);
  ASSERT_EQ(RunSweep(Options(SweepAction::kShard, "0/1")), kSweepExitOk);
  std::string err;
  ASSERT_EQ(Run(Options(SweepAction::kShard, "0/1"), &err), kSweepExitOk);  // every point done
  const std::string tail = " -> ";
  const std::size_t at = err.rfind(tail);
  ASSERT_NE(at, std::string::npos) << err;
  const fs::path printed = err.substr(at + tail.size(), err.find('\n', at) - at - tail.size());
  EXPECT_TRUE(fs::exists(printed)) << printed;
  // The first shard's rows, then nothing (one process: one file, appended; two processes never share one).
  EXPECT_EQ(LinesOf(printed).size(), 3u);
  EXPECT_EQ(LinesOf(printed).at(0), "index,status,started,ended");
  // host, PID namespace, pid and start time of the process that wrote it
  const io::ProcessIdentity& me = io::ThisProcess();
  EXPECT_EQ(printed.filename().string(), "shard-0-of-1-" + FolderLock::HostName() + "-" + io::PidNamespace() +
                                             "-" + std::to_string(me.pid) + "-" + std::to_string(me.start) + ".csv");
  EXPECT_EQ(std::distance(fs::directory_iterator(out() / "shards"), fs::directory_iterator()), 1);
}

TEST(HostToken, APidNamespaceOtherThanTheInitialOneIsAnotherHost) {
  EXPECT_EQ(io::HostToken("node1"), io::HostToken("node1", io::kInitialPidNamespace));
  EXPECT_NE(io::HostToken("node1"), io::HostToken("node1", "4026532999"));
  EXPECT_NE(io::HostToken("node1", "4026532998"), io::HostToken("node1", "4026532999"));
  EXPECT_NE(io::HostToken("node1"), io::HostToken("node2"));
  EXPECT_EQ(io::ThisProcess().host, io::HostToken(FolderLock::HostName(), io::PidNamespace()));
}

// ---- 8. job scripts, --dry-run, progress

TEST_F(ClusterTest, DryRunWritesTheJobScriptsWithTheUsersLinesAndPrintsTheSbatchCommands) {
  SweepFile("[5, 10, 20, 30]");
  const char* path = std::getenv("PATH");
  const std::string old = path ? path : "";
  ::setenv("PATH", (dir_ / "no-slurm-here").c_str(), 1);  // no sbatch: a dry run does not need it
  SweepOptions o = Options();
  o.engine = "slurm";
  o.dry_run = true;
  o.tasks = 2;
  o.sbatch = {"--partition=long", "--time=0:30:00"};
  o.job_setup = {"module load gcc/12", "source /shared/venv/bin/activate"};
  o.job_prefix = "apptainer exec /shared/refshape.sif";
  ::testing::internal::CaptureStdout();
  std::string err;
  const int rc = Run(o, &err);
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ::setenv("PATH", old.c_str(), 1);
  ASSERT_EQ(rc, kSweepExitOk) << err;
  const std::string shard = ReadText(out() / "slurm" / "shard.sh"), merge = ReadText(out() / "slurm" / "merge.sh");
  for (const std::string& script : {shard, merge}) {
    const std::size_t setup = script.find("module load gcc/12\nsource /shared/venv/bin/activate\n");
    const std::size_t exec = script.find("exec apptainer exec /shared/refshape.sif '");
    EXPECT_NE(setup, std::string::npos) << script;
    EXPECT_NE(exec, std::string::npos) << script;
    EXPECT_LT(setup, exec) << script;
  }
  EXPECT_NE(shard.find("--shard \"$SLURM_ARRAY_TASK_ID/2\" --submission 1 "), std::string::npos) << shard;
  const std::string dir = fs::absolute(out()).lexically_normal().string();
  EXPECT_EQ(printed, "sbatch --parsable --job-name=refshape-shard --array=0-1 --output=" + dir +
                         "/slurm/shard-%A_%a.out --partition=long --time=0:30:00 " + dir + "/slurm/shard.sh\n"
                         "sbatch --parsable --job-name=refshape-merge --dependency=afterany:ARRAY_JOB_ID --output=" +
                         dir + "/slurm/merge-%j.out --partition=long --time=0:30:00 " + dir + "/slurm/merge.sh\n");
  EXPECT_FALSE(fs::exists(out() / "slurm" / "jobs.txt"));  // nothing submitted
  EXPECT_FALSE(fs::exists(log_));
  // A line with a newline in it is not a line.
  o.job_setup = {"module load gcc\nrm -rf /"};
  const std::string what = Refused(o);
  EXPECT_NE(what.find("--job-setup"), std::string::npos) << what;
  EXPECT_EQ(CountSubstring(what, "allowed:"), 1) << what;
}

TEST_F(ClusterTest, ProgressOnANonTerminalIsALineEveryTenthOfTheRunsNotOneARun) {
  SweepFile("[5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 130, 140, 150, 160, 170, 180, 190, "
            "200, 210, 220, 230, 240, 250, 260, 270, 280, 290, 300, 310, 320, 330, 340, 350, 360, 370, 7, 390]");
  FakeRunEnv env(log_);
  std::string err;
  EXPECT_EQ(Run(Options(), &err), kSweepExitRunsFailed);  // k = 7 fails
  const int lines = CountSubstring(err, "sweep: [");
  EXPECT_GE(lines, 10) << err;
  EXPECT_LE(lines, 12) << err;  // 40 runs: every 4th, the failed one, the last
  EXPECT_NE(err.find("sweep: [40/40]"), std::string::npos) << err;
  EXPECT_NE(err.find("run 0038 failed: exit code 3"), std::string::npos) << err;
  SweepOptions o = Options();
  o.progress_seconds = 0;
  EXPECT_NE(Refused(o).find("--progress-seconds"), std::string::npos);
}

// ---- 13/14. messages and help of the scale-out options

TEST_F(ClusterTest, ScaleOutMessagesNameTheOptionAtFaultAndSayAllowedOnce) {
  SweepFile("[5, 10]");
  std::string what = Refused(Options(SweepAction::kShard, "2/2"));
  EXPECT_EQ(CountSubstring(what, "allowed:"), 1) << what;
  EXPECT_NE(what.find("argument '--shard': value '2/2' is not a shard; allowed: I/N with whole numbers 0 <= I < N"),
            std::string::npos)
      << what;
  SweepOptions o = Options();
  o.tasks = 3;
  what = Refused(o);
  EXPECT_NE(what.find("argument '--tasks': value '3' needs --engine slurm"), std::string::npos) << what;
  EXPECT_EQ(what.find("'local'"), std::string::npos) << what;
  o = Options();
  o.throttle = 2;
  EXPECT_NE(Refused(o).find("argument '--throttle'"), std::string::npos);
  o = Options();
  o.dry_run = true;
  EXPECT_NE(Refused(o).find("argument '--dry-run'"), std::string::npos);
  o = Options();
  o.submission = 2;
  EXPECT_NE(Refused(o).find("argument '--submission': value '2' needs --shard"), std::string::npos);
  EXPECT_FALSE(fs::exists(out()));
}

TEST(SweepHelp, ExplainsJobsZeroAndTheClusterOptions) {
  const refshape::testing::CliResult r = refshape::testing::RunRefshape({"sweep", "--help"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* what : {"0 for one per hardware thread", "--dry-run", "--job-setup", "--job-prefix",
                           "--submission", "--clean-host", "--progress-seconds"})
    EXPECT_NE(r.out.find(what), std::string::npos) << what << "\n" << r.out;
}

// The exit code of a sweep stopped by SIGTERM, as experiments/README.md states it: what the
// command returns (tests/cli/signal_cli_test.cc signals it) is 143 for SIGTERM, 130 for SIGINT.
TEST(SweepDocs, TheExitCodesOfAStoppedSweepAreTheOnesTheCommandReturns) {
  const std::string readme = ReadText(fs::path(REFSHAPE_SOURCE_DIR) / "experiments" / "README.md");
  const std::size_t at = readme.find("**Exit code**");
  ASSERT_NE(at, std::string::npos);
  const std::string para = readme.substr(at, readme.find("\n\n", at) - at);
  EXPECT_NE(para.find("130 interrupted by SIGINT (Ctrl-C), 143 by SIGTERM"), std::string::npos) << para;
  const std::size_t ctrl = readme.find("**Ctrl-C / SIGTERM**");
  ASSERT_NE(ctrl, std::string::npos);
  const std::string stop = readme.substr(ctrl, readme.find("\n\n", ctrl) - ctrl);
  EXPECT_EQ(stop.find("the exit code is 130."), std::string::npos) << stop;
  EXPECT_NE(stop.find("130 (SIGINT) or 143 (SIGTERM)"), std::string::npos) << stop;
}

}  // namespace
}  // namespace refshape::experiments
