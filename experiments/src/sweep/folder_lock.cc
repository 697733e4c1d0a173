#include "refshape/experiments/sweep/folder_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>

#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"

namespace refshape::experiments {
namespace fs = std::filesystem;

namespace {

constexpr const char* kHoldersDir = ".sweep.holders";

std::string SafeHostPart(const std::string& host) {
  std::string s;
  for (const char c : host)
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_') ? c : '_';
  return s.empty() ? std::string("unknown") : s;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// /proc/PID/stat field 22 (start time in clock ticks after boot), or 0 if unreadable.
unsigned long long HolderStartTicks(long pid) {
  const std::optional<io::ProcessIdentity> p = io::ProcessOnThisHost(static_cast<pid_t>(pid));
  return p ? p->start : 0;
}

}  // namespace

FolderLock::FolderLock(const fs::path& dir) : dir_(dir), path_(dir / ".sweep.lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT, 0644);  // no O_CLOEXEC: inherited, see the header
  if (fd_ < 0)
    throw io::InputError({dir.string(), 0}, std::string("cannot be written (") + std::strerror(errno) +
                                                "); allowed: a folder in a writable location");
}

FolderLock::~FolderLock() {
  record_.reset();  // the record goes before the lock: nobody sees a record without a holder
  if (fd_ >= 0) ::close(fd_);
}

bool FolderLock::TryLock() { return ::flock(fd_, LOCK_EX | LOCK_NB) == 0; }

FolderLock::Shared FolderLock::TryLockShared() {
  if (::flock(fd_, LOCK_SH | LOCK_NB) == 0) return Shared::kHeld;
  return errno == EWOULDBLOCK || errno == EINTR ? Shared::kBusy : Shared::kUnsupported;
}

std::string FolderLock::HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return {};
  return name;
}

std::string FolderLock::ProcessToken() {
  const io::ProcessIdentity& me = io::ThisProcess();
  const std::string ns = io::PidNamespace();
  return SafeHostPart(HostName()) + "-" + (ns.empty() ? std::string("0") : ns) + "-" +
         std::to_string(me.pid) + "-" + std::to_string(me.start);
}

FolderLock::HolderId FolderLock::Holder() const {
  std::istringstream in(io::ReadFileIfReadable(path_).value_or(std::string()));
  HolderId id;
  in >> id.pid;
  if (!in) return {};
  in >> id.host;  // absent in a lock written before hosts were recorded
  return id;
}

void FolderLock::WritePid() {
  const std::string text = std::to_string(::getpid()) + " " + HostName() + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    const ssize_t n = ::pwrite(fd_, text.data(), text.size(), 0);
    (void)n;  // only informative
  }
}

void FolderLock::Register(const std::string& role) {
  const io::ProcessIdentity& me = io::ThisProcess();
  const fs::path holders = dir_ / kHoldersDir;
  std::error_code ec;
  fs::create_directories(holders, ec);
  const fs::path file = holders / ProcessToken();
  std::ostringstream text;
  text << "role: " << role << "\nhost: " << HostName() << "\npid_namespace: " << io::PidNamespace()
       << "\npid: " << me.pid << "\nstart: " << me.start << "\nboot: " << me.boot
       << "\nsince: " << UtcNow() << "\n";
  record_.emplace(file);  // registered first: removed on an interrupt even mid-write
  io::WriteFileAtomically(file, text.str());
}

std::vector<FolderLock::Record> FolderLock::RecordsIn(const fs::path& dir) {
  std::vector<Record> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir / kHoldersDir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;  // a temporary of a record being written
    std::istringstream in(io::ReadFileIfReadable(it->path()).value_or(std::string()));
    Record r;
    r.file = it->path();
    for (std::string line; std::getline(in, line);) {
      const std::size_t colon = line.find(": ");
      if (colon == std::string::npos) continue;
      const std::string key = line.substr(0, colon), value = line.substr(colon + 2);
      if (key == "role") r.role = value;
      else if (key == "host") r.host = value;
      else if (key == "pid_namespace") r.pid_namespace = value;
      else if (key == "pid") r.pid = std::atol(value.c_str());
      else if (key == "start") r.start = std::strtoull(value.c_str(), nullptr, 10);
      else if (key == "boot") r.boot = value;
      else if (key == "since") r.since = value;
    }
    if (r.pid > 0 && !r.host.empty()) out.push_back(std::move(r));
  }
  std::sort(out.begin(), out.end(), [](const Record& a, const Record& b) {
    return a.since != b.since ? a.since < b.since : a.file < b.file;
  });
  return out;
}

FolderLock::Liveness FolderLock::StateOf(const Record& r) {
  const io::ProcessIdentity& me = io::ThisProcess();
  if (r.host != HostName() || r.pid_namespace != io::PidNamespace()) return Liveness::kUnknown;
  if (r.boot != me.boot) return Liveness::kDead;  // this host booted since
  if (r.pid == me.pid && r.start == me.start) return Liveness::kThisProcess;
  if (::kill(static_cast<pid_t>(r.pid), 0) != 0 && errno == ESRCH) return Liveness::kDead;
  const unsigned long long start = HolderStartTicks(r.pid);
  if (start == 0) return Liveness::kUnknown;
  return start == r.start ? Liveness::kAlive : Liveness::kDead;  // else: the pid was reused
}

std::string FolderLock::Describe(const Record& r) {
  return (r.role.empty() ? std::string("a sweep") : r.role) + " on " + r.host + " (pid " +
         std::to_string(r.pid) + (r.since.empty() ? "" : ", since " + r.since) + ")";
}

std::size_t FolderLock::RemoveDeadRecords() const {
  std::size_t n = 0;
  std::error_code ec;
  for (const Record& r : Records())
    if (StateOf(r) == Liveness::kDead && fs::remove(r.file, ec)) ++n;
  return n;
}

std::size_t FolderLock::RemoveRecordsOfHost(const std::string& host) const {
  std::size_t n = 0;
  std::error_code ec;
  for (const Record& r : Records())
    if (r.host == host && fs::remove(r.file, ec)) ++n;
  return n;
}

}  // namespace refshape::experiments
