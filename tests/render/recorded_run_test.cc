#include "refshape/render/recorded_run.h"

#include <gtest/gtest.h>

#include <fstream>

#include "refshape/sim/io/input_error.h"
#include "synthetic_run.h"

namespace refshape::render {
namespace {

using testing::SyntheticRunSpec;
using testing::TempDir;
using testing::WriteSyntheticRun;

TEST(RecordedRun, LoadsTheSyntheticRun) {
  TempDir dir("load");
  WriteSyntheticRun(dir.path());
  const RecordedRun run = LoadRecordedRun(dir.path());
  ASSERT_EQ(run.scene.bodies.size(), 5u);
  EXPECT_EQ(run.scene.strategy, "shaper");
  EXPECT_EQ(run.scene.sensor_body, 2);
  EXPECT_EQ(run.scene.bodies[1].visuals[0].type, Visual::Type::kCapsule);
  EXPECT_EQ(run.scene.bodies[4].visuals[0].mesh_file, dir.path() / "marker.stl");
  EXPECT_DOUBLE_EQ(run.scene.bodies[1].visuals[1].X_BV.translation().z(), -0.2);
  EXPECT_EQ(run.poses.frames(), 101);
  EXPECT_EQ(run.series.t.size(), 501u);
  EXPECT_TRUE(run.warnings.empty());
}

TEST(RecordedRun, InterpolatesPositionsLinearlyAndOrientationsBySlerp) {
  TempDir dir("interp");
  WriteSyntheticRun(dir.path());
  const PoseTrack track = LoadPoseTrack(dir / "poses.bin", 5, nullptr);
  std::vector<Eigen::Isometry3d> X(5);
  const double t = 0.305;  // halfway between frames 30 and 31
  track.Interpolate(t, &X);
  const Eigen::Vector3d p30 = testing::SyntheticSensorPosition(0.30, 1.0);
  const Eigen::Vector3d p31 = testing::SyntheticSensorPosition(0.31, 1.0);
  EXPECT_LT((X[2].translation() - 0.5 * (p30 + p31)).norm(), 1e-12);
  // The arm's orientation: slerp halfway has equal angles to both ends.
  std::vector<Eigen::Isometry3d> A(5), B(5);
  track.Interpolate(0.30, &A);
  track.Interpolate(0.31, &B);
  const Eigen::Quaterniond qm(X[1].linear()), qa(A[1].linear()), qb(B[1].linear());
  EXPECT_NEAR(qm.angularDistance(qa), qm.angularDistance(qb), 1e-9);
  EXPECT_GT(qa.angularDistance(qb), 1e-4);
  // Outside the recording: clamped to the end frames.
  track.Interpolate(-1.0, &X);
  EXPECT_LT((X[2].translation() - testing::SyntheticSensorPosition(0.0, 1.0)).norm(), 1e-12);
  track.Interpolate(9.0, &X);
  EXPECT_LT((X[2].translation() - testing::SyntheticSensorPosition(1.0, 1.0)).norm(), 1e-12);
}

TEST(RecordedRun, InterruptedWriterFrameCountIsInferredAndTruncatedFrameDropped) {
  TempDir dir("trunc");
  SyntheticRunSpec spec;
  spec.write_n_frames = false;
  spec.truncate_bytes = 20;
  WriteSyntheticRun(dir.path(), spec);
  std::vector<std::string> warnings;
  const PoseTrack track = LoadPoseTrack(dir / "poses.bin", 5, &warnings);
  EXPECT_EQ(track.frames(), 100);  // 101 written, the last one cut
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("truncated last frame"), std::string::npos) << warnings[0];
}

TEST(RecordedRun, MissingPosesIsAClearError) {
  TempDir dir("noposes");
  WriteSyntheticRun(dir.path());
  std::filesystem::remove(dir / "poses.bin");
  try {
    LoadRecordedRun(dir.path());
    FAIL() << "no error";
  } catch (const sim::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("poses.bin: does not exist"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
}

TEST(RecordedRun, BodyCountMismatchAndBadMagicAreErrors) {
  TempDir dir("mismatch");
  WriteSyntheticRun(dir.path());
  EXPECT_THROW(LoadPoseTrack(dir / "poses.bin", 4, nullptr), sim::InputError);
  std::ofstream(dir / "bad.bin") << "NOTAPOSEFILE....";
  EXPECT_THROW(LoadPoseTrack(dir / "bad.bin", 5, nullptr), sim::InputError);
}

TEST(RecordedRun, SceneErrorsNameFileLineAndKey) {
  TempDir dir("scene");
  WriteSyntheticRun(dir.path());
  std::ofstream(dir / "scene.yaml") << "format: refshape-scene-1\n"
                                       "bodies:\n"
                                       "  - name: a\n"
                                       "    visuals:\n"
                                       "      - {type: sphere, radius: -1}\n";
  try {
    LoadScene(dir / "scene.yaml", dir.path());
    FAIL() << "no error";
  } catch (const sim::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("scene.yaml:5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bodies[0].visuals[0].radius"), std::string::npos) << msg;
  }
  std::ofstream(dir / "scene.yaml") << "format: refshape-scene-1\n"
                                       "bodies:\n"
                                       "  - name: a\n"
                                       "    colour: red\n";
  EXPECT_THROW(LoadScene(dir / "scene.yaml", dir.path()), sim::InputError);
  std::ofstream(dir / "scene.yaml") << "format: refshape-scene-1\n"
                                       "bodies: [{name: a}]\n"
                                       "sensor_body: b\n";
  EXPECT_THROW(LoadScene(dir / "scene.yaml", dir.path()), sim::InputError);
}

TEST(RecordedRun, NearestRowPicksTheCloserNeighbour) {
  OverlaySeries s;
  s.t = {0.0, 0.1, 0.2};
  EXPECT_EQ(s.Nearest(-5.0), 0u);
  EXPECT_EQ(s.Nearest(0.04), 0u);
  EXPECT_EQ(s.Nearest(0.06), 1u);
  EXPECT_EQ(s.Nearest(0.2), 2u);
  EXPECT_EQ(s.Nearest(7.0), 2u);
}

}  // namespace
}  // namespace refshape::render
