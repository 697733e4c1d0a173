#include "refshape/io/temporary.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <vector>
#include <sstream>

namespace refshape::io {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kTemporaryNameMax = 255;  // NAME_MAX of Linux file systems [bytes]
constexpr std::size_t kMaxStem = 180;  // leaves 75 bytes for ".", ".partial-" and the token

std::uint32_t Fnv1a(std::string_view s) {
  std::uint32_t h = 2166136261u;
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 16777619u;
  }
  return h;
}

std::string Hex8(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(v));
  return buf;
}

bool IsHex8(std::string_view s) {
  return s.size() == 8 && s.find_first_not_of("0123456789abcdef") == std::string_view::npos;
}

bool IsDigits(std::string_view s) {
  return !s.empty() && s.size() <= 20 && s.find_first_not_of("0123456789") == std::string_view::npos;
}

// Field 22 of /proc/PID/stat (the start time, clock ticks after boot); nullopt if unreadable.
// The command name (field 2) may hold spaces and parentheses: fields are counted after the last ')'.
std::optional<unsigned long long> StartTime(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  const std::size_t close = s.rfind(')');
  if (!in || close == std::string::npos) return std::nullopt;
  std::istringstream rest(s.substr(close + 1));
  std::string field;
  for (int i = 3; i <= 22; ++i)
    if (!(rest >> field)) return std::nullopt;
  if (!IsDigits(field)) return std::nullopt;
  return std::stoull(field);
}

std::string BootId() {
  std::ifstream in("/proc/sys/kernel/random/boot_id");
  std::string id, hex;
  std::getline(in, id);
  for (const char c : id)
    if (std::isxdigit(static_cast<unsigned char>(c))) hex += static_cast<char>(std::tolower(c));
  return hex.size() >= 8 ? hex.substr(0, 8) : std::string("00000000");
}

std::string HostHash() {
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  return HostToken(host, PidNamespace());
}

std::string Stem(std::string_view name) {
  if (name.size() <= kMaxStem) return std::string(name);
  return std::string(name.substr(0, kMaxStem - 9)) + "~" + Hex8(Fnv1a(name));
}

// ---- the registry: fixed slots, so that a signal handler can read it without locks

constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;  // PATH_MAX
struct Slot {
  std::atomic<int> used{0};
  char path[kPathBytes];
};
Slot g_slots[kSlots];
std::atomic<pid_t> g_children[16];
std::mutex g_slots_mutex;  // between threads registering; never taken by the handler
int g_next_slot = 0;       // round robin: a slot just freed is not reused at once

int Register(const fs::path& path) {
  std::error_code ec;
  const fs::path abs = fs::absolute(path, ec);
  const std::string& s = ec ? path.native() : abs.native();
  if (s.size() + 1 > kPathBytes) return -1;
  std::lock_guard<std::mutex> lock(g_slots_mutex);
  for (int k = 0; k < kSlots; ++k) {
    const int i = (g_next_slot + k) % kSlots;
    if (g_slots[i].used.load(std::memory_order_acquire) != 0) continue;
    std::memcpy(g_slots[i].path, s.c_str(), s.size() + 1);
    g_slots[i].used.store(1, std::memory_order_release);
    g_next_slot = (i + 1) % kSlots;
    return i;
  }
  return -1;  // full: the destructor still removes it, only the emergency exit would miss it
}

void Unregister(int slot) {
  if (slot >= 0) g_slots[slot].used.store(0, std::memory_order_release);
}

void RemovePath(const fs::path& p) noexcept {
  std::error_code ec;
  fs::remove_all(p, ec);
}

// ---- async-signal-safe removal (open/getdents64/unlinkat/rmdir only)

struct LinuxDirent64 {
  ino64_t d_ino;
  off64_t d_off;
  unsigned short d_reclen;
  unsigned char d_type;
  char d_name[1];
};

void RemoveTreeSignalSafe(const char* path, int depth) {
  if (::unlink(path) == 0 || (errno != EISDIR && errno != EPERM)) return;
  if (depth > 0) {
    const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd >= 0) {
      alignas(8) char buf[4096];
      char child[kPathBytes];
      const std::size_t len = std::strlen(path);
      for (;;) {
        const long n = ::syscall(SYS_getdents64, fd, buf, sizeof buf);
        if (n <= 0) break;
        for (long at = 0; at < n;) {
          const auto* d = reinterpret_cast<const LinuxDirent64*>(buf + at);
          at += d->d_reclen;
          const char* name = d->d_name;
          if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) continue;
          const std::size_t nlen = std::strlen(name);
          if (len + 1 + nlen + 1 > sizeof child) continue;
          std::memcpy(child, path, len);
          child[len] = '/';
          std::memcpy(child + len + 1, name, nlen + 1);
          RemoveTreeSignalSafe(child, depth - 1);
        }
      }
      ::close(fd);
    }
  }
  ::rmdir(path);
}

}  // namespace

std::string PidNamespace() {
  char link[64] = {0};
  const ssize_t n = ::readlink("/proc/self/ns/pid", link, sizeof link - 1);
  if (n <= 0) return {};
  const std::string_view s(link, static_cast<std::size_t>(n));  // "pid:[4026531836]"
  const std::size_t open = s.find('['), close = s.find(']');
  if (open == std::string_view::npos || close == std::string_view::npos || close <= open + 1) return {};
  return std::string(s.substr(open + 1, close - open - 1));
}

std::string HostToken(std::string_view host_name, std::string_view pid_namespace) {
  if (pid_namespace.empty() || pid_namespace == kInitialPidNamespace) return Hex8(Fnv1a(host_name));
  std::string key(host_name);
  key += "/pid:";
  key += pid_namespace;
  return Hex8(Fnv1a(key));
}

const ProcessIdentity& ThisProcess() {
  static ProcessIdentity self;  // computed again in a forked child (another pid)
  if (self.pid != static_cast<long>(::getpid())) {
    ProcessIdentity p;
    p.host = HostHash();
    p.boot = BootId();
    p.pid = static_cast<long>(::getpid());
    p.start = StartTime(p.pid).value_or(0);
    self = p;
  }
  return self;
}

std::optional<ProcessIdentity> ProcessOnThisHost(pid_t pid) {
  const std::optional<unsigned long long> start = StartTime(pid);
  if (!start) return std::nullopt;
  ProcessIdentity p = ThisProcess();
  p.pid = pid;
  p.start = *start;
  return p;
}

std::string TemporaryName(std::string_view name, std::string_view kind, const ProcessIdentity& owner) {
  // Built in steps: GCC 12 warns falsely (-Wrestrict) on one long "+" chain.
  std::string s = ".";
  s += Stem(name);
  s += '.';
  s += kind;
  for (const std::string& part : {owner.host, owner.boot, std::to_string(owner.pid), std::to_string(owner.start)}) {
    s += '-';
    s += part;
  }
  if (s.size() > kTemporaryNameMax) s.resize(kTemporaryNameMax);  // unreachable with the stem limit; never longer
  return s;
}

std::optional<ParsedTemporary> ParseTemporaryName(std::string_view e) {
  if (e.size() < 2 || e.front() != '.') return std::nullopt;
  // From the end: -<start>, -<pid>, -<boot>, -<host>, then .<kind>.
  std::string_view fields[4];
  for (int f = 3; f >= 0; --f) {
    const std::size_t dash = e.rfind('-');
    if (dash == std::string_view::npos) return std::nullopt;
    fields[f] = e.substr(dash + 1);
    e = e.substr(0, dash);
  }
  const std::size_t dot = e.rfind('.');
  if (dot == std::string_view::npos || dot == 0) return std::nullopt;
  ParsedTemporary t;
  t.kind = std::string(e.substr(dot + 1));
  t.stem = std::string(e.substr(1, dot - 1));
  if (t.kind != "tmp" && t.kind != "partial" && t.kind != "old" && t.kind != "log" && t.kind != "claim")
    return std::nullopt;
  if (!IsHex8(fields[0]) || !IsHex8(fields[1]) || !IsDigits(fields[2]) || !IsDigits(fields[3]))
    return std::nullopt;
  t.owner.host = std::string(fields[0]);
  t.owner.boot = std::string(fields[1]);
  t.owner.pid = std::stol(std::string(fields[2]));
  t.owner.start = std::stoull(std::string(fields[3]));
  return t;
}

OwnerState StateOf(const ProcessIdentity& owner) {
  const ProcessIdentity& self = ThisProcess();
  if (owner.host != self.host) return OwnerState::kUnknown;
  if (owner.boot != self.boot)  // this host booted since (both known), or cannot tell
    return owner.boot != "00000000" && self.boot != "00000000" ? OwnerState::kDead : OwnerState::kUnknown;
  if (owner.pid == self.pid && owner.start == self.start) return OwnerState::kThisProcess;
  if (owner.pid <= 0) return OwnerState::kDead;
  if (::kill(static_cast<pid_t>(owner.pid), 0) != 0 && errno == ESRCH) return OwnerState::kDead;
  const std::optional<unsigned long long> start = StartTime(owner.pid);
  if (!start) {
    if (::kill(static_cast<pid_t>(owner.pid), 0) != 0 && errno == ESRCH) return OwnerState::kDead;
    return OwnerState::kUnknown;  // no /proc: cannot prove anything
  }
  return *start == owner.start ? OwnerState::kAlive : OwnerState::kDead;  // else: the pid was reused
}

namespace {
long ScanTemporaries(const fs::path& folder, std::string_view name, bool remove_dead) {
  const std::string stem = Stem(name);
  const std::string prefix = "." + stem + ".";
  const fs::path dir = folder.empty() ? fs::path(".") : folder;
  // readdir and a prefix test on each name, no path objects: a sweep's runs/ folder may hold
  // 100 000 entries, and every run looks at it.
  DIR* d = ::opendir(dir.c_str());
  if (!d) return 0;
  long live = 0;
  std::vector<std::string> dead;
  while (const dirent* e = ::readdir(d)) {
    if (std::strncmp(e->d_name, prefix.c_str(), prefix.size()) != 0) continue;
    const std::optional<ParsedTemporary> t = ParseTemporaryName(e->d_name);
    if (!t || t->stem != stem) continue;
    const OwnerState state = StateOf(t->owner);
    if (state == OwnerState::kDead)
      dead.emplace_back(e->d_name);
    else if (state == OwnerState::kAlive)
      live = t->owner.pid;
  }
  ::closedir(d);
  if (remove_dead)
    for (const std::string& entry : dead) RemovePath(dir / entry);
  return live;
}}  // namespace

long RemoveStaleTemporaries(const fs::path& folder, std::string_view name) {
  return ScanTemporaries(folder, name, /*remove_dead=*/true);
}

void RemoveStaleTemporaries(const fs::path& folder) {
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::optional<ParsedTemporary> t = ParseTemporaryName(it->path().filename().string());
    if (t && StateOf(t->owner) == OwnerState::kDead) RemovePath(it->path());
  }
}

long LiveTemporaryOwner(const fs::path& folder, std::string_view name) {
  return ScanTemporaries(folder, name, /*remove_dead=*/false);
}

ScopedTemporary::ScopedTemporary(fs::path path) : path_(std::move(path)), slot_(Register(path_)) {}

ScopedTemporary::~ScopedTemporary() { Remove(); }

ScopedTemporary::ScopedTemporary(ScopedTemporary&& o) noexcept
    : path_(std::move(o.path_)), slot_(o.slot_) {
  o.path_.clear();
  o.slot_ = -1;
}

ScopedTemporary& ScopedTemporary::operator=(ScopedTemporary&& o) noexcept {
  if (this != &o) {
    Remove();
    path_ = std::move(o.path_);
    slot_ = o.slot_;
    o.path_.clear();
    o.slot_ = -1;
  }
  return *this;
}

void ScopedTemporary::Keep() noexcept {
  Unregister(slot_);
  slot_ = -1;
  path_.clear();
}

void ScopedTemporary::Remove() noexcept {
  if (!path_.empty()) RemovePath(path_);
  Keep();
}

void NoteChildProcess(pid_t pid) noexcept {
  for (auto& c : g_children) {
    pid_t none = 0;
    if (c.compare_exchange_strong(none, pid)) return;
  }
}

void ForgetChildProcess(pid_t pid) noexcept {
  for (auto& c : g_children) {
    pid_t p = pid;
    if (c.compare_exchange_strong(p, 0)) return;
  }
}

void RemoveRegisteredTemporaries() noexcept {
  for (Slot& s : g_slots) {
    if (s.used.load(std::memory_order_acquire) == 0) continue;
    RemovePath(s.path);
    s.used.store(0, std::memory_order_release);
  }
}

namespace detail {
void ForgetTemporariesAfterFork() noexcept {
  for (Slot& s : g_slots) s.used.store(0, std::memory_order_release);
  for (auto& c : g_children) c.store(0);
}

void EmergencyCleanup() noexcept {
  for (auto& c : g_children) {
    const pid_t pid = c.load();
    if (pid > 0) {
      ::kill(-pid, SIGKILL);  // its process group (a child started in one of its own)
      ::kill(pid, SIGKILL);
    }
  }
  for (Slot& s : g_slots)
    if (s.used.load(std::memory_order_acquire) != 0) RemoveTreeSignalSafe(s.path, 3);
}
}  // namespace detail

}  // namespace refshape::io
