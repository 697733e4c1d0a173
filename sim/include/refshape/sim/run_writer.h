// Writes a run's output folder (DESIGN.md "A run's output folder"; render/README.md for the pose
// format). The folder is assembled under a temporary name beside its final path and renamed into
// place at the end, so a failed write never leaves a half-written run where the result would be. An
// existing folder at the final path is replaced only if it is a refshape run folder (has a
// manifest.json); anything else there is an error.
//
//   timeseries.csv          one row per recorded tick (see WriteTimeseriesCsv)
//   metrics.json            the metrics (metrics.h), status, wall time, real-time factor
//   scenario.resolved.yaml  the fully resolved scenario
//   manifest.json           tool version, git revision, seed, host, time, command line, and the
//                           size and CRC-32 of every other file (written last: marks completeness)
//   scene.yaml + poses.bin  bodies, their visuals and pose tracks, for `refshape render`
//
// Whatever reads an earlier run folder checks it first with VerifyRunFolder: a folder whose files
// do not match its manifest (truncated, modified, missing), or whose manifest is unreadable or has
// no checksums (an older refshape), is not trusted.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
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

// Throws InputError when `dir` cannot be used (a non-run folder is there, a file is in the way,
// permission denied) and std::runtime_error "<path>: write failed: <reason> (disk full?)" when
// writing fails; in both cases nothing is left behind (no folder, no temporary folder).
void WriteRunFolder(const std::filesystem::path& dir, const RunOutput& output);

// The files manifest.json lists for a run written by `refshape run`, in the order they are written.
inline const std::vector<std::string>& RunFolderFiles() {
  static const std::vector<std::string> files = {"timeseries.csv", "metrics.json",
                                                 "scenario.resolved.yaml", "scene.yaml", "poses.bin"};
  return files;
}

// Size and CRC-32 (zlib's crc32(), the checksum of gzip and PNG) of a file's bytes.
struct FileDigest {
  std::uintmax_t bytes = 0;
  std::uint32_t crc32 = 0;
};
FileDigest DigestBytes(std::string_view bytes);
// Reads the whole file; throws std::runtime_error naming it if it cannot be read.
FileDigest DigestFile(const std::filesystem::path& file);

// The "files" member of manifest.json for the given (name, digest) pairs, as written by
// WriteRunFolder: {"timeseries.csv": {"bytes": 1234, "crc32": "89abcdef"}, ...} (one per line).
std::string ManifestFilesJson(const std::vector<std::pair<std::string, FileDigest>>& files);

// Checks a run folder against its manifest.json: the manifest is valid and lists bytes and CRC-32
// for every file in `required`, and every file it lists has exactly that size and checksum.
// Returns "" when the folder is intact, otherwise one line naming the file and the reason, e.g.
//   runs/0003/metrics.json: size 812 bytes, manifest.json says 1024 (truncated?)
//   runs/0003/manifest.json: does not exist (not a complete run folder)
//   runs/0003/manifest.json: has no file checksums (written by an older refshape, or corrupt)
// Reads every listed file once (a few ms for a long run).
std::string VerifyRunFolder(const std::filesystem::path& dir,
                            const std::vector<std::string>& required = RunFolderFiles());
// VerifyRunFolder for commands that read a run folder: throws InputError with the reason and what
// to do (run the scenario again).
void CheckRunFolder(const std::filesystem::path& dir,
                    const std::vector<std::string>& required = RunFolderFiles());

// Pieces, exposed for tests and for the sweep summary.
std::string MetricsJson(const RunMetrics& m, const RunInfo& info);
void WriteTimeseriesCsv(std::ostream& os, const RunRecord& record, int decimation);
void WritePosesBin(std::ostream& os, const PoseRecord& poses);

}  // namespace refshape::sim
