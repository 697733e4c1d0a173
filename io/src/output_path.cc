#include "refshape/io/output_path.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "refshape/io/atomic_file.h"
#include "refshape/io/input_error.h"

namespace refshape::io {
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kOutputNameMax = 255;  // NAME_MAX [bytes]

[[noreturn]] void Refuse(const OutputTarget& t, const std::string& problem) {
  std::string message = problem;
  if (!t.request.allowed.empty()) message += "; allowed: " + t.request.allowed;
  throw InputError({t.shown.string(), 0}, message);
}

std::string Errno(int err) { return std::strerror(err); }

[[noreturn]] void RefuseBusy(const OutputTarget& t, long pid) {
  Refuse(t, "is being written by another refshape process (pid " + std::to_string(pid) +
                "); wait for it to end, or choose another name");
}

// What a non-regular, non-folder file is, for "is a ..." (S_IFMT of an lstat or stat).
std::string SpecialKind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISREG(mode)) return "a regular file";
  return "a special file";
}

bool SameFile(const struct stat& a, const struct stat& b) {
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

// True when `inner` (canonical) is `outer` or lies inside it: some folder on inner's way up to "/"
// is the same inode as `outer`.
bool Within(const fs::path& inner, const struct stat& outer) {
  for (fs::path p = inner;; p = p.parent_path()) {
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0 && SameFile(st, outer)) return true;
    if (p == p.root_path() || !p.has_parent_path() || p.parent_path() == p) return false;
  }
}

// The folder part of the path, resolved: canonical when it exists; otherwise the nearest existing
// ancestor made canonical plus the missing rest (`missing` = true). Throws for a file in the way.
fs::path ResolveParent(const OutputTarget& t, const fs::path& parent_text, bool* missing) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(parent_text, ec);
  if (!ec) {
    struct stat st {};
    if (::stat(canonical.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
      if (t.request.create_parents || t.request.in_place)
        Refuse(t, "cannot be created: " + parent_text.string() + " is a file, not a folder");
      Refuse(t, "cannot be written (" + Errno(ENOTDIR) + ")");
    }
    *missing = false;
    return canonical;
  }
  // Walk up to the nearest part that exists (naming a file in the way).
  fs::path existing = parent_text;
  std::vector<fs::path> rest;  // the missing parts, innermost first
  for (;;) {
    struct stat st {};
    if (::stat(existing.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) {
        if (t.request.create_parents || t.request.in_place)
          Refuse(t, "cannot be created: " + existing.string() + " is a file, not a folder");
        Refuse(t, "cannot be written (" + Errno(ENOTDIR) + ")");
      }
      break;
    }
    if (errno != ENOENT && errno != ENOTDIR) Refuse(t, "cannot be written (" + Errno(errno) + ")");
    if (!existing.filename().empty()) rest.push_back(existing.filename());  // "a/" is "a"
    if (!existing.has_parent_path()) {
      existing = ".";
      break;
    }
    existing = existing.parent_path();
  }
  if (!t.request.create_parents && !t.request.in_place)
    Refuse(t, "cannot be written: folder '" + parent_text.string() + "' does not exist");
  *missing = true;
  const fs::path base = fs::canonical(existing, ec);
  if (ec) Refuse(t, "cannot be written (" + ec.message() + ")");
  if (::access(base.c_str(), W_OK | X_OK) != 0) Refuse(t, "cannot be created (" + Errno(errno) + ")");
  fs::path resolved = base;
  for (auto it = rest.rbegin(); it != rest.rend(); ++it) {
    if (*it == "..") Refuse(t, "cannot be created (" + parent_text.string() + " does not exist)");
    if (*it != ".") resolved /= *it;
  }
  return resolved;
}

void CheckAgainstInputs(const OutputTarget& t, const struct stat& target) {
  for (const fs::path& input : t.request.inputs) {
    if (input.empty()) continue;
    struct stat in {};
    if (::stat(input.c_str(), &in) != 0) continue;  // a missing input is its reader's error
    if (SameFile(in, target))
      Refuse(t, "is the input '" + input.string() + "' itself; refshape does not replace "
                "what it reads");
    std::error_code ec;
    const fs::path in_canonical = fs::canonical(input, ec);
    if (!ec && S_ISDIR(target.st_mode) && Within(in_canonical, target))
      Refuse(t, "holds the input '" + input.string() + "'; refshape does not replace what it reads");
    if (!ec && S_ISDIR(in.st_mode) && Within(t.path(), in))
      Refuse(t, "is inside the input folder '" + input.string() +
                    "'; refshape does not change what it reads");
  }
}

}  // namespace

fs::path OutputTarget::Temporary(std::string_view kind) const { return parent / TemporaryName(name, kind); }

OutputTarget CheckOutput(const fs::path& path, const OutputRequest& request, bool look_for_writers) {
  OutputTarget t;
  t.shown = path;
  t.request = request;
  if (path.empty()) throw InputError({}, "the output path is empty; allowed: " + request.allowed);

  // The final name, from the text without trailing slashes; "." and ".." (and "/") are resolved.
  std::string text = path.string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  const fs::path p(text);
  std::string name = p.filename().string();
  bool missing = false;
  if (name.empty() || name == "." || name == "..") {
    std::error_code ec;
    const fs::path whole = fs::canonical(p, ec);
    if (ec) Refuse(t, "cannot be resolved (" + ec.message() + ")");
    if (whole == whole.root_path()) Refuse(t, "is the root folder");
    t.parent = whole.parent_path();
    t.name = whole.filename().string();
  } else {
    t.name = name;
    t.parent = ResolveParent(t, p.has_parent_path() ? p.parent_path() : fs::path("."), &missing);
  }
  if (t.name.size() > kOutputNameMax)
    Refuse(t, "has a name of " + std::to_string(t.name.size()) +
                  " bytes; file systems allow at most 255 (NAME_MAX)");
  if (missing) return t;  // nothing there yet; its folders are made by PrepareToWrite

  const bool want_folder = request.type == OutputType::kFolder;
  if (::access(t.parent.c_str(), W_OK | X_OK) != 0 && !(request.in_place && want_folder)) {
    const int err = errno;
    Refuse(t, "cannot be written (" + Errno(err) + ")");
  }

  struct stat st {};
  if (::lstat(t.path().c_str(), &st) != 0) {
    if (errno != ENOENT) Refuse(t, "cannot be examined (" + Errno(errno) + ")");
    if (request.in_place && want_folder && ::access(t.parent.c_str(), W_OK | X_OK) != 0)
      Refuse(t, "cannot be created (" + Errno(errno) + ")");
    if (const long pid = look_for_writers ? LiveTemporaryOwner(t.parent, t.name) : 0) RefuseBusy(t, pid);
    return t;
  }
  if (S_ISLNK(st.st_mode)) {
    std::error_code ec;
    const std::string to = fs::read_symlink(t.path(), ec).string();
    struct stat target {};
    const std::string what =
        ::stat(t.path().c_str(), &target) != 0 ? "which does not exist" : SpecialKind(target.st_mode);
    Refuse(t, "is a symbolic link (to '" + to + "', " + what +
                  "); refshape neither writes through a link nor replaces one");
  }
  if (!S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode))
    Refuse(t, "is " + SpecialKind(st.st_mode) + ", not a " + (want_folder ? "folder" : "regular file") +
                  "; refshape never replaces one");
  if (want_folder && !S_ISDIR(st.st_mode)) Refuse(t, "is a file, not a folder");
  if (!want_folder && S_ISDIR(st.st_mode)) Refuse(t, "is a folder, not a file");
  CheckAgainstInputs(t, st);
  if (const long pid = look_for_writers ? LiveTemporaryOwner(t.parent, t.name) : 0) RefuseBusy(t, pid);
  std::error_code ec;
  const bool empty_folder = want_folder && fs::is_empty(t.path(), ec) && !ec;
  if (!empty_folder) {
    const std::string why =
        request.proof ? request.proof(t.path()) : std::string("refshape cannot prove it wrote it");
    if (!why.empty()) Refuse(t, "exists and " + why);
  }
  if (request.in_place && want_folder && ::access(t.path().c_str(), W_OK | X_OK) != 0)
    Refuse(t, "cannot be written (" + Errno(errno) + ")");
  t.exists = true;
  return t;
}

void CheckOutputExtension(const std::string& option, const fs::path& path,
                          const std::vector<std::string>& extensions, const std::string& format) {
  std::string text = path.string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  std::string ext = fs::path(text).extension().string();
  std::string lower = ext;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string& e : extensions)
    if (lower == e) return;
  std::string allowed;
  for (std::size_t i = 0; i < extensions.size(); ++i)
    allowed += (i == 0 ? "" : i + 1 == extensions.size() ? " or " : ", ") + extensions[i];
  throw InputError({}, option, path.string(),
                   "is not " + format + (ext.empty() ? " (it has no extension)" : " (its extension is '" + ext + "')"),
                   "a file name ending in " + allowed);
}

void PrepareToWrite(const OutputTarget& t) {
  if (t.request.create_parents || t.request.in_place) {
    std::error_code ec;
    fs::create_directories(t.parent, ec);
    if (ec) {
      if (IsOutOfSpace(ec.value()))
        throw WriteFailed(t.shown, ec.value());
      throw InputError({t.shown.string(), 0}, "cannot be created (" + ec.message() +
                                                  "); allowed: a folder in a writable location");
    }
  }
  if (const long pid = RemoveStaleTemporaries(t.parent, t.name)) RefuseBusy(t, pid);
}

std::string FirstForeignEntry(const fs::path& folder, const std::set<std::string>& names) {
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    if (names.count(entry) != 0) continue;
    const std::optional<ParsedTemporary> t = ParseTemporaryName(entry);
    const std::string shown = entry.size() > 80 ? entry.substr(0, 80) + "..." : entry;
    if (!t) return "holds '" + shown + "', which refshape did not write";
    switch (StateOf(t->owner)) {
      case OwnerState::kDead:
      case OwnerState::kThisProcess:
        continue;
      case OwnerState::kAlive:
        return "holds '" + shown + "' of refshape pid " + std::to_string(t->owner.pid) +
               ", which is still running (the folder is in use)";
      case OwnerState::kUnknown:
        return "holds '" + shown + "', a temporary of refshape on another host (it may be in use)";
    }
  }
  if (ec) return "cannot be listed (" + ec.message() + ")";
  return {};
}

AtomicFolder::AtomicFolder(OutputTarget target) : target_(std::move(target)) {
  PrepareToWrite(target_);
  tmp_ = ScopedTemporary(target_.Temporary("partial"));
  if (::mkdir(tmp_.path().c_str(), 0755) != 0) {
    const int err = errno;
    tmp_.Keep();  // not ours to remove: it was not made
    if (IsOutOfSpace(err))
      throw WriteFailed(target_.shown, err);
    throw InputError({target_.shown.string(), 0}, "cannot be written (" + Errno(err) +
                                                      "); allowed: a folder in a writable location");
  }
}

void AtomicFolder::Commit() {
  // The target may have changed while the work ran (another command, the user): the same rule.
  const OutputTarget now = CheckOutput(target_.shown, target_.request, /*look_for_writers=*/false);
  const fs::path final_path = now.path();
  auto failed = [&](int err) {
    return std::runtime_error(target_.shown.string() + ": cannot move the finished folder into place: " +
                              Errno(err));
  };
  if (!now.exists) {
    if (::rename(tmp_.path().c_str(), final_path.c_str()) != 0) throw failed(errno);
    tmp_.Keep();
    return;
  }
  // An earlier folder refshape wrote (or an empty one): exchanged atomically, then removed.
  if (::renameat2(AT_FDCWD, tmp_.path().c_str(), AT_FDCWD, final_path.c_str(), RENAME_EXCHANGE) == 0) {
    tmp_.Remove();  // the temporary name now holds the earlier folder
    return;
  }
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) throw failed(errno);
  // A file system without the exchange: the earlier folder is moved aside first.
  ScopedTemporary old(target_.Temporary("old"));
  if (::rename(final_path.c_str(), old.path().c_str()) != 0) {
    const int err = errno;
    old.Keep();
    throw failed(err);
  }
  if (::rename(tmp_.path().c_str(), final_path.c_str()) != 0) {
    const int err = errno;
    ::rename(old.path().c_str(), final_path.c_str());  // put the earlier folder back
    old.Keep();
    throw failed(err);
  }
  tmp_.Keep();
  old.Remove();
}

}  // namespace refshape::io
