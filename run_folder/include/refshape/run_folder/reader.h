// A recorded run as `refshape render` (and the experiments) read it: the scene (bodies and their visuals), the pose track
// of every body, and the overlay signals of timeseries.csv. Rendering never re-simulates.
//
// The format of every file: run_folder/README.md (the one description).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "refshape/run_folder/metrics.h"
#include "refshape/run_folder/scene.h"
#include "refshape/run_folder/writer.h"

namespace refshape::run_folder {

// Poses X_WB of every body at every recorded time.
struct PoseTrack {
  int n_bodies = 0;
  std::vector<double> t;       // [s], strictly increasing
  std::vector<double> values;  // frame-major: values[(f * n_bodies + b) * 7 + k], k = px,py,pz,qw,qx,qy,qz

  int frames() const { return static_cast<int>(t.size()); }
  // X_WB of every body at time `time` (clamped to the recorded interval): positions interpolated
  // linearly, orientations by slerp between the two bracketing frames. `out` must have n_bodies
  // entries; does not allocate.
  void Interpolate(double time, std::vector<Eigen::Isometry3d>* out) const;
};

// The overlay signals, one entry per timeseries row.
struct OverlaySeries {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> sn_W, sd_W, F_W;
  std::vector<bool> latched;

  bool empty() const { return t.empty(); }
  // Index of the row nearest in time to `time` (rows must be non-empty).
  std::size_t Nearest(double time) const;
};

struct RecordedRun {
  std::filesystem::path dir;
  Scene scene;
  PoseTrack poses;
  OverlaySeries series;               // empty when timeseries.csv is absent
  std::vector<std::string> warnings;  // one line each, for stderr
};

// Throws io::InputError (one line naming the file, key and value) for a missing or malformed file;
// LoadRecordedRun also for a folder that fails VerifyRunFolder (scene.yaml and poses.bin must
// be listed in its manifest.json).
Scene LoadScene(const std::filesystem::path& scene_yaml, const std::filesystem::path& run_dir);
PoseTrack LoadPoseTrack(const std::filesystem::path& poses_bin, int expected_bodies,
                        std::vector<std::string>* warnings);
OverlaySeries LoadOverlaySeries(const std::filesystem::path& timeseries_csv);
RecordedRun LoadRecordedRun(const std::filesystem::path& run_dir);

// A run's metrics.json read back into the structs it was written from, through the same field list
// (metric_fields.h): null is NaN, the ISO/TS 15066 `pass` null is n/a; what metrics.json derives
// (the any-axis peaks, the margins, the real-time factor) is recomputed, not read. Writing the result
// with MetricsJson gives the file's bytes again. Throws io::InputError naming the file, the line and
// the field when the file is not what the writer writes.
struct MetricsFile {
  RunMetrics metrics{};
  RunInfo info;
};
MetricsFile ReadMetricsJson(const std::filesystem::path& metrics_json);

}  // namespace refshape::run_folder
