#include "refshape/sim/scenario.h"

#include <map>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <dlfcn.h>

#include "refshape/io/input_error.h"
#include "refshape/io/key_range_lister.h"
#include "refshape/io/limits.h"
#include "refshape/io/number_text.h"
#include "refshape/io/yaml_archive.h"
#include "refshape/sim/obstacle_motion.h"

namespace refshape::sim {
namespace fs = std::filesystem;

namespace {

// The file this code was loaded from: the executable, or the shared object holding it (the Python
// module), canonical; empty if unknown.
fs::path FileOfThisCode() {
  Dl_info info{};
  std::error_code ec;
  if (dladdr(reinterpret_cast<void*>(&FileOfThisCode), &info) != 0 && info.dli_fname && *info.dli_fname) {
    fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) return p;
  }
  return {};
}

}  // namespace

fs::path DataDir() {
  // Found from the binary holding this code, so that a build tree or an installation that moved
  // (or a copy of the tree on another host) finds its own data, and nothing a build baked in is
  // read: the first of
  //   $REFSHAPE_DATA_DIR (if set: it must hold robots/);
  //   walking up from the executable's folder, then from the shared object's (the Python module,
  //   <prefix>/lib/python3.X/dist-packages/refshape/), at most 6 levels: a folder's
  //   share/refshape (installed: <prefix>/bin -> <prefix>/share/refshape), or the folder itself
  //   when it holds the shipped robot (a build tree inside the source tree: build/release/bin/refshape
  //   -> the source tree).
  // None found: io::InputError saying so (a binary copied away from its data).
  static const fs::path dir = [] {
    const fs::path marker = fs::path("robots") / "lwr4plus_shadow_lite" / "profile.yaml";
    std::error_code ec;
    if (const char* env = std::getenv("REFSHAPE_DATA_DIR"); env && *env) return fs::path(env);
    std::vector<fs::path> starts;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) starts.push_back(exe.parent_path());
    if (const fs::path self = FileOfThisCode(); !self.empty() && self != exe) starts.push_back(self.parent_path());
    for (const fs::path& start : starts) {
      fs::path up = start;
      for (int level = 0; level < 6 && up.has_relative_path(); ++level, up = up.parent_path()) {
        if (fs::exists(up / "share" / "refshape" / marker, ec)) return up / "share" / "refshape";
        if (fs::exists(up / marker, ec)) return up;
      }
    }
    return fs::path();
  }();
  if (dir.empty())
    throw io::InputError({"", 0},
                         "refshape's data folder (robots/, scenarios/) was not found: no share/refshape and no source "
                         "tree above the program or module; allowed: an installed tree (cmake --install), a build inside "
                         "the source tree, or REFSHAPE_DATA_DIR set to the folder holding robots/");
  return dir;
}

fs::path DefaultRobotProfile() { return DataDir() / "robots" / "lwr4plus_shadow_lite" / "profile.yaml"; }

namespace {

// Checks across components (each config's own ranges were checked where it was read).
void CheckAcrossComponents(const Scenario& s, const io::YamlMap& m) {
  if (std::string err = s.strategy.CheckControlPeriod(s.physics.dt); !err.empty())
    throw io::InputError({s.file.string(), 0}, "strategy." + std::string(s.strategy.name()) + ": " + err);
  // A csv forearm trajectory is read and checked now, before anything runs (file:line errors).
  const ObstacleMotionConfig& motion = s.obstacle.forearm.motion;
  if (motion.profile == MotionProfile::kCsv) {
    if (motion.file.empty())
      throw io::InputError(m.Where("obstacle"), "key 'obstacle.forearm.motion.file'", "",
                           "is missing for profile csv", "the path of a trajectory CSV file");
    ObstacleMotion{motion};
  }
  const double lasts = s.trajectory.hold + s.trajectory.MotionDuration();
  if (lasts > 1e6)
    throw io::InputError(m.Where("trajectory"), "key 'trajectory'", "",
                         "lasts " + io::ShortNumberText(lasts) + " s (hold + motion)",
                         "at most 1e6 s: a larger contact_velocity or a shorter path");
}

// Every step is recorded (about io::limits::kBytesPerStep of memory each): bound the run's size.
void CheckRecordSize(const Scenario& s, const io::YamlMap& m) {
  const double steps = std::ceil(s.duration / s.physics.dt);
  if (steps > static_cast<double>(io::limits::kMaxSteps))
    throw io::InputError(m.Where("duration"), "key 'duration'", io::NumberText(s.duration),
                         "needs " + io::ShortNumberText(steps) + " steps of physics.dt = " +
                             io::ShortNumberText(s.physics.dt) + " s (about " +
                             io::limits::ByteText(static_cast<std::uintmax_t>(steps * io::limits::kBytesPerStep)) +
                             " of record)",
                         "at most " + std::to_string(io::limits::kMaxSteps) +
                             " steps: a shorter duration or a larger physics.dt");
  // Pose frames hold every body's pose (~2 KB a frame for the shipped robot), at most one per step.
  if (s.record.pose_rate > 0) {
    const double frames = std::floor(s.duration * std::min(s.record.pose_rate, 1.0 / s.physics.dt));
    if (frames > static_cast<double>(io::limits::kMaxPoseFrames))
      throw io::InputError(m.Where("record"), "key 'record.pose_rate'", io::NumberText(s.record.pose_rate),
                           "records " + io::ShortNumberText(frames) + " pose frames over duration = " +
                               io::ShortNumberText(s.duration) + " s",
                           "at most " + std::to_string(io::limits::kMaxPoseFrames) +
                               " frames: a lower record.pose_rate (0 = none) or a shorter duration");
  }
}

}  // namespace

Scenario LoadScenario(const fs::path& path, const std::vector<Override>& overrides) {
  Scenario s;
  s.file = path;
  s.robot = DefaultRobotProfile();
  const io::YamlMap m = io::LoadYamlConfig(path, overrides, &s);
  CheckAcrossComponents(s, m);
  CheckRecordSize(s, m);
  return s;
}

std::optional<IntegerKey> FindIntegerKey(const std::string& key_path) {
  static const std::map<std::string, IntegerKey> keys = [] {
    // The whole-number keys of the schema and their ranges (key_range_lister.h).
    std::map<std::string, IntegerKey> out;
    Scenario s;
    io::ListKeyRanges(s, [&](const std::string& key, const io::Range& r, bool scalar) {
      if (scalar && r.whole) out[key] = {static_cast<long>(r.lo), static_cast<long>(r.hi)};
    });
    return out;
  }();
  const auto it = keys.find(key_path);
  if (it == keys.end()) return std::nullopt;
  return it->second;
}

std::string ResolvedScenarioYaml(const Scenario& scenario) {
  return std::string("# refshape resolved scenario: every key, defaults included; run it again with\n"
                     "# `refshape run scenario.resolved.yaml` for the same result.\n") +
         io::WriteYamlConfig(scenario) + "\n";
}

}  // namespace refshape::sim
