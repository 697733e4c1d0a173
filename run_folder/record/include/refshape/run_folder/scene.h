// The scene of a run: the bodies drawn by `refshape render` and their visuals, one type set for the
// simulator that writes scene.yaml and the renderer that reads it (format: run_folder/README.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace refshape::run_folder {

struct Visual {
  enum class Type { kMesh, kBox, kSphere, kCylinder, kCapsule } type = Type::kBox;
  std::filesystem::path mesh_file;                          // kMesh (absolute once loaded)
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();           // kBox: full extents [m]
  double radius = 0.0;                                      // sphere, cylinder, capsule [m]
  double length = 0.0;  // cylinder: along z [m]; capsule: between the sphere centres [m]
  Eigen::Isometry3d X_BV = Eigen::Isometry3d::Identity();  // visual frame V in body frame B
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
};

// "mesh", "box", "sphere", "cylinder", "capsule" (scene.yaml's `type`), and the inverse.
std::string_view VisualTypeName(Visual::Type type) noexcept;
std::optional<Visual::Type> ParseVisualType(std::string_view name) noexcept;

struct Body {
  std::string name;
  std::vector<Visual> visuals;
};

struct Scene {
  std::string strategy;      // shown in the video's text line
  std::vector<Body> bodies;  // in the order of poses.bin
  int sensor_body = -1;      // index into bodies of the body carrying the force arrow, -1 if none
};

}  // namespace refshape::run_folder
