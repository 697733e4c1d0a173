#include "refshape/run_folder/manifest.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <set>
#include <sstream>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "refshape/io/atomic_file.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/output_path.h"

namespace refshape::run_folder {
namespace fs = std::filesystem;

namespace {

// A whole number written with digits only (JSON's non-negative integer), at most 19 digits.
bool ParseBytes(const YAML::Node& n, std::uintmax_t* out) {
  if (!n || !n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos)
    return false;
  *out = std::stoull(s);
  return true;
}

bool ParseCrc(const YAML::Node& n, std::uint32_t* out) {
  if (!n || !n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s.size() != 8 || s.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    return false;
  *out = static_cast<std::uint32_t>(std::stoul(s, nullptr, 16));
  return true;
}

// A plain file name inside the run folder (no path, no control characters, at most NAME_MAX).
bool PlainFileName(const std::string& name) {
  if (name.empty() || name.size() > 255 || name == "." || name == ".." || name == "manifest.json")
    return false;
  return std::none_of(name.begin(), name.end(), [](char c) {
    return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20;
  });
}

}  // namespace

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string Hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(v));
  return buf;
}

FileDigest DigestBytes(std::string_view bytes) {
  FileDigest d;
  d.bytes = bytes.size();
  uLong crc = ::crc32(0L, Z_NULL, 0);
  const char* p = bytes.data();
  for (std::size_t left = bytes.size(); left > 0;) {
    const std::size_t n = std::min<std::size_t>(left, 1u << 30);  // crc32() takes a uInt length
    crc = ::crc32(crc, reinterpret_cast<const Bytef*>(p), static_cast<uInt>(n));
    p += n;
    left -= n;
  }
  d.crc32 = static_cast<std::uint32_t>(crc);
  return d;
}

FileDigest DigestFile(const fs::path& file) {
  FileDigest d;
  uLong crc = ::crc32(0L, Z_NULL, 0);
  const int err = io::ReadFileChunks(file, [&](const char* data, std::size_t n) {
    crc = ::crc32(crc, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(n));
    d.bytes += static_cast<std::uintmax_t>(n);
  });
  if (err != 0) throw std::runtime_error(file.string() + ": cannot be read (" + std::strerror(err) + ")");
  d.crc32 = static_cast<std::uint32_t>(crc);
  return d;
}

std::string ManifestFilesJson(const std::vector<std::pair<std::string, FileDigest>>& files) {
  std::string out = "{";
  for (std::size_t i = 0; i < files.size(); ++i)
    out += (i ? ",\n    " : "\n    ") + JsonString(files[i].first) +
           ": {\"bytes\": " + std::to_string(files[i].second.bytes) + ", \"crc32\": \"" +
           Hex32(files[i].second.crc32) + "\"}";
  return out + (files.empty() ? "}" : "\n  }");
}

std::string VerifyRunFolder(const fs::path& dir, const std::vector<std::string>& required) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return dir.string() + ": is not a folder";
  const fs::path manifest = dir / "manifest.json";
  const std::string m = manifest.string();
  if (!fs::exists(manifest, ec)) return m + ": does not exist (not a complete run folder)";
  // A manifest is about 1 kB: a huge one is not read into memory.
  constexpr std::uintmax_t kMaxManifestBytes = 1u << 20;
  if (const std::uintmax_t size = fs::file_size(manifest, ec); !ec && size > kMaxManifestBytes)
    return m + ": is not valid (" + std::to_string(size) + " bytes; a manifest has about 1 kB)";
  YAML::Node root;
  try {
    root = YAML::LoadFile(m);  // JSON is YAML (flow style)
  } catch (const YAML::Exception& e) {
    return m + ": is not valid JSON (" + e.msg +
           (e.mark.line >= 0 ? " at line " + std::to_string(e.mark.line + 1) : std::string()) +
           "; truncated or corrupt?)";
  }
  if (!root.IsMap()) return m + ": is not valid (not a JSON object; truncated or corrupt?)";
  const YAML::Node files = root["files"];
  if (!files)
    return m + ": has no file checksums (written by an older refshape, or corrupt)";
  if (!files.IsMap()) return m + ": is not valid ('files' is not an object)";
  for (const std::string& name : required)
    if (!files[name]) return m + ": does not list " + name + " (corrupt?)";
  for (auto it = files.begin(); it != files.end(); ++it) {
    const std::string name = it->first.IsScalar() ? it->first.Scalar() : std::string();
    if (!PlainFileName(name))
      return m + ": is not valid (lists '" + (name.size() > 80 ? name.substr(0, 80) + "..." : name) +
             "', not a file name of the folder)";
    std::uintmax_t bytes = 0;
    std::uint32_t crc = 0;
    if (!it->second.IsMap() || !ParseBytes(it->second["bytes"], &bytes) ||
        !ParseCrc(it->second["crc32"], &crc))
      return m + ": is not valid (the entry of " + name +
             " needs \"bytes\": a whole number and \"crc32\": 8 hex digits)";
    const fs::path file = dir / name;
    const std::string f = file.string();
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) {
      if (errno == ENOENT)
        return f + ": does not exist (manifest.json lists it: " + std::to_string(bytes) + " bytes)";
      return f + ": cannot be read (" + std::strerror(errno) + ")";
    }
    if (!S_ISREG(st.st_mode)) return f + ": is not a regular file";
    const auto size = static_cast<std::uintmax_t>(st.st_size);
    if (size != bytes)
      return f + ": size " + std::to_string(size) + " bytes, manifest.json says " +
             std::to_string(bytes) + (size < bytes ? " (truncated?)" : " (appended to?)");
    FileDigest d;
    try {
      d = DigestFile(file);
    } catch (const std::exception& e) {
      return e.what();
    }
    if (d.bytes != bytes)
      return f + ": size " + std::to_string(d.bytes) + " bytes while read, manifest.json says " +
             std::to_string(bytes) + " (being written?)";
    if (d.crc32 != crc)
      return f + ": CRC-32 " + Hex32(d.crc32) + ", manifest.json says " + Hex32(crc) +
             " (modified or corrupt)";
  }
  return {};
}

std::string FolderOwnership(const fs::path& dir, std::string_view kind) {
  const std::string k(kind);
  const std::string not_ours = "is not a refshape " + k + " folder";
  const fs::path manifest = dir / "manifest.json";
  struct stat st {};
  if (::lstat(manifest.c_str(), &st) != 0) return not_ours + " (no manifest.json)";
  if (!S_ISREG(st.st_mode)) return not_ours + " (its manifest.json is not a regular file)";
  // A run's manifest has about 1 kB; a frames folder's about 60 bytes per frame.
  constexpr std::uintmax_t kMaxBytes = 64u << 20;
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxBytes) return not_ours + " (its manifest.json is too large)";
  YAML::Node root;
  try {
    root = YAML::LoadFile(manifest.string());
  } catch (const YAML::Exception& e) {
    return not_ours + " (its manifest.json is not valid JSON: " + e.msg + ")";
  }
  if (!root.IsMap() || !root["tool"] || !root["tool"].IsScalar() || root["tool"].Scalar() != "refshape")
    return not_ours + " (its manifest.json was not written by refshape)";
  const std::string has_kind =
      root["kind"] && root["kind"].IsScalar() ? root["kind"].Scalar() : std::string("run");
  if (has_kind != k) return "is a refshape " + has_kind + " folder, not a " + k + " folder";
  std::set<std::string> names = {"manifest.json"};
  const YAML::Node files = root["files"];
  if (files && files.IsMap()) {
    for (auto it = files.begin(); it != files.end(); ++it)
      if (it->first.IsScalar() && PlainFileName(it->first.Scalar())) names.insert(it->first.Scalar());
  } else if (!files && k == "run") {  // before the checksums: the files of a run, by name
    names.insert(RunFolderFiles().begin(), RunFolderFiles().end());
  } else {
    return not_ours + " (its manifest.json lists no files)";
  }
  const std::string foreign = io::FirstForeignEntry(dir, names);
  if (!foreign.empty()) return "is not only a refshape " + k + " folder: it " + foreign;
  return {};
}

void AddToManifest(const fs::path& dir, const std::vector<std::string>& names) {
  const fs::path manifest = dir / "manifest.json";
  const std::optional<std::string> read = io::ReadFileIfReadable(manifest);
  const std::string text = read.value_or(std::string());
  // The manifest as WriteRunFolder writes it: ..., "files": {...}\n}\n with "files" last.
  const std::size_t at = text.rfind("\n  \"files\": ");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
  }
  if (!read || at == std::string::npos || !root.IsMap() || !root["files"] || !root["files"].IsMap())
    throw std::runtime_error(manifest.string() + ": cannot add " + (names.empty() ? "" : names[0]) +
                             " (not a manifest refshape wrote)");
  std::vector<std::pair<std::string, FileDigest>> files;
  for (auto it = root["files"].begin(); it != root["files"].end(); ++it) {
    std::uintmax_t bytes = 0;
    std::uint32_t crc = 0;
    const std::string name = it->first.as<std::string>("");
    if (!ParseBytes(it->second["bytes"], &bytes) || !ParseCrc(it->second["crc32"], &crc))
      throw std::runtime_error(manifest.string() + ": the entry of " + name + " is not valid");
    if (std::find(names.begin(), names.end(), name) == names.end()) files.emplace_back(name, FileDigest{bytes, crc});
  }
  for (const std::string& name : names) files.emplace_back(name, DigestFile(dir / name));
  io::WriteFileAtomically(manifest, text.substr(0, at) + "\n  \"files\": " + ManifestFilesJson(files) + "\n}\n");
}

void CheckRunFolder(const fs::path& dir, const std::vector<std::string>& required) {
  const std::string reason = VerifyRunFolder(dir, required);
  if (!reason.empty())
    throw io::InputError({}, reason +
                             "; allowed: an intact run folder as `refshape run` writes it (run the "
                             "scenario again)");
}

}  // namespace refshape::run_folder
