// Reading a file refshape did not just create in this process: the one place where the library
// opens a file for reading (besides limits.h's ReadInputFile and the YAML loader, which add a size
// limit and strict parsing). Every opener here refuses what is not a regular file before opening it,
// so a FIFO or a device named where a file is expected (a run folder's timeseries.csv, a lock
// record, a sweep's list) never blocks the reader or streams forever; a missing, unreadable or
// non-regular file is "cannot be read", as the caller words it.
//
// An open of a user path outside io/ is refused by ctest `file_open_check`
// (tests/layering/file_open_check.py), unless its allow-list names it with the reason.
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>

namespace refshape::io {

// The whole file; nullopt when it is not a regular file or cannot be opened or read through.
std::optional<std::string> ReadFileIfReadable(const std::filesystem::path& path);

// At most the first `max_bytes` bytes ("" when the file cannot be read): a header, a signature.
std::string ReadFileHead(const std::filesystem::path& path, std::size_t max_bytes);

// At most the last `max_bytes` bytes ("" when the file cannot be read): the end of a log.
std::string ReadFileTail(const std::filesystem::path& path, std::size_t max_bytes);

// A binary input stream on `path`, for a reader that streams (a pose track, a CSV header, an MP4's
// boxes): not open (`!stream`) when the file is not a regular file or cannot be opened.
std::ifstream OpenFileForReading(const std::filesystem::path& path);

// Reads the file in chunks of up to 64 KiB, handing each to `chunk`; returns 0, or the errno of the
// failure (ENOENT, EACCES, EISDIR, ..., EINVAL for a file that is not a regular one, or of a read).
int ReadFileChunks(const std::filesystem::path& path, const std::function<void(const char*, std::size_t)>& chunk);

}  // namespace refshape::io
