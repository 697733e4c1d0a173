#include "refshape/sim/obstacle_kind.h"

#include <array>
#include <stdexcept>
#include <string>

namespace refshape::sim {
namespace {

std::vector<std::filesystem::path> NoObstacleInputs(const ObstacleConfig&) { return {}; }

int BuildBoxObstacle(const ObstacleConfig& c, EnginePlant* plant) { return plant->AddBox(c.box); }

std::optional<run_folder::Body> BoxSceneBody(const ObstacleConfig& c) {
  run_folder::Visual v;
  v.type = run_folder::Visual::Type::kBox;
  v.size = c.box.size;
  v.rgba = Eigen::Vector4d(0.62, 0.45, 0.26, 1.0);  // wood
  return run_folder::Body{"wooden_surface", {v}};
}

int BuildForearmObstacle(const ObstacleConfig& c, EnginePlant* plant) { return plant->AddForearm(c.forearm); }

std::optional<run_folder::Body> ForearmSceneBody(const ObstacleConfig& c) {
  run_folder::Visual v;
  v.type = run_folder::Visual::Type::kCapsule;
  v.radius = c.forearm.radius;
  v.length = c.forearm.length - 2 * v.radius;  // between the sphere centres
  v.rgba = Eigen::Vector4d(0.87, 0.68, 0.56, 1.0);  // skin
  return run_folder::Body{"forearm_proxy", {v}};
}

std::vector<std::filesystem::path> ForearmInputs(const ObstacleConfig& c) {
  if (c.forearm.motion.profile == MotionProfile::kCsv) return {c.forearm.motion.file};
  return {};
}

int BuildNoObstacle(const ObstacleConfig&, EnginePlant*) { return -1; }
std::optional<run_folder::Body> NoSceneBody(const ObstacleConfig&) { return std::nullopt; }

const std::array<ObstacleKind, 3> kObstacleKindTable{{
    {ObstacleType::kBox, ObstacleTypeName(ObstacleType::kBox), BuildBoxObstacle, BoxSceneBody, "none",
     NoObstacleInputs},
    {ObstacleType::kForearm, ObstacleTypeName(ObstacleType::kForearm), BuildForearmObstacle, ForearmSceneBody,
     "lower_arm", ForearmInputs},
    {ObstacleType::kNone, ObstacleTypeName(ObstacleType::kNone), BuildNoObstacle, NoSceneBody, "none",
     NoObstacleInputs},
}};

}  // namespace

std::span<const ObstacleKind> ObstacleKinds() { return kObstacleKindTable; }

const ObstacleKind& ObstacleKindOf(ObstacleType type) {
  for (const ObstacleKind& k : kObstacleKindTable)
    if (k.type == type) return k;
  throw std::invalid_argument("ObstacleKindOf: obstacle type " + std::to_string(static_cast<int>(type)) +
                              " has no descriptor");
}

}  // namespace refshape::sim
