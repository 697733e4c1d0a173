// One descriptor per obstacle kind (the scenario's obstacle.type: box, forearm, none): its name, how
// its params are read (ObstacleConfig's block obstacle.<kind>.*, plant_config.h), how it is built in
// a plant of any engine (world.h EnginePlant), its scene visual (run_folder/scene.h) and the
// ISO/TS 15066 body region its contact is judged against (run_folder/metrics.h). Adding a kind: its
// params struct and block in plant_config.h, one entry in obstacle_kind.cc, and each engine's Add call
// (world.h) that builds its body.
#pragma once

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "refshape/run_folder/scene.h"
#include "refshape/sim/plant_config.h"
#include "refshape/sim/world.h"

namespace refshape::sim {

struct ObstacleKind {
  ObstacleType type;
  std::string_view name;           // = ObstacleTypeName(type)
  // Builds its body in the plant and returns its obstacle id; -1: the kind builds nothing.
  int (*build)(const ObstacleConfig& config, EnginePlant* plant);
  // Its body in the scene (name and visuals); nullopt: none.
  std::optional<run_folder::Body> (*scene_body)(const ObstacleConfig& config);
  std::string_view iso_region;     // run_folder::MetricsOptions::iso_region: "none", "lower_arm", ...
  // The input files its params name (recorded in the run's info), e.g. a motion csv.
  std::vector<std::filesystem::path> (*inputs)(const ObstacleConfig& config);
};

// Every kind, in kObstacleTypeNames order.
std::span<const ObstacleKind> ObstacleKinds();
const ObstacleKind& ObstacleKindOf(ObstacleType type);

}  // namespace refshape::sim
