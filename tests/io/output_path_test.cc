// The output-path rule (io/output_path.h), the temporary names and their owners (io/temporary.h),
// and the stop signals (io/stop_signal.h): each case (data loss, an output replacing its input,
// special files, signals, exit codes) at the level of the library every command uses. The same
// cases through the real binary: tests/cli/output_cli_test.cc and signal_cli_test.cc.
#include "refshape/io/output_path.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include "refshape/io/atomic_file.h"
#include "refshape/io/input_error.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/temporary.h"

namespace refshape::io {
namespace {
namespace fs = std::filesystem;

class Scratch {
 public:
  Scratch() {
    path_ = fs::temp_directory_path() /
            ("refshape_output_path_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void Write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The message of the InputError CheckOutput throws, or "accepted".
std::string Refusal(const fs::path& path, const OutputRequest& r) {
  try {
    CheckOutput(path, r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

OutputRequest FileRequest(std::vector<fs::path> inputs = {}) {
  OutputRequest r;
  r.type = OutputType::kFile;
  r.inputs = std::move(inputs);
  r.allowed = "a new file";
  return r;
}

// A folder is "ours" when it holds a file named OURS.
OutputRequest FolderRequest(std::vector<fs::path> inputs = {}) {
  OutputRequest r;
  r.type = OutputType::kFolder;
  r.proof = [](const fs::path& dir) {
    return fs::exists(dir / "OURS") ? std::string() : std::string("is not ours (no OURS)");
  };
  r.inputs = std::move(inputs);
  r.create_parents = true;
  r.allowed = "a new folder";
  return r;
}

// ---- temporary names

TEST(TemporaryName, StaysWithinNameMaxAndParsesBack) {
  for (const std::size_t length : {1u, 100u, 180u, 181u, 250u, 255u}) {
    const std::string name(length, 'a');
    const std::string tmp = TemporaryName(name, "partial");
    EXPECT_LE(tmp.size(), 255u) << length;
    const std::optional<ParsedTemporary> t = ParseTemporaryName(tmp);
    ASSERT_TRUE(t.has_value()) << tmp;
    EXPECT_EQ(t->kind, "partial");
    EXPECT_EQ(t->owner.pid, static_cast<long>(::getpid()));
    EXPECT_EQ(t->owner.start, ThisProcess().start);
    EXPECT_EQ(StateOf(t->owner), OwnerState::kThisProcess);
  }
  // Two long names that share their first 200 bytes still get different temporaries.
  const std::string a = std::string(200, 'x') + "a", b = std::string(200, 'x') + "b";
  EXPECT_NE(TemporaryName(a, "tmp"), TemporaryName(b, "tmp"));
  EXPECT_FALSE(ParseTemporaryName(".run.partial-12345").has_value());  // the older form
  EXPECT_FALSE(ParseTemporaryName("notes.txt").has_value());
  EXPECT_GT(ThisProcess().start, 0u);
}

// A child that waits until killed; its identity read while it lives.
struct Sleeper {
  pid_t pid = -1;
  Sleeper() {
    pid = ::fork();
    if (pid == 0) {
      ::pause();
      ::_exit(0);
    }
  }
  ~Sleeper() { Kill(); }
  void Kill() {
    if (pid <= 0) return;
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    pid = -1;
  }
};

TEST(TemporaryOwner, DeadLiveReusedAndForeignHosts) {
  Sleeper live;
  const std::optional<ProcessIdentity> alive = ProcessOnThisHost(live.pid);
  ASSERT_TRUE(alive.has_value());
  EXPECT_EQ(StateOf(*alive), OwnerState::kAlive);
  ProcessIdentity reused = *alive;  // the same pid, started at another time: not that process
  reused.start += 1;
  EXPECT_EQ(StateOf(reused), OwnerState::kDead);
  ProcessIdentity other_host = *alive;
  other_host.host = "00000000" == ThisProcess().host ? "11111111" : "00000000";
  EXPECT_EQ(StateOf(other_host), OwnerState::kUnknown);
  ProcessIdentity rebooted = *alive;
  rebooted.boot = ThisProcess().boot == "abcdef01" ? "abcdef02" : "abcdef01";
  EXPECT_EQ(StateOf(rebooted), ThisProcess().boot == "00000000" ? OwnerState::kUnknown : OwnerState::kDead);

  Sleeper gone;
  const std::optional<ProcessIdentity> was = ProcessOnThisHost(gone.pid);
  ASSERT_TRUE(was.has_value());
  gone.Kill();
  EXPECT_EQ(StateOf(*was), OwnerState::kDead);
}

TEST(TemporaryOwner, RemoveStaleTemporariesRemovesOnlyTheDead) {
  Scratch d;
  Sleeper live, gone;
  const ProcessIdentity alive = *ProcessOnThisHost(live.pid);
  const ProcessIdentity dead = *ProcessOnThisHost(gone.pid);
  gone.Kill();
  ProcessIdentity other_host = dead;
  other_host.host = ThisProcess().host == "00000000" ? "11111111" : "00000000";
  const fs::path dead_partial = d / TemporaryName("run", "partial", dead);
  fs::create_directories(dead_partial / "sub");
  Write(dead_partial / "sub" / "f", "x");
  const fs::path dead_file = d / TemporaryName("run", "tmp", dead);
  Write(dead_file, "x");
  const fs::path live_partial = d / TemporaryName("run", "partial", alive);
  fs::create_directories(live_partial);
  const fs::path foreign_host = d / TemporaryName("run", "partial", other_host);
  fs::create_directories(foreign_host);
  const fs::path other_result = d / TemporaryName("run2", "partial", dead);  // another result's
  fs::create_directories(other_result);

  EXPECT_EQ(LiveTemporaryOwner(d.path(), "run"), static_cast<long>(live.pid));
  EXPECT_TRUE(fs::exists(dead_partial));  // the question alone removes nothing
  EXPECT_EQ(RemoveStaleTemporaries(d.path(), "run"), static_cast<long>(live.pid));
  EXPECT_FALSE(fs::exists(dead_partial));
  EXPECT_FALSE(fs::exists(dead_file));
  EXPECT_TRUE(fs::exists(live_partial));
  EXPECT_TRUE(fs::exists(foreign_host));
  EXPECT_TRUE(fs::exists(other_result));
  RemoveStaleTemporaries(d.path());  // every result's
  EXPECT_FALSE(fs::exists(other_result));
  EXPECT_TRUE(fs::exists(live_partial));
}

TEST(ScopedTemporary, RemovesUnlessKept) {
  Scratch d;
  {
    ScopedTemporary t(d / "a");
    fs::create_directories(d / "a" / "b");
    Write(d / "a" / "b" / "c", "x");
  }
  EXPECT_FALSE(fs::exists(d / "a"));
  {
    ScopedTemporary t(d / "k");
    Write(d / "k", "x");
    t.Keep();
  }
  EXPECT_TRUE(fs::exists(d / "k"));
  ScopedTemporary r(d / "r");
  Write(d / "r", "x");
  RemoveRegisteredTemporaries();  // what main does after an interrupt
  EXPECT_FALSE(fs::exists(d / "r"));
}

// ---- CheckOutput: links, devices, fifos, inputs and foreign files

TEST(CheckOutput, SymlinksDevicesAndFifosAreRefused) {
  Scratch d;
  fs::create_symlink(d / "nothere", d / "dangling");
  fs::create_symlink("/dev/null", d / "to_null");
  fs::create_directories(d / "dir");
  fs::create_symlink(d / "dir", d / "to_dir");
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  const std::string dangling = Refusal(d / "dangling", FileRequest());
  EXPECT_NE(dangling.find("dangling: is a symbolic link (to '" + (d / "nothere").string() +
                          "', which does not exist)"),
            std::string::npos)
      << dangling;
  EXPECT_NE(Refusal(d / "to_null", FileRequest()).find("is a symbolic link (to '/dev/null', a character device)"),
            std::string::npos);
  EXPECT_NE(Refusal(d / "to_dir", FolderRequest()).find("is a symbolic link"), std::string::npos);
  EXPECT_NE(Refusal(d / "fifo", FileRequest()).find("fifo: is a FIFO (named pipe), not a regular file; refshape never replaces one"),
            std::string::npos);
  EXPECT_NE(Refusal("/dev/null", FileRequest()).find("/dev/null: is a character device"), std::string::npos);
  // Nothing was touched.
  EXPECT_TRUE(fs::is_symlink(d / "dangling"));
  EXPECT_TRUE(fs::is_symlink(d / "to_null"));
  EXPECT_TRUE(fs::is_fifo(d / "fifo"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST(CheckOutput, AFolderIsNotAFileAndAFileIsNotAFolder) {
  Scratch d;
  fs::create_directories(d / "dir");
  Write(d / "file", "x");
  const std::string folder = Refusal(d / "dir", FileRequest());
  EXPECT_EQ(folder, (d / "dir").string() + ": is a folder, not a file; allowed: a new file");
  EXPECT_EQ(folder.find("Success"), std::string::npos);
  EXPECT_NE(Refusal(d / "file", FolderRequest()).find("file: is a file, not a folder"), std::string::npos);
}

TEST(CheckOutput, OnlyWhatTheProofAcceptsIsReplacedAndAnEmptyFolderIsFine) {
  Scratch d;
  fs::create_directories(d / "mine");
  Write(d / "mine" / "OURS", "");
  fs::create_directories(d / "theirs");
  Write(d / "theirs" / "thesis.tex", "precious");
  fs::create_directories(d / "empty");
  EXPECT_TRUE(CheckOutput(d / "mine", FolderRequest()).exists);
  EXPECT_EQ(Refusal(d / "theirs", FolderRequest()),
            (d / "theirs").string() + ": exists and is not ours (no OURS); allowed: a new folder");
  EXPECT_TRUE(CheckOutput(d / "empty", FolderRequest()).exists);
  EXPECT_FALSE(CheckOutput(d / "new", FolderRequest()).exists);
  // A file with no proof is never replaced.
  Write(d / "f.csv", "user data");
  EXPECT_NE(Refusal(d / "f.csv", FileRequest()).find("exists and refshape cannot prove it wrote it"),
            std::string::npos);
}

TEST(CheckOutput, DotTrailingSlashesAndLinkedParentsResolveBesideTheTarget) {
  Scratch d;
  fs::create_directories(d / "run");
  Write(d / "run" / "OURS", "");
  // A trailing slash names the folder itself: its temporaries live beside it, not inside it.
  const OutputTarget slash = CheckOutput((d / "run").string() + "//", FolderRequest());
  EXPECT_EQ(slash.name, "run");
  EXPECT_EQ(slash.parent, fs::canonical(d.path()));
  EXPECT_EQ(slash.Temporary("partial").parent_path(), fs::canonical(d.path()));
  // "." and ".." are the folders they resolve to.
  const OutputTarget dot = CheckOutput((d / "run" / ".").string(), FolderRequest());
  EXPECT_EQ(dot.path(), fs::canonical(d / "run"));
  fs::create_directories(d / "run" / "x");
  const OutputTarget dotdot = CheckOutput((d / "run" / "x" / "..").string(), FolderRequest());
  EXPECT_EQ(dotdot.path(), fs::canonical(d / "run"));
  // A foreign folder named as "." is refused like any other.
  fs::create_directories(d / "user");
  Write(d / "user" / "keep.txt", "keep");
  EXPECT_NE(Refusal((d / "user" / ".").string(), FolderRequest()).find("exists and is not ours"),
            std::string::npos);
  // A linked parent folder is resolved: the target is where the link points.
  fs::create_directory_symlink(d / "run", d / "link_to_run");
  const OutputTarget via = CheckOutput(d / "link_to_run" / "sub", FolderRequest());
  EXPECT_EQ(via.parent, fs::canonical(d / "run"));
  EXPECT_NE(Refusal("/", FolderRequest()).find("is the root folder"), std::string::npos);
}

TEST(CheckOutput, AnOutputThatIsOrHoldsOrSitsInAnInputIsRefused) {
  Scratch d;
  Write(d / "log.csv", "t\n");
  fs::create_hard_link(d / "log.csv", d / "hard.csv");
  fs::create_directories(d / "run");
  Write(d / "run" / "OURS", "");
  Write(d / "run" / "poses.bin", "data");
  Write(d / "run" / "scenario.yaml", "x");
  OutputRequest r = FileRequest({d / "log.csv"});
  r.proof = [](const fs::path&) { return std::string(); };  // even one that may be replaced
  EXPECT_NE(Refusal(d / "log.csv", r).find("is the input '" + (d / "log.csv").string() + "' itself"),
            std::string::npos);
  EXPECT_NE(Refusal(d / "hard.csv", r).find("is the input"), std::string::npos);  // same inode
  // A file inside an input folder: refused if it exists, fine if new.
  OutputRequest in_run = FileRequest({d / "run"});
  in_run.proof = r.proof;
  EXPECT_NE(Refusal(d / "run" / "poses.bin", in_run).find("is inside the input folder '" + (d / "run").string() + "'"),
            std::string::npos);
  EXPECT_EQ(Refusal(d / "run" / "new.mp4", in_run), "accepted");
  // A folder that holds an input, and the input folder itself.
  EXPECT_NE(Refusal(d / "run", FolderRequest({d / "run" / "scenario.yaml"})).find("holds the input"),
            std::string::npos);
  EXPECT_NE(Refusal(d / "run", FolderRequest({d / "run"})).find("itself"), std::string::npos);
  EXPECT_EQ(Read(d / "log.csv"), "t\n");
}

TEST(CheckOutput, NamesAndFoldersInTheWay) {
  Scratch d;
  Write(d / "file", "x");
  EXPECT_EQ(Refusal(d / std::string(256, 'n'), FileRequest()).find(": has a name of 256 bytes; file systems allow at most 255"),
            (d / std::string(256, 'n')).string().size());
  EXPECT_EQ(Refusal(d / std::string(255, 'n'), FileRequest()), "accepted");
  EXPECT_NE(Refusal(d / "file" / "sub" / "run", FolderRequest()).find("cannot be created: " + (d / "file").string() + " is a file, not a folder"),
            std::string::npos);
  EXPECT_NE(Refusal(d / "file" / "out.csv", FileRequest()).find("cannot be written (Not a directory)"),
            std::string::npos);
  EXPECT_NE(Refusal(d / "nodir" / "out.csv", FileRequest()).find("does not exist"), std::string::npos);
  EXPECT_EQ(Refusal(d / "a" / "b" / "run", FolderRequest()), "accepted");  // created when writing
  EXPECT_FALSE(fs::exists(d / "a"));                                       // not by the check
}

TEST(CheckOutput, ATargetAnotherLiveProcessIsWritingIsRefused) {
  Scratch d;
  Sleeper live;
  fs::create_directories(d / TemporaryName("run", "partial", *ProcessOnThisHost(live.pid)));
  EXPECT_NE(Refusal(d / "run", FolderRequest()).find("is being written by another refshape process (pid " +
                                                      std::to_string(live.pid) + ")"),
            std::string::npos);
  live.Kill();
  EXPECT_EQ(Refusal(d / "run", FolderRequest()), "accepted");
}

TEST(FirstForeignEntry, ListedNamesAndDeadTemporariesOnly) {
  Scratch d;
  Write(d / "a", "");
  EXPECT_EQ(FirstForeignEntry(d.path(), {"a"}), "");
  Sleeper gone;
  const ProcessIdentity dead = *ProcessOnThisHost(gone.pid);
  gone.Kill();
  Write(d / TemporaryName("video.mp4", "tmp", dead), "");
  EXPECT_EQ(FirstForeignEntry(d.path(), {"a"}), "");
  Write(d / "notes.txt", "");
  EXPECT_EQ(FirstForeignEntry(d.path(), {"a"}), "holds 'notes.txt', which refshape did not write");
}

// ---- the writers

TEST(AtomicFolder, AssemblesBesideAndSwapsAnEarlierFolderOfOursOut) {
  Scratch d;
  {
    AtomicFolder f(CheckOutput(d / "out" / "run", FolderRequest()));
    EXPECT_EQ(f.path().parent_path(), fs::canonical(d.path()) / "out");
    Write(f.path() / "OURS", "");
    Write(f.path() / "data", "one");
    f.Commit();
  }
  EXPECT_EQ(Read(d / "out" / "run" / "data"), "one");
  {
    AtomicFolder f(CheckOutput(d / "out" / "run", FolderRequest()));
    Write(f.path() / "OURS", "");
    Write(f.path() / "data", "two");
    f.Commit();
  }
  EXPECT_EQ(Read(d / "out" / "run" / "data"), "two");
  {
    AtomicFolder f(CheckOutput(d / "out" / "run", FolderRequest()));
    Write(f.path() / "data", "three");
    // no Commit: an exception or an interrupt
  }
  EXPECT_EQ(Read(d / "out" / "run" / "data"), "two");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d / "out")) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"run"});
  // The target turned foreign while the work ran: refused at the swap, nothing replaced.
  AtomicFolder f(CheckOutput(d / "out" / "run", FolderRequest()));
  Write(f.path() / "OURS", "");
  fs::remove(d / "out" / "run" / "OURS");
  EXPECT_THROW(f.Commit(), InputError);
  EXPECT_EQ(Read(d / "out" / "run" / "data"), "two");
}

TEST(AtomicFile, RefusesWhatIsNotARegularFileAndStaysWithinNameMax) {
  Scratch d;
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  EXPECT_THROW(WriteFileAtomically(d / "fifo", "x"), InputError);
  EXPECT_TRUE(fs::is_fifo(d / "fifo"));
  fs::create_symlink("/dev/null", d / "null");
  EXPECT_THROW(WriteFileAtomically(d / "null", "x"), InputError);
  EXPECT_TRUE(fs::is_symlink(d / "null"));
  // The path turns into a link while the file is written: refused at the rename.
  {
    AtomicFile f(d / "late");
    f.stream() << "x";
    fs::create_symlink("/dev/null", d / "late");
    EXPECT_THROW(f.Commit(), InputError);
  }
  EXPECT_TRUE(fs::is_symlink(d / "late"));
  const std::string long_name(250, 'l');
  WriteFileAtomically(d / long_name, "content");
  EXPECT_EQ(Read(d / long_name), "content");
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(d.path())) entries += e.path().empty() ? 0 : 1;
  EXPECT_EQ(entries, 4u);  // fifo, null, late, the long one: no temporary left
}

// ---- stop signals

TEST(StopSignal, TheFirstSignalIsAStopRequestThatUnwinds) {
  StopSignalGuard guard;
  EXPECT_FALSE(StopRequested());
  EXPECT_NO_THROW(ThrowIfStopRequested());
  ::raise(SIGTERM);
  EXPECT_TRUE(StopRequested());
  EXPECT_EQ(LastStopSignal(), SIGTERM);
  try {
    ThrowIfStopRequested();
    FAIL() << "no Interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal, SIGTERM);
    EXPECT_EQ(e.ExitCode(), 143);
  }
  {
    StopSignalGuard inner(SecondSignal::kCount);  // nested: the count goes on
    EXPECT_TRUE(StopRequested());
    ::raise(SIGINT);  // counted only: no exit under kCount
    EXPECT_EQ(StopSignalCount(), 2);
  }
  EXPECT_TRUE(StopRequested());  // the outer guard still lives
}

// The request belongs to the outermost guard: once it ends, work that follows in the same process
// (the next test of a test program, once made the whole program fail) starts without it.
TEST(StopSignal, ARequestEndsWithTheOutermostGuard) {
  {
    StopSignalGuard guard;
    ::raise(SIGINT);
    EXPECT_TRUE(StopRequested());
    EXPECT_EQ(LastStopSignal(), SIGINT);
  }
  EXPECT_FALSE(StopRequested());
  EXPECT_EQ(StopSignalCount(), 0);
  EXPECT_EQ(LastStopSignal(), 0);
  EXPECT_NO_THROW(ThrowIfStopRequested());
}

TEST(StopSignal, ASecondSignalRemovesTheTemporariesAndExitsAtOnce) {
  Scratch d;
  const pid_t pid = ::fork();
  if (pid == 0) {
    StopSignalGuard guard;
    ScopedTemporary file(d / "f.tmp");
    Write(d / "f.tmp", "x");
    ScopedTemporary folder(d / "dir.partial");
    fs::create_directories(d / "dir.partial" / "sub");
    Write(d / "dir.partial" / "sub" / "x", "x");
    ::raise(SIGINT);
    ::raise(SIGINT);  // exits here
    ::_exit(1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(fs::exists(d / "f.tmp"));
  EXPECT_FALSE(fs::exists(d / "dir.partial"));
}

}  // namespace
}  // namespace refshape::io
