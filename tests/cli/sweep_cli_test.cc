// `refshape sweep` as a user meets it, with the real simulator: identical sweeps give byte-identical
// summaries (timing in timing.csv), the scale-out steps and options on the command line, and the
// recording levels (record.level) with the disk they take.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_util.h"
#include "refshape/run_folder/manifest.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

std::uintmax_t FolderBytes(const fs::path& dir) {
  std::uintmax_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}

TEST(SweepCli, TheSameSweepTwiceGivesByteIdenticalSummariesAndTimingApart) {
  ScratchDir d("sweep_identical");
  d.Write("s.yaml", "base: " + kWood +
                        "\nset: {duration: 0.3, record.pose_rate: 0}\naxes:\n"
                        "  - {key: strategy.shaper.k, values: [30, 60]}\n");
  for (const char* out : {"a", "b"}) {
    const CliResult r = RunRefshape({"sweep", (d / "s.yaml").string(), "--out", (d / out).string(),
                                     "--jobs", out[0] == 'a' ? "2" : "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const std::string a = d.Read("a/summary.csv");
  EXPECT_EQ(a, d.Read("b/summary.csv"));
  EXPECT_EQ(FirstLine(a).find("wall_time"), std::string::npos) << FirstLine(a);
  EXPECT_EQ(FirstLine(a).find("real_time_factor"), std::string::npos) << FirstLine(a);
  EXPECT_NE(FirstLine(a).find("peak_force_measured"), std::string::npos) << FirstLine(a);
  const std::string timing = d.Read("a/timing.csv");
  EXPECT_EQ(FirstLine(timing), "index,run,wall_time,real_time_factor");
  std::istringstream rows(timing);
  std::string line;
  std::getline(rows, line);
  int with_time = 0;
  while (std::getline(rows, line)) {
    std::istringstream cells(line);
    std::string index, run, wall;
    std::getline(cells, index, ',');
    std::getline(cells, run, ',');
    std::getline(cells, wall, ',');
    EXPECT_GT(std::stod(wall), 0.0) << line;
    ++with_time;
  }
  EXPECT_EQ(with_time, 2);
}

// The fork runner (a forked child per point calling the library's run of a point, the robot loaded once in the
// sweep) and the exec runner (a new `refshape run` process per point) give the same results.
TEST(SweepCli, ForkAndExecRunnersGiveByteIdenticalSummariesAndMetrics) {
  ScratchDir d("sweep_runners");
  d.Write("s.yaml", "base: " + kWood +
                        "\nset: {duration: 0.3, record.pose_rate: 0}\naxes:\n"
                        "  - {key: strategy.shaper.k, values: [30, 60, 90]}\n");
  for (const char* runner : {"exec", "fork"}) {
    const CliResult r = RunRefshape({"sweep", (d / "s.yaml").string(), "--out", (d / runner).string(),
                                     "--jobs", "2", "--runner", runner});
    ASSERT_EQ(r.exit_code, 0) << runner << ": " << r.err;
  }
  const std::string summary = d.Read("exec/summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 4) << summary;
  EXPECT_EQ(d.Read("fork/summary.csv"), summary);
  for (const char* run : {"0000", "0001", "0002"}) {
    // Everything but the run's own timing (wall_time and real_time_factor, the last two keys).
    auto without_timing = [](std::string m) { return m.substr(0, m.find("\"wall_time\"")); };
    const std::string metrics = without_timing(d.Read(std::string("exec/runs/") + run + "/metrics.json"));
    ASSERT_GT(metrics.size(), 100u) << run;
    EXPECT_EQ(without_timing(d.Read(std::string("fork/runs/") + run + "/metrics.json")), metrics) << run;
    EXPECT_EQ(run_folder::VerifyRunFolder(d / "fork" / "runs" / run), "") << run;
    // The forked child reports as `refshape run` does, into the run's log.
    EXPECT_NE(d.Read(std::string("fork/runs/") + run + ".log").find("refshape run: "), std::string::npos)
        << run;
    // It runs the point through the same library call as `refshape run` (sim/run_point.h), and its
    // manifest records what the exec runner's process records: the version, the revision and the
    // command line `EXE run POINT.yaml --out RUN` (only the folder differs).
    auto field = [](const std::string& manifest, const std::string& key) {
      const std::string open = "\"" + key + "\": \"";
      const std::size_t at = manifest.find(open);
      if (at == std::string::npos) return std::string("<no " + key + ">");
      const std::size_t from = at + open.size();
      return manifest.substr(from, manifest.find('"', from) - from);
    };
    const std::string exec_manifest = d.Read(std::string("exec/runs/") + run + "/manifest.json");
    const std::string fork_manifest = d.Read(std::string("fork/runs/") + run + "/manifest.json");
    for (const char* key : {"version", "git_revision"})
      EXPECT_EQ(field(fork_manifest, key), field(exec_manifest, key)) << run << " " << key;
    std::string exec_command = field(exec_manifest, "command_line");
    for (std::size_t at; (at = exec_command.find("/exec/")) != std::string::npos;) exec_command.replace(at, 6, "/fork/");
    EXPECT_EQ(field(fork_manifest, "command_line"), exec_command) << run;
    EXPECT_NE(exec_command.find(std::string(" run ") + (d / "fork" / "points" / run).string() + ".yaml --out "),
              std::string::npos)
        << exec_command;
  }
  const CliResult bad = RunRefshape({"sweep", (d / "s.yaml").string(), "--out", (d / "bad").string(),
                                     "--runner", "thread"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(d / "bad"));
}

TEST(SweepCli, PlanShardMergeFromTheCommandLine) {
  ScratchDir d("sweep_shards");
  d.Write("s.yaml", "base: " + kWood +
                        "\nset: {duration: 0.3, record.pose_rate: 0, record.level: metrics}\naxes:\n"
                        "  - {key: strategy.shaper.k, values: [30, 60, 90]}\n");
  const std::string s = (d / "s.yaml").string(), out = (d / "sw").string();
  ASSERT_EQ(RunRefshape({"sweep", s, "--out", out, "--plan"}).exit_code, 0);
  EXPECT_EQ(d.Read("sw/unfinished.txt"), "0\n1\n2\n");
  const CliResult half = RunRefshape({"sweep", s, "--out", out, "--shard", "0/2"});
  ASSERT_EQ(half.exit_code, 0) << half.err;
  const CliResult partial = RunRefshape({"sweep", s, "--out", out, "--merge"});
  EXPECT_EQ(partial.exit_code, 1);
  EXPECT_NE(partial.err.find("not run: 0001"), std::string::npos) << partial.err;
  EXPECT_EQ(d.Read("sw/unfinished.txt"), "1\n");
  ASSERT_EQ(RunRefshape({"sweep", s, "--out", out, "--shard", "0/1"}).exit_code, 0);
  const CliResult merged = RunRefshape({"sweep", s, "--out", out, "--merge"});
  EXPECT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_NE(merged.err.find("3 ok, 0 diverged, 0 failed, 0 not run"), std::string::npos) << merged.err;
  for (const char* run : {"0000", "0001", "0002"})
    EXPECT_EQ(run_folder::VerifyRunFolder(d / "sw" / "runs" / run), "") << run;

  // Bad combinations: exit 2 with one line, nothing written.
  for (const std::vector<std::string>& bad : std::vector<std::vector<std::string>>{
           {"--shard", "2/2"}, {"--tasks", "3"}, {"--engine", "pbs"}, {"--engine", "slurm", "--merge"}}) {
    std::vector<std::string> args = {"sweep", s, "--out", (d / "bad").string()};
    args.insert(args.end(), bad.begin(), bad.end());
    const CliResult r = RunRefshape(args);
    EXPECT_EQ(r.exit_code, 2) << bad[0] << " " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // one line
  }
  EXPECT_FALSE(fs::exists(d / "bad"));
}

// record.level: metrics keeps the metrics (the same as with the full record) and drops the time
// series and the poses: the disk per run of a big sweep.
TEST(SweepCli, AMetricsOnlyRecordHasTheSameMetricsInAFractionOfTheDisk) {
  ScratchDir d("record_levels");
  const std::vector<std::string> common = {"run", kWood, "--set", "duration=2.4"};
  std::vector<std::string> full = common, lean = common;
  full.insert(full.end(), {"--out", (d / "full").string()});
  lean.insert(lean.end(), {"--set", "record.level=metrics", "--out", (d / "lean").string()});
  ASSERT_EQ(RunRefshape(full).exit_code, 0);
  ASSERT_EQ(RunRefshape(lean).exit_code, 0);
  EXPECT_EQ(run_folder::VerifyRunFolder(d / "lean"), "");
  auto without_timing = [](std::string m) {
    return m.substr(0, m.find("\"wall_time\""));
  };
  EXPECT_EQ(without_timing(d.Read("lean/metrics.json")), without_timing(d.Read("full/metrics.json")));
  EXPECT_EQ(d.Read("lean/timeseries.csv"), FirstLine(d.Read("full/timeseries.csv")) + "\n");
  EXPECT_GT(FolderBytes(d / "full"), 500000u);
  // A fraction of the full folder (not a byte count: the resolved scenario and the manifest hold the
  // checkout's absolute path, whose length varies between machines).
  EXPECT_LT(FolderBytes(d / "lean") * 20, FolderBytes(d / "full"));
  EXPECT_NE(d.Read("lean/scenario.resolved.yaml").find("level: metrics"), std::string::npos);
}


// --engine slurm against stand-ins for sbatch and squeue (the real Slurm: scripts/slurm-test.sh):
// what is submitted (the array of shards with its throttle, the user's arguments after ours, the
// merge after the array), --wait's exit code, and a second run that finds nothing to submit.
class FakeSlurm {
 public:
  explicit FakeSlurm(const ScratchDir& d) : bin_(d / "bin"), log_(d / "sbatch.log") {
    fs::create_directories(bin_);
    // sbatch: logs its arguments, prints a job id, runs an array's tasks one after the other and
    // then (like afterany) the merge; with --wait it returns the merge's exit code.
    Write("sbatch",
          "#!/bin/bash\necho \"$*\" >> '" + log_.string() + "'\n"
          "id=$(( $(wc -l < '" + log_.string() + "') + 100 ))\necho \"$id\"\n"
          "array=; wait=0\nfor a in \"$@\"; do case $a in --array=*) array=${a#--array=};; --wait) wait=1;; esac; done\n"
          "script=${!#}\n"
          "if [[ -n $array ]]; then range=${array%%\\%*}; for i in $(seq 0 ${range#0-}); do "
          "SLURM_ARRAY_TASK_ID=$i bash \"$script\" >/dev/null 2>&1; done; exit 0; fi\n"
          "bash \"$script\" > \"$(dirname \"$script\")/merge-$id.out\" 2>&1; rc=$?\n"
          "(( wait )) && exit $rc; exit 0\n");
    Write("squeue", "#!/bin/bash\ncat '" + (bin_ / "queue").string() + "' 2>/dev/null; exit 0\n");
    const char* path = std::getenv("PATH");
    old_path_ = path ? path : "";
    ::setenv("PATH", (bin_.string() + ":" + old_path_).c_str(), 1);
  }
  ~FakeSlurm() { ::setenv("PATH", old_path_.c_str(), 1); }
  std::vector<std::string> Calls() const {
    std::ifstream in(log_);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  }
  void SetQueue(const std::string& text) const { std::ofstream(bin_ / "queue") << text; }

 private:
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(bin_ / name) << text;
    fs::permissions(bin_ / name, fs::perms::owner_all);
  }
  fs::path bin_, log_;
  std::string old_path_;
};

TEST(SweepCli, SlurmEngineSubmitsAnArrayOfShardsThenAMergeAndResubmitsOnlyWhatIsMissing) {
  ScratchDir d("sweep_fake_slurm");
  d.Write("s.yaml", "base: " + kWood +
                        "\nset: {duration: 0.3, record.pose_rate: 0, record.level: metrics}\naxes:\n"
                        "  - {key: strategy.shaper.k, values: [30, 60, 90]}\n");
  const std::string s = (d / "s.yaml").string(), out = (d / "sw").string();
  ASSERT_EQ(RunRefshape({"sweep", s, "--out", (d / "local").string()}).exit_code, 0);
  FakeSlurm slurm(d);
  const CliResult r = RunRefshape({"sweep", s, "--out", out, "--engine", "slurm", "--tasks", "2",
                                   "--throttle", "1", "--sbatch=--partition=long", "--wait"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(d.Read("sw/summary.csv"), d.Read("local/summary.csv"));
  const std::vector<std::string> calls = slurm.Calls();
  ASSERT_EQ(calls.size(), 2u);
  const std::string dir = fs::absolute(d / "sw").lexically_normal().string();
  EXPECT_EQ(calls[0], "--parsable --job-name=refshape-shard --array=0-1%1 --output=" + dir +
                          "/slurm/shard-%A_%a.out --partition=long " + dir + "/slurm/shard.sh");
  EXPECT_EQ(calls[1], "--parsable --job-name=refshape-merge --dependency=afterany:101 --output=" + dir +
                          "/slurm/merge-%j.out --wait --partition=long " + dir + "/slurm/merge.sh");
  EXPECT_EQ(d.Read("sw/slurm/jobs.txt"), "array 101\nmerge 102\n");
  EXPECT_NE(r.err.find("3 ok, 0 diverged, 0 failed, 0 not run"), std::string::npos) << r.err;

  // Everything has a result: nothing is submitted again.
  const CliResult again = RunRefshape({"sweep", s, "--out", out, "--engine", "slurm", "--wait"});
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("nothing to submit"), std::string::npos) << again.err;
  EXPECT_EQ(slurm.Calls().size(), 2u);
  // One point lost: only it is submitted (one task); while a job of the last submission is still
  // queued, nothing is.
  fs::remove_all(d / "sw" / "runs" / "0001");
  slurm.SetQueue("102 PENDING\n");
  const CliResult busy = RunRefshape({"sweep", s, "--out", out, "--engine", "slurm"});
  EXPECT_EQ(busy.exit_code, 2) << busy.err;
  EXPECT_NE(busy.err.find("still pending or running (array 101, merge 102)"), std::string::npos) << busy.err;
  slurm.SetQueue("");
  const CliResult missing = RunRefshape({"sweep", s, "--out", out, "--engine", "slurm", "--wait"});
  EXPECT_EQ(missing.exit_code, 0) << missing.err;
  ASSERT_EQ(slurm.Calls().size(), 4u);
  EXPECT_NE(slurm.Calls()[2].find("--array=0-0 "), std::string::npos) << slurm.Calls()[2];
  EXPECT_EQ(d.Read("sw/unfinished.txt"), "");
  EXPECT_EQ(d.Read("sw/summary.csv"), d.Read("local/summary.csv"));
}

TEST(SweepCli, SlurmEngineWithoutSlurmIsExitTwoBeforeAnythingIsWritten) {
  ScratchDir d("sweep_no_slurm");
  d.Write("s.yaml", "base: " + kWood + "\naxes:\n  - {key: strategy.shaper.k, values: [30, 60]}\n");
  const char* path = std::getenv("PATH");
  const std::string old = path ? path : "";
  ::setenv("PATH", (d / "nothing").c_str(), 1);
  const CliResult r = RunRefshape({"sweep", (d / "s.yaml").string(), "--out", (d / "sw").string(),
                                   "--engine", "slurm"});
  ::setenv("PATH", old.c_str(), 1);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("needs Slurm's sbatch, which is not on PATH"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "sw"));
}

}  // namespace
}  // namespace refshape::testing
