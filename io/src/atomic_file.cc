#include "refshape/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "refshape/io/input_error.h"

namespace refshape::io {
namespace fs = std::filesystem;

namespace {

fs::path TemporaryBeside(const fs::path& path) {
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path();
  return folder / TemporaryName(path.filename().string(), "tmp");
}

}  // namespace

bool IsOutOfSpace(int err) { return err == ENOSPC || err == EDQUOT || err == EFBIG; }

std::runtime_error WriteFailed(const fs::path& shown, int err) {
  return std::runtime_error(shown.string() + ": write failed: " + (err ? std::strerror(err) : "I/O error") +
                            (IsOutOfSpace(err) ? " (disk full?)" : ""));
}

ErrnoFileBuf::~ErrnoFileBuf() {
  if (fd_ >= 0) ::close(fd_);
}

bool ErrnoFileBuf::Open(const fs::path& path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  error_ = 0;
  setp(buf_, buf_ + sizeof buf_);
  return fd_ >= 0;
}

int ErrnoFileBuf::Close() {
  Drain();
  if (fd_ >= 0) {
    if (::close(fd_) != 0 && error_ == 0) error_ = errno;
    fd_ = -1;
  }
  return error_;
}

ErrnoFileBuf::int_type ErrnoFileBuf::overflow(int_type c) {
  if (!Drain()) return traits_type::eof();
  if (!traits_type::eq_int_type(c, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

// Writes the buffered bytes; false (and error_ set) once a write has failed. After a failure the
// buffer is dropped, so a stream that keeps writing does not grow anything.
bool ErrnoFileBuf::Drain() {
  if (error_ == 0 && fd_ >= 0)
    error_ = WriteAll(fd_, pbase(), static_cast<std::size_t>(pptr() - pbase()));
  setp(buf_, buf_ + sizeof buf_);
  return error_ == 0;
}

int WriteAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : EIO;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

void RefuseNonRegularTarget(const fs::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;
  const char* what = S_ISLNK(st.st_mode)    ? "a symbolic link"
                     : S_ISDIR(st.st_mode)  ? "a folder"
                     : S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                                            : "a special file";
  throw InputError({path.string(), 0}, std::string("is ") + what +
                                           ", not a regular file; refshape never replaces one; "
                                           "allowed: a new file name");
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  if (path_.filename().empty() || path_.filename() == "." || path_.filename() == "..")
    throw InputError({path_.string(), 0}, "is not a file name; allowed: a path ending in a file name");
  RefuseNonRegularTarget(path_);
  tmp_ = ScopedTemporary(TemporaryBeside(path_));
  if (!buf_.Open(tmp_.path())) {
    const int err = errno;
    tmp_.Keep();  // nothing was created
    const std::string reason = std::strerror(err);
    if (IsOutOfSpace(err)) throw WriteFailed(path_, err);  // not the user's path: the disk is full
    throw InputError({path_.string(), 0}, "cannot be written (" + reason +
                                              "); allowed: a path in an existing, writable folder");
  }
}

AtomicFile::~AtomicFile() {
  buf_.Close();
  // tmp_ removes the temporary file unless Commit() kept it.
}

void AtomicFile::Commit() {
  if (!buf_.is_open()) throw std::runtime_error(path_.string() + ": already committed");
  out_.flush();
  const int err = buf_.Close();
  if (err != 0 || !out_) {
    tmp_.Remove();
    throw WriteFailed(path_, err);
  }
  RefuseNonRegularTarget(path_);  // the path may have changed while the result was written
  std::error_code ec;
  fs::rename(tmp_.path(), path_, ec);
  if (ec) {
    tmp_.Remove();
    throw std::runtime_error(path_.string() + ": cannot move the finished file into place: " +
                             ec.message());
  }
  tmp_.Keep();
}

void WriteFileAtomically(const fs::path& path, const std::string& content) {
  AtomicFile f(path);
  f.stream() << content;
  f.Commit();
}

}  // namespace refshape::io
