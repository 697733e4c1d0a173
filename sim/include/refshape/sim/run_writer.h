// Writes a run's output folder (DESIGN.md "A run's output folder"; render/README.md for the pose
// format). The folder is assembled under a temporary name beside its final path and renamed into
// place at the end, so a failed write never leaves a half-written run where the result would be. An
// existing folder at the final path is replaced only if it is a refshape run folder (has a
// manifest.json); anything else there is an error.
//
//   timeseries.csv          one row per recorded tick (see WriteTimeseriesCsv)
//   metrics.json            the metrics (metrics.h), status, wall time, real-time factor
//   scenario.resolved.yaml  the fully resolved scenario
//   manifest.json           tool version, git revision, seed, host, time, command line
//   scene.yaml + poses.bin  bodies, their visuals and pose tracks, for `refshape render`
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "refshape/sim/metrics.h"
#include "refshape/sim/robot_description.h"
#include "refshape/sim/run_record.h"

namespace refshape::sim {

struct SceneVisual {
  std::string type;  // box | sphere | cylinder | capsule | mesh
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double radius = 0.0, length = 0.0;
  std::string file;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
};

struct SceneBody {
  std::string name;
  std::vector<SceneVisual> visuals;
};

struct RunInfo {
  std::string tool_version, git_revision, command_line;
  std::string strategy;
  std::string status = "ok";    // "ok" or "diverged: <reason>"
  double wall_time = 0.0;       // [s]
  double simulated_time = 0.0;  // [s]
  std::uint64_t seed = 0;
};

struct RunOutput {
  RunInfo info;
  std::string resolved_scenario_yaml;
  RunRecord record;
  RunMetrics metrics{};
  std::vector<SceneBody> scene;
  std::string sensor_body;
  PoseRecord poses;
  int decimation = 1;
};

// The visuals of a description link, for the scene.
std::vector<SceneVisual> LinkVisuals(const Link& link);

void WriteRunFolder(const std::filesystem::path& dir, const RunOutput& output);

// Pieces, exposed for tests and for the sweep summary.
std::string MetricsJson(const RunMetrics& m, const RunInfo& info);
void WriteTimeseriesCsv(std::ostream& os, const RunRecord& record, int decimation);
void WritePosesBin(std::ostream& os, const PoseRecord& poses);

}  // namespace refshape::sim
