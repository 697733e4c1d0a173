// The robot (its profile and URDF description) loaded once for a process that builds many
// simulations of it: the sweep's fork runner (experiments/sweep/sweep_engine.h) preloads it in
// the parent, and every forked child finds it here instead of parsing the profile and the URDF and
// reading and checking every mesh again. Nothing is cached unless PreloadRobot was called, so a
// single `refshape run` behaves as before.
//
// An entry is used only while its files are what was loaded: the profile's and the URDF's bytes
// are compared (small files), and every mesh's size and modification time; a file changed since is
// loaded afresh (and the entry is not updated: it stays what the parent loaded).
#pragma once

#include <filesystem>

#include "refshape/sim/robot_description.h"
#include "refshape/sim/robot_profile.h"

namespace refshape::sim {

struct LoadedRobot {
  RobotProfile profile;
  RobotDescription description;  // as LoadRobotDescription(profile.urdf) returns it
};

// The robot of `profile_file`: from the cache when its entry is current, otherwise loaded
// (LoadRobotProfile, LoadRobotDescription; their errors).
LoadedRobot LoadRobotCached(const std::filesystem::path& profile_file);
// Loads the robot of `profile_file` and keeps it for LoadRobotCached (replacing an older entry).
void PreloadRobot(const std::filesystem::path& profile_file);
// How many LoadRobotCached calls were answered from the cache (for tests).
long RobotCacheHits();

}  // namespace refshape::sim
