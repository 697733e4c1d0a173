#include "refshape/sim/robot_cache.h"

#include "refshape/io/file_read.h"

#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "refshape/sim/urdf_loader.h"

namespace refshape::sim {
namespace {

namespace fs = std::filesystem;

struct FileStamp {
  std::uintmax_t size = 0;
  fs::file_time_type mtime{};
  bool operator==(const FileStamp&) const = default;
};

struct Entry {
  LoadedRobot robot;
  std::string profile_text;
  std::string urdf_text;
  std::vector<std::pair<std::string, FileStamp>> meshes;
};

std::optional<std::string> ReadBytes(const fs::path& file) { return io::ReadFileIfReadable(file); }

std::optional<FileStamp> StampOf(const std::string& file) {
  std::error_code ec;
  FileStamp s;
  s.size = fs::file_size(file, ec);
  if (ec) return std::nullopt;
  s.mtime = fs::last_write_time(file, ec);
  if (ec) return std::nullopt;
  return s;
}

std::map<std::string, Entry>& Cache() {
  static std::map<std::string, Entry> cache;  // by absolute profile path
  return cache;
}
long g_hits = 0;

std::string Key(const fs::path& profile_file) { return fs::absolute(profile_file).lexically_normal().string(); }

bool Current(const Entry& e, const fs::path& profile_file) {
  if (ReadBytes(profile_file) != e.profile_text) return false;
  if (ReadBytes(e.robot.profile.urdf) != e.urdf_text) return false;
  for (const auto& [file, stamp] : e.meshes)
    if (StampOf(file) != stamp) return false;
  return true;
}

}  // namespace

LoadedRobot LoadRobotCached(const fs::path& profile_file) {
  const auto it = Cache().find(Key(profile_file));
  if (it != Cache().end() && Current(it->second, profile_file)) {
    ++g_hits;
    return it->second.robot;
  }
  LoadedRobot r;
  r.profile = LoadRobotProfile(profile_file);
  r.description = LoadRobotDescription(r.profile.urdf);
  return r;
}

void PreloadRobot(const fs::path& profile_file) {
  Entry e;
  // Read before loading: a file changed while it loads makes the entry stale, never wrong.
  std::optional<std::string> profile_text = ReadBytes(profile_file);
  if (!profile_text) return;
  e.robot.profile = LoadRobotProfile(profile_file);
  std::optional<std::string> urdf_text = ReadBytes(e.robot.profile.urdf);
  if (!urdf_text) return;
  std::vector<std::pair<std::string, FileStamp>> meshes;
  // The meshes are known only after the parse, so they are stamped after it (a mesh replaced
  // during these milliseconds would go unnoticed; the sweep does not edit its robot).
  e.robot.description = LoadRobotDescription(e.robot.profile.urdf);
  for (const Link& link : e.robot.description.links)
    for (const std::vector<Geometry>* gs : {&link.collisions, &link.visuals})
      for (const Geometry& g : *gs)
        if (g.type == Geometry::Type::kMesh) {
          const std::optional<FileStamp> s = StampOf(g.mesh_path);
          if (!s) return;
          meshes.emplace_back(g.mesh_path, *s);
        }
  e.profile_text = std::move(*profile_text);
  e.urdf_text = std::move(*urdf_text);
  e.meshes = std::move(meshes);
  Cache()[Key(profile_file)] = std::move(e);
}

long RobotCacheHits() { return g_hits; }

}  // namespace refshape::sim
