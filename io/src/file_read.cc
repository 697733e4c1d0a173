#include "refshape/io/file_read.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <sstream>
#include <vector>

namespace refshape::io {
namespace {

// 0 when `path` is a regular file (after links), else the errno that says why not.
int NotRegularFileError(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno;
  if (S_ISDIR(st.st_mode)) return EISDIR;
  return S_ISREG(st.st_mode) ? 0 : EINVAL;
}

}  // namespace

std::ifstream OpenFileForReading(const std::filesystem::path& path) {
  std::ifstream in;
  if (NotRegularFileError(path) == 0) in.open(path, std::ios::binary);
  if (!in.is_open()) in.setstate(std::ios::failbit);
  return in;
}

std::optional<std::string> ReadFileIfReadable(const std::filesystem::path& path) {
  std::ifstream in = OpenFileForReading(path);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return s.str();
}

std::string ReadFileHead(const std::filesystem::path& path, std::size_t max_bytes) {
  std::ifstream in = OpenFileForReading(path);
  if (!in) return {};
  std::string head(max_bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

std::string ReadFileTail(const std::filesystem::path& path, std::size_t max_bytes) {
  std::ifstream in = OpenFileForReading(path);
  if (!in) return {};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size <= 0) return {};
  const std::streamoff start = size > static_cast<std::streamoff>(max_bytes) ? size - static_cast<std::streamoff>(max_bytes) : 0;
  in.seekg(start);
  std::string tail(static_cast<std::size_t>(size - start), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  tail.resize(static_cast<std::size_t>(in.gcount()));
  return tail;
}

int ReadFileChunks(const std::filesystem::path& path, const std::function<void(const char*, std::size_t)>& chunk) {
  if (const int err = NotRegularFileError(path)) return err;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  std::vector<char> buf(1 << 16);
  int err = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      err = errno;
      break;
    }
    if (n == 0) break;
    chunk(buf.data(), static_cast<std::size_t>(n));
  }
  ::close(fd);
  return err;
}

}  // namespace refshape::io
