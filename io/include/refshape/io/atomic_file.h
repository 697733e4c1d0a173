// AtomicFile: write a result under a temporary name beside its final path (temporary.h: never
// longer than NAME_MAX, registered for removal on SIGINT/SIGTERM) and rename it into place on
// Commit(), so that a failed or interrupted command never leaves a half-written result where it
// would have been. Without Commit() the destructor removes the temporary file.
//
// AtomicFile replaces an existing regular file at the path, and nothing else: a symbolic link, a
// folder, a FIFO or a device there is refused (io::InputError), when opening and again before the
// rename. Whether an existing regular file may be replaced at all is the caller's question: a path
// the user named is checked first with io::CheckOutput (output_path.h); the files inside a folder
// refshape owns (a sweep's summary.csv, a reproduction's report.md) are written directly.
#pragma once

#include <cstddef>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <streambuf>
#include <string>

#include "refshape/io/temporary.h"

namespace refshape::io {

// The one message of a failed write (exit 1): "<path>: write failed: <reason>", plus " (disk full?)"
// when the reason is a full disk, a quota or a file size limit (ENOSPC, EDQUOT, EFBIG). Every writer
// of a user's result reports a failed write through it.
std::runtime_error WriteFailed(const std::filesystem::path& shown, int err);
bool IsOutOfSpace(int err);

// An output buffer over a POSIX file descriptor that keeps the errno of the first failed write or
// close (an ofstream only sets failbit): what WriteFailed reports.
class ErrnoFileBuf : public std::streambuf {
 public:
  ErrnoFileBuf() { setp(buf_, buf_ + sizeof buf_); }
  ~ErrnoFileBuf() override;
  ErrnoFileBuf(const ErrnoFileBuf&) = delete;
  ErrnoFileBuf& operator=(const ErrnoFileBuf&) = delete;
  // Creates or truncates `path`; false with errno set when it cannot.
  bool Open(const std::filesystem::path& path);
  // Flushes and closes; returns 0 or the errno of the first failure.
  int Close();
  bool is_open() const { return fd_ >= 0; }

 protected:
  int_type overflow(int_type c) override;
  int sync() override { return Drain() ? 0 : -1; }

 private:
  bool Drain();
  int fd_ = -1;
  int error_ = 0;
  char buf_[1 << 16];
};

class AtomicFile {
 public:
  // Opens ".<name>.tmp-<token>" beside `path` for writing; throws InputError naming the path if it
  // cannot (or if what is at `path` is not a regular file).
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, checks for write errors (e.g. a full disk: WriteFailed's "<path>: write failed:
  // <reason> (disk full?)"), renames into place; throws std::runtime_error. It does not poll for a stop request: a work loop does (stop_signal.h), and
  // a command that is stopping may still write its last small files (a sweep's summary).
  void Commit();

 private:
  std::filesystem::path path_;
  ScopedTemporary tmp_;
  ErrnoFileBuf buf_;
  std::ostream out_{&buf_};
};

// Writes `content` to `path` through an AtomicFile.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& content);

// Writes all `size` bytes of `data` to the file descriptor `fd`, again after a short write or EINTR;
// returns 0, or the errno of the failed write (EIO for a write that wrote nothing). The one write loop
// of every writer over a descriptor (ErrnoFileBuf, the run folder's digesting writer, the video pipe).
int WriteAll(int fd, const char* data, std::size_t size);

// Throws InputError naming `path` when something other than a regular file is there (a link, a
// folder, a FIFO, a device); nothing there, or a regular file, passes.
void RefuseNonRegularTarget(const std::filesystem::path& path);

}  // namespace refshape::io
