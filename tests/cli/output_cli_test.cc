// Output paths through the real binary (data loss, an output replacing its input, special files, exit codes): every command that writes
// (run, sweep, reproduce, render, shape) replaces or deletes only what it can prove it wrote; any
// other target is exit 2 with one stderr line naming the path, and nothing is touched (the listing
// and every file's content are the same before and after). The rule itself: io/output_path.h.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_test_util.h"
#include "refshape/io/temporary.h"
#include "refshape/run_folder/manifest.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

// exit 2, stderr is one line "refshape: error: <path>: ..." containing `must`.
void ExpectRefused(const CliResult& r, const fs::path& path, const std::string& must) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_EQ(r.err.rfind("refshape: error: " + path.string() + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(must), std::string::npos) << r.err;
}

const std::vector<std::string> kQuick = {"--set", "duration=0.2", "--set", "record.pose_rate=20"};

std::vector<std::string> RunArgs(const fs::path& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"run", kWood};
  a.insert(a.end(), kQuick.begin(), kQuick.end());
  a.insert(a.end(), extra.begin(), extra.end());
  a.push_back("--out");
  a.push_back(out.string());
  return a;
}

std::vector<std::string> Shape(const fs::path& input, const fs::path& output) {
  return {"shape", "--params", kParamsFile, "--input", input.string(), "--output", output.string()};
}

std::vector<std::string> Render(const fs::path& run, std::vector<std::string> outputs) {
  std::vector<std::string> a = {"render", run.string(), "--size", "64x48", "--fps", "10", "--msaa", "0"};
  a.insert(a.end(), outputs.begin(), outputs.end());
  return a;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- data loss through an output path

TEST(OutputOwnership, RunRefusesAFolderWithAManifestThatIsNotRefshapesOrHoldsMore) {
  ScratchDir d("own_run_manifest");
  // A user's folder that happens to hold a file named manifest.json.
  fs::create_directories(d / "user_manifest");
  d.Write("user_manifest/manifest.json", "{\"name\": \"my package\"}");
  d.Write("user_manifest/data.csv", "1,2,3\n");
  // An earlier run's folder into which the user put a file of their own.
  ASSERT_EQ(RunRefshape(RunArgs(d / "run")).exit_code, 0);
  d.Write("run/notes.txt", "keep me");
  const auto before = Snapshot(d.path());
  ExpectRefused(RunRefshape(RunArgs(d / "user_manifest")), d / "user_manifest",
                "exists and is not a refshape run folder (its manifest.json was not written by refshape)");
  ExpectRefused(RunRefshape(RunArgs(d / "run")), d / "run",
                "exists and is not only a refshape run folder: it holds 'notes.txt', which refshape did not write");
  EXPECT_EQ(Snapshot(d.path()), before);
}

TEST(OutputOwnership, RunOutDotNeverEmptiesTheWorkingFolder) {
  ScratchDir d("own_run_dot");
  fs::create_directories(d / "work");
  d.Write("work/thesis.tex", "precious");
  const auto before = Snapshot(d.path());
  const CliResult r = RunRefshapeIn(d / "work", RunArgs("."));
  ExpectRefused(r, ".", "exists and is not a refshape run folder (no manifest.json)");
  EXPECT_EQ(Snapshot(d.path()), before);  // nothing inside, nothing beside
}

TEST(OutputOwnership, ATrailingSlashOnAnEarlierRunReplacesItInPlace) {
  ScratchDir d("own_run_slash");
  ASSERT_EQ(RunRefshape(RunArgs(d / "run")).exit_code, 0);
  const CliResult again = RunRefshape(RunArgs(fs::path((d / "run").string() + "/"), {"--set", "seed=9"}));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(d.Files(), std::vector<std::string>{"run"});  // no temporary left beside it
  EXPECT_EQ(run_folder::VerifyRunFolder(d / "run"), "");
  EXPECT_NE(d.Read("run/metrics.json").find("\"seed\": 9"), std::string::npos);
  // The same through ".": the folder is replaced, its parent keeps nothing else.
  const CliResult dot = RunRefshapeIn(d / "run", RunArgs(".", {"--set", "seed=10"}));
  ASSERT_EQ(dot.exit_code, 0) << dot.err;
  EXPECT_EQ(d.Files(), std::vector<std::string>{"run"});
  EXPECT_NE(d.Read("run/metrics.json").find("\"seed\": 10"), std::string::npos);
}

TEST(OutputOwnership, ReproduceRefusesAFolderThatIsNotItsOwn) {
  ScratchDir d("own_reproduce");
  fs::create_directories(d / "paper");
  d.Write("paper/report.md", "# my own report\n");
  d.Write("paper/fig4.csv", "my,data\n");
  const auto before = Snapshot(d.path());
  ExpectRefused(RunRefshape({"reproduce", "--out", (d / "paper").string(), "--no-video"}), d / "paper",
                "exists and is not a reproduce folder (no reproduce.json)");
  // A reproduce.json that refshape did not write proves nothing either.
  d.Write("paper/reproduce.json", "{\"tool\": \"other\"}");
  const auto with_json = Snapshot(d.path());
  ExpectRefused(RunRefshape({"reproduce", "--out", (d / "paper").string(), "--no-video"}), d / "paper",
                "its reproduce.json was not written by refshape");
  EXPECT_EQ(Snapshot(d.path()), with_json);
  fs::remove(d / "paper" / "reproduce.json");
  EXPECT_EQ(Snapshot(d.path()), before);
}

TEST(OutputOwnership, SweepRefusesAFolderWhoseRecordIsNotRefshapes) {
  ScratchDir d("own_sweep");
  d.Write("s.yaml", "base: " + kWood + "\nset: {duration: 0.2}\naxes:\n  - {key: seed, values: [1, 2]}\n");
  fs::create_directories(d / "sw");
  d.Write("sw/sweep.resolved.yaml", "my notes on the sweep\n");
  d.Write("sw/summary.csv", "my,summary\n");
  const auto before = Snapshot(d.path());
  ExpectRefused(RunRefshape({"sweep", (d / "s.yaml").string(), "--out", (d / "sw").string()}), d / "sw",
                "its sweep.resolved.yaml was not written by refshape");
  EXPECT_EQ(Snapshot(d.path()), before);
}

TEST(OutputOwnership, RenderAndShapeReplaceOnlyTheirOwnFiles) {
  ScratchDir d("own_files");
  ASSERT_EQ(RunRefshape(RunArgs(d / "run")).exit_code, 0);
  d.Write("user.mp4", "my holiday video");
  d.Write("user.csv", "t,f\n1,2\n");
  fs::create_directories(d / "photos");
  d.Write("photos/cat.png", "meow");
  const auto before = Snapshot(d.path());
  ExpectRefused(RunRefshape(Render(d / "run", {"--out", (d / "user.mp4").string()})), d / "user.mp4",
                "exists and is not a video refshape render wrote");
  ExpectRefused(RunRefshape(Render(d / "run", {"--frames", (d / "photos").string()})), d / "photos",
                "exists and is not a refshape frame folder: it holds 'cat.png', which refshape did not write");
  ExpectRefused(RunRefshape(Shape(kForceLog, d / "user.csv")), d / "user.csv",
                "exists and is not an output of refshape shape");
  EXPECT_EQ(Snapshot(d.path()), before);
  // Their own earlier outputs are replaced.
  for (int i = 0; i < 2; ++i) {
    const CliResult v = RunRefshape(Render(d / "run", {"--out", (d / "v.mp4").string(), "--frames", (d / "f").string()}));
    ASSERT_EQ(v.exit_code, 0) << v.err;
    const CliResult s = RunRefshape(Shape(kForceLog, d / "shaped.csv"));
    ASSERT_EQ(s.exit_code, 0) << s.err;
  }
  EXPECT_EQ(Temporaries(d.path()), std::vector<std::string>{});
  const std::vector<std::string> frames = {"frame_000000.png", "frame_000001.png"};  // 0.2 s at 10 fps
  std::vector<std::string> made;
  for (const auto& e : fs::directory_iterator(d / "f")) made.push_back(e.path().filename().string());
  std::sort(made.begin(), made.end());
  EXPECT_EQ(made, frames);
  // A file of the user's among the frames (even one named like a frame) makes the folder theirs.
  d.Write("f/frame_000099.png", "meow");
  const auto with_user_frame = Snapshot(d.path());
  ExpectRefused(RunRefshape(Render(d / "run", {"--frames", (d / "f").string()})), d / "f",
                "'frame_000099.png' is not a frame refshape render wrote");
  EXPECT_EQ(Snapshot(d.path()), with_user_frame);
}

// ---- an output that replaces its own input

TEST(OutputIdentity, AnOutputThatIsAnInputIsRefusedWhateverItsSpelling) {
  ScratchDir d("identity");
  d.Write("log.csv", Slurp(kForceLog));
  fs::create_hard_link(d / "log.csv", d / "hard.csv");
  ASSERT_EQ(RunRefshape(RunArgs(d / "run")).exit_code, 0);
  const auto before = Snapshot(d.path());
  ExpectRefused(RunRefshape(Shape(d / "log.csv", d / "log.csv")), d / "log.csv", "is the input");
  ExpectRefused(RunRefshape(Shape(d / "log.csv", d / "hard.csv")), d / "hard.csv", "is the input");
  ExpectRefused(RunRefshapeIn(d.path(), Shape("log.csv", "./log.csv")), "./log.csv", "is the input");
  ExpectRefused(RunRefshape(Render(d / "run", {"--out", (d / "run" / "poses.bin").string()})),
                d / "run" / "poses.bin", "is inside the input folder");
  ExpectRefused(RunRefshape(Render(d / "run", {"--frames", (d / "run").string()})), d / "run", "is the input");
  ExpectRefused(RunRefshape({"run", (d / "run" / "scenario.resolved.yaml").string(), "--out", (d / "run").string()}),
                d / "run", "holds the input");
  EXPECT_EQ(Snapshot(d.path()), before);
  EXPECT_EQ(run_folder::VerifyRunFolder(d / "run"), "");
}

// ---- special files

TEST(OutputSpecialFiles, FifosDevicesAndLinksAreRefusedNeverReplaced) {
  ScratchDir d("special");
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  fs::create_symlink("/dev/null", d / "null_link");
  // A character device of our own (the same device as /dev/null) when root may make one; the real
  // /dev/null otherwise (which a non-root process could not replace anyway).
  fs::path device = "/dev/null";
  if (::geteuid() == 0 && ::mknod((d / "null_dev").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0)
    device = d / "null_dev";
  ASSERT_EQ(RunRefshape(RunArgs(d / "run")).exit_code, 0);
  fs::create_directory_symlink(d / "run", d / "run_link");
  const auto before = Snapshot(d.path());
  ExpectRefused(RunRefshape(Shape(kForceLog, d / "fifo")), d / "fifo", "is a FIFO (named pipe), not a regular file");
  ExpectRefused(RunRefshape(Shape(kForceLog, device)), device, "is a character device, not a regular file");
  ExpectRefused(RunRefshape(Shape(kForceLog, "/dev/null")), "/dev/null", "is a character device");
  ExpectRefused(RunRefshape(Shape(kForceLog, d / "null_link")), d / "null_link",
                "is a symbolic link (to '/dev/null', a character device)");
  ExpectRefused(RunRefshape(Render(d / "run", {"--out", (d / "fifo").string()})), d / "fifo", "is a FIFO");
  ExpectRefused(RunRefshape(Render(d / "run", {"--out", (d / "null_link").string()})), d / "null_link",
                "is a symbolic link");
  ExpectRefused(RunRefshape(RunArgs(d / "run_link")), d / "run_link", "is a symbolic link (to '" + (d / "run").string() + "', a folder)");
  ExpectRefused(RunRefshape(RunArgs(d / "fifo")), d / "fifo", "is a FIFO");
  EXPECT_EQ(Snapshot(d.path()), before);
  EXPECT_TRUE(fs::is_fifo(d / "fifo"));
  EXPECT_TRUE(fs::is_character_file(device));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

// ---- exit codes and messages, outputs checked before the work

TEST(OutputMessages, AnExistingFolderAsAFileIsExitTwoWithItsReason) {
  ScratchDir d("msg_folder");
  fs::create_directories(d / "dir");
  ASSERT_EQ(RunRefshape(RunArgs(d / "run")).exit_code, 0);
  const CliResult shape = RunRefshape(Shape(kForceLog, d / "dir"));
  ExpectRefused(shape, d / "dir", "is a folder, not a file");
  EXPECT_EQ(shape.err.find("Success"), std::string::npos) << shape.err;
  // render: refused before anything is rendered (no frame folder is made for the --frames given).
  const CliResult render = RunRefshape(Render(d / "run", {"--out", (d / "dir").string(), "--frames", (d / "frames").string()}));
  ExpectRefused(render, d / "dir", "is a folder, not a file");
  EXPECT_FALSE(fs::exists(d / "frames"));
  EXPECT_EQ(Temporaries(d.path()), std::vector<std::string>{});
}

TEST(OutputMessages, ADanglingLinkIsOneLineNotAFilesystemException) {
  ScratchDir d("msg_dangling");
  fs::create_symlink(d / "gone", d / "out");
  const CliResult r = RunRefshape(RunArgs(d / "out"));
  ExpectRefused(r, d / "out", "is a symbolic link (to '" + (d / "gone").string() + "', which does not exist)");
  EXPECT_EQ(r.err.find("filesystem error"), std::string::npos);
  EXPECT_TRUE(fs::is_symlink(d / "out"));
  EXPECT_FALSE(fs::exists(d / "gone"));
}

TEST(OutputMessages, LongNamesWorkUpToNameMaxAndAreRefusedBeyond) {
  ScratchDir d("msg_long");
  const std::string name250(250, 'r');
  const CliResult run = RunRefshape(RunArgs(d / name250));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run_folder::VerifyRunFolder(d / name250), "");
  const CliResult again = RunRefshape(RunArgs(d / name250));  // replaced: its temporary fits too
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const std::string csv250 = std::string(246, 's') + ".csv";
  const CliResult shape = RunRefshape(Shape(kForceLog, d / csv250));
  ASSERT_EQ(shape.exit_code, 0) << shape.err;
  EXPECT_GT(fs::file_size(d / csv250), 1000u);
  const CliResult video = RunRefshape(Render(d / name250, {"--out", (d / (std::string(246, 'v') + ".mp4")).string()}));
  ASSERT_EQ(video.exit_code, 0) << video.err;
  EXPECT_EQ(d.Files(), (std::vector<std::string>{name250, csv250, std::string(246, 'v') + ".mp4"}));
  const std::string name256(256, 'x');
  ExpectRefused(RunRefshape(Shape(kForceLog, d / name256)), d / name256,
                "has a name of 256 bytes; file systems allow at most 255 (NAME_MAX)");
  EXPECT_EQ(d.Files().size(), 3u);
}

// ---- stale temporaries of dead processes

// A `sleep` child of this test: a live process that is not refshape's current one.
class LiveProcess {
 public:
  LiveProcess() {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl("/bin/sleep", "sleep", "600", static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~LiveProcess() { Kill(); }
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
};

TEST(StaleTemporaries, APartialOfADeadRunIsRemovedOneOfALiveProcessIsNot) {
  ScratchDir d("stale");
  LiveProcess was;
  ASSERT_TRUE(WaitUntil([&] { return io::ProcessOnThisHost(was.pid()).has_value(); }, 120.0));
  const io::ProcessIdentity dead = *io::ProcessOnThisHost(was.pid());
  was.Kill();
  // As a run killed (SIGKILL) while writing leaves it: a partial folder with some files.
  const fs::path partial = d / io::TemporaryName("run", "partial", dead);
  fs::create_directories(partial);
  d.Write(partial.filename().string() + "/timeseries.csv", "t\n0\n");
  const fs::path old_form = d / (".run.partial-" + std::to_string(dead.pid));  // proves no owner
  fs::create_directories(old_form);
  const CliResult r = RunRefshape(RunArgs(d / "run"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(partial));
  EXPECT_TRUE(fs::exists(old_form));
  EXPECT_EQ(run_folder::VerifyRunFolder(d / "run"), "");

  // A live process's partial of the same target: the target is in use; nothing is removed.
  LiveProcess live;
  ASSERT_TRUE(WaitUntil([&] { return io::ProcessOnThisHost(live.pid()).has_value(); }, 120.0));
  const fs::path busy = d / io::TemporaryName("run", "partial", *io::ProcessOnThisHost(live.pid()));
  fs::create_directories(busy);
  const auto before = Snapshot(d.path());
  ExpectRefused(RunRefshape(RunArgs(d / "run")), d / "run",
                "is being written by another refshape process (pid " + std::to_string(live.pid()) + ")");
  EXPECT_EQ(Snapshot(d.path()), before);
  // Another host's partial proves nothing about its owner: kept, and it does not block.
  live.Kill();
  io::ProcessIdentity elsewhere = dead;
  elsewhere.host = io::ThisProcess().host == "00000000" ? "11111111" : "00000000";
  const fs::path remote = d / io::TemporaryName("run", "partial", elsewhere);
  fs::create_directories(remote);
  ASSERT_EQ(RunRefshape(RunArgs(d / "run")).exit_code, 0);
  EXPECT_FALSE(fs::exists(busy));  // its owner is dead now
  EXPECT_TRUE(fs::exists(remote));
}

}  // namespace
}  // namespace refshape::testing
