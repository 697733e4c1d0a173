#include "refshape/render/video_writer.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/stop_signal.h"

extern char** environ;

namespace refshape::render {
namespace {

bool IsExecutable(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// ffmpeg's last line when it names a full disk, a quota or a size limit: the errno it stands for
// (then the failure reads as every writer's "<path>: write failed: <reason> (disk full?)"), else 0.
int OutOfSpaceIn(const std::string& ffmpeg_line) {
  for (const int err : {ENOSPC, EDQUOT, EFBIG})
    if (ffmpeg_line.find(std::strerror(err)) != std::string::npos) return err;
  return 0;
}

std::string FormatFps(double fps) {
  std::ostringstream s;
  s.precision(10);
  s << fps;
  return s.str();
}

}  // namespace

std::string VideoOwnership(const std::filesystem::path& file) {
  const std::string no = "is not a video refshape render wrote (no '" + std::string(kVideoComment) +
                         "' tag)";
  std::ifstream in = io::OpenFileForReading(file);
  in.seekg(0, std::ios::end);
  const std::uint64_t file_bytes = in ? static_cast<std::uint64_t>(in.tellg()) : 0;
  in.seekg(0);
  // MP4 boxes: 32-bit big-endian size (1: a 64-bit size follows; 0: to the end), 4-byte type.
  // The tag is in 'moov' (at the front: +faststart); the first box is 'ftyp'.
  for (int box = 0; box < 64 && in; ++box) {
    unsigned char h[16];
    if (!in.read(reinterpret_cast<char*>(h), 8)) return no;
    std::uint64_t size = (std::uint64_t{h[0]} << 24) | (h[1] << 16) | (h[2] << 8) | h[3];
    const std::string type(reinterpret_cast<const char*>(h + 4), 4);
    std::uint64_t header = 8;
    if (size == 1) {
      if (!in.read(reinterpret_cast<char*>(h + 8), 8)) return no;
      size = 0;
      for (int i = 8; i < 16; ++i) size = (size << 8) | h[i];
      header = 16;
    }
    if (box == 0 && type != "ftyp") return no;
    if (size != 0 && size < header) return no;
    if (type == "moov") {
      constexpr std::uint64_t kMaxMoov = 64u << 20;  // [bytes]; an hour at 30 frames/s has ~2 MB
      // Never more than the file holds: a claimed size is not trusted for the allocation.
      const std::uint64_t n = std::min({size == 0 ? kMaxMoov : size - header, kMaxMoov, file_bytes});
      std::string moov(static_cast<std::size_t>(n), '\0');
      in.read(moov.data(), static_cast<std::streamsize>(n));
      moov.resize(static_cast<std::size_t>(in.gcount()));
      return moov.find(kVideoComment) != std::string::npos ? std::string() : no;
    }
    if (size == 0) return no;
    in.seekg(static_cast<std::streamoff>(size - header), std::ios::cur);
  }
  return no;
}

std::filesystem::path FindProgram(const std::string& program) {
  if (program.empty()) return {};
  if (program.find('/') != std::string::npos)
    return IsExecutable(program) ? std::filesystem::absolute(program) : std::filesystem::path();
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / program;
    if (IsExecutable(candidate)) return candidate;
  }
  return {};
}

VideoWriter::VideoWriter(std::filesystem::path out_mp4, const VideoSettings& settings)
    : out_(std::move(out_mp4)), settings_(settings) {
  const std::string out = out_.string();
  if (settings_.width % 2 != 0 || settings_.height % 2 != 0 || settings_.width < 16 ||
      settings_.height < 16)
    throw io::InputError({}, "--size", std::to_string(settings_.width) + "x" +
                                            std::to_string(settings_.height),
                          "is not valid for H.264 yuv420p video", "even width and height >= 16");
  if (!(settings_.fps >= kMinFps && settings_.fps <= kMaxFps))
    throw io::InputError({}, "--fps", io::NumberText(settings_.fps), "is out of range",
                         "a number in [" + io::NumberText(kMinFps) + ", " + io::NumberText(kMaxFps) + "] frames/s");
  const std::filesystem::path ffmpeg = FindProgram(settings_.ffmpeg);
  if (ffmpeg.empty())
    throw io::InputError({}, "ffmpeg", settings_.ffmpeg,
                          "is not an executable program on PATH (needed to write " + out + ")",
                          "install ffmpeg (bash scripts/setup.sh) or write PNG frames with --frames");
  io::RefuseNonRegularTarget(out_);  // a link, a folder, a FIFO or a device is never replaced
  const std::filesystem::path folder =
      out_.has_parent_path() ? out_.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw io::InputError({out, 0}, "cannot be written: folder '" + folder.string() +
                                        "' does not exist; allowed: a path in an existing, writable folder");
  if (::access(folder.c_str(), W_OK) != 0)
    throw io::InputError({out, 0}, "cannot be written: folder '" + folder.string() +
                                        "' is not writable; allowed: a path in an existing, writable folder");

  // Beside the result, under the temporary names of io/temporary.h (registered: removed on
  // SIGINT/SIGTERM too).
  io::RemoveStaleTemporaries(folder, out_.filename().string());  // of killed earlier renders
  tmp_ = io::ScopedTemporary(folder / io::TemporaryName(out_.filename().string(), "tmp"));
  log_ = io::ScopedTemporary(folder / io::TemporaryName(out_.filename().string(), "log"));
  const std::string size = std::to_string(settings_.width) + "x" + std::to_string(settings_.height);
  const std::vector<std::string> args = {
      ffmpeg.string(), "-nostdin",  "-hide_banner", "-loglevel", "error", "-y",
      "-f", "rawvideo", "-pix_fmt", "rgba", "-s", size, "-r", FormatFps(settings_.fps), "-i", "-",
      "-c:v", "libx264", "-preset", settings_.preset, "-crf", std::to_string(settings_.crf),
      "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-metadata", std::string("comment=") + kVideoComment,
      "-f", "mp4", tmp_.path().string()};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("render: cannot create a pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_.path().c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // Its own process group: a terminal's Ctrl-C reaches refshape only, which stops ffmpeg itself
  // and removes the unfinished file.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  const int rc = posix_spawn(&pid_, ffmpeg.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    pid_ = -1;
    log_.Remove();
    tmp_.Keep();  // never created
    throw std::runtime_error("render: cannot start " + ffmpeg.string() + ": " + std::strerror(rc));
  }
  pipe_fd_ = fds[1];
  io::NoteChildProcess(pid_);
}

VideoWriter::~VideoWriter() { Abort(); }

void VideoWriter::Abort() {
  if (pipe_fd_ >= 0) ::close(pipe_fd_);
  pipe_fd_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    io::ForgetChildProcess(pid_);
    pid_ = -1;
  }
  tmp_.Remove();
  log_.Remove();
}

std::string VideoWriter::LastLogLine() const {
  std::istringstream in(io::ReadFileIfReadable(log_.path()).value_or(std::string()));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.empty() ? "no message" : last;
}

void VideoWriter::AddFrame(const Image& frame) {
  if (frame.width != settings_.width || frame.height != settings_.height)
    throw std::runtime_error("render: frame size does not match the video size");
  if (pipe_fd_ < 0) throw std::runtime_error("render: video already finished");
  // A dead ffmpeg makes write() fail with EPIPE; SIGPIPE would kill us instead, so block it here.
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  const int err = io::WriteAll(pipe_fd_, reinterpret_cast<const char*>(frame.rgba.data()), frame.rgba.size());
  // Consume a SIGPIPE raised while blocked, then restore the mask.
  if (err == EPIPE) {
    timespec zero{0, 0};
    sigtimedwait(&block, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (err != 0) {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, 0) == pid_) pid_ = -1;
    const std::string line = LastLogLine();
    const std::string msg = "render: ffmpeg stopped accepting frames (" + line + ")";
    Abort();
    if (const int full = OutOfSpaceIn(line)) throw io::WriteFailed(out_, full);
    throw std::runtime_error(msg);
  }
  ++frames_;
}

void VideoWriter::Finish() {
  if (pipe_fd_ < 0) throw std::runtime_error("render: video already finished");
  if (frames_ == 0) {
    // ffmpeg would write a valid, empty MP4: never put one in place of the user's file.
    Abort();
    throw std::runtime_error("render: no frame was given for " + out_.string());
  }
  ::close(pipe_fd_);
  pipe_fd_ = -1;
  int status = 0;
  // ffmpeg finishes encoding after the last frame; a stop request meanwhile abandons the video.
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    if (io::StopRequested()) {
      Abort();
      io::ThrowInterrupted();
    }
  }
  io::ForgetChildProcess(pid_);
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string line = LastLogLine();
    const std::string msg = "render: ffmpeg failed writing " + out_.string() + " (" + line + ")";
    Abort();
    if (const int full = OutOfSpaceIn(line)) throw io::WriteFailed(out_, full);
    throw std::runtime_error(msg);
  }
  io::RefuseNonRegularTarget(out_);  // the path may have changed while the video was encoded
  std::error_code ec;
  std::filesystem::rename(tmp_.path(), out_, ec);
  if (ec) {
    Abort();
    throw std::runtime_error("render: cannot move the finished video into place: " + ec.message());
  }
  tmp_.Keep();
  log_.Remove();
}

}  // namespace refshape::render
