#include "refshape/run_folder/reader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "refshape/io/input_error.h"
#include "refshape/run_folder/writer.h"
#include "run_folder/synthetic_run.h"

namespace refshape::run_folder {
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

// scene.yaml is written without yaml-cpp's emitter (writer.cc): whatever the names, paths and
// numbers, LoadScene reads back what SceneYaml wrote, numbers bit for bit.
TEST(SceneYaml, ReadsBackWhatWasWrittenForAwkwardNamesPathsAndNumbers) {
  TempDir dir("scene_yaml");
  const std::vector<std::string> names = {
      "lwr_link_1", "a b", "x: y", "#hash", "- dash", "null", "True", "y", "1e3", "0x10", "'single'",
      "\"double\"", "back\\slash", "tab\there", "new\nline", "\xc3\xbc" "nicode", "", "[flow]", "{map}",
      "a,b", "~", "*alias", "&anchor", "!tag", "%percent", "@at", "`tick", "|pipe", ">fold", "?q"};
  Scene scene;
  scene.strategy = "shaper: x";
  for (std::size_t i = 0; i < names.size(); ++i) {
    Body b;
    b.name = names[i];
    Visual mesh;
    mesh.type = Visual::Type::kMesh;
    const std::string file = names[i].empty() || names[i].find('/') != std::string::npos
                                 ? "empty.stl" : "m " + std::to_string(i) + " " + names[i] + ".stl";
    if (names[i].find('\n') == std::string::npos) {  // a file name may hold anything but '/' and NUL
      mesh.mesh_file = dir.path() / file;
      std::ofstream(mesh.mesh_file) << "solid s\nendsolid s\n";
      mesh.mesh_scale = Eigen::Vector3d(1e-3, 0.1, 3.0);
      b.visuals.push_back(mesh);
    }
    Visual box;
    box.size = Eigen::Vector3d(0.1, 1.0 / 3.0, 2.5e-7);
    box.X_BV.translation() = Eigen::Vector3d(-0.0, 1e-300, 123456.789);
    box.rgba = Eigen::Vector4d(static_cast<float>(0.55), 1.0, 0.0, 0.5);
    b.visuals.push_back(box);
    Visual capsule;
    capsule.type = Visual::Type::kCapsule;
    capsule.radius = 0.02;
    capsule.length = 0.0;
    capsule.X_BV.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    b.visuals.push_back(capsule);
    scene.bodies.push_back(b);
  }
  scene.bodies.push_back(Body{"no visuals", {}});
  scene.sensor_body = 3;
  std::ofstream(dir / "scene.yaml") << SceneYaml(scene);
  const Scene back = LoadScene(dir / "scene.yaml", dir.path());
  EXPECT_EQ(back.strategy, scene.strategy);
  EXPECT_EQ(back.sensor_body, 3);
  ASSERT_EQ(back.bodies.size(), scene.bodies.size());
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const Body& want = scene.bodies[i];
    const Body& got = back.bodies[i];
    EXPECT_EQ(got.name, want.name);
    ASSERT_EQ(got.visuals.size(), want.visuals.size()) << want.name;
    for (std::size_t j = 0; j < want.visuals.size(); ++j) {
      const Visual& a = want.visuals[j];
      const Visual& b = got.visuals[j];
      EXPECT_EQ(b.type, a.type);
      EXPECT_EQ(b.mesh_file, a.mesh_file);
      EXPECT_EQ(b.mesh_scale, a.mesh_scale);
      EXPECT_EQ(b.size, a.size);
      EXPECT_EQ(b.radius, a.radius);
      EXPECT_EQ(b.length, a.length);
      EXPECT_EQ(b.rgba, a.rgba);
      EXPECT_EQ(b.X_BV.translation(), a.X_BV.translation());
      // The reader normalises the quaternion it reads: the rotation agrees to rounding.
      EXPECT_LT((b.X_BV.linear() - a.X_BV.linear()).norm(), 1e-15) << want.name;
    }
  }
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

// poses.bin must be exactly 16 + n_frames (1 + 7 n_bodies) 8 bytes: a cut, padded or miscounted
// file is an error naming the sizes, never a guess.
TEST(RecordedRun, PoseFileOfTheWrongSizeIsAnError) {
  auto expect_error = [](const std::filesystem::path& file, const std::string& must) {
    try {
      LoadPoseTrack(file, 5, nullptr);
      ADD_FAILURE() << "accepted " << file;
    } catch (const io::InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(file.string() + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(must), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  };
  // 101 frames of 5 bodies: 16 + 101 x 288 = 29104 bytes.
  TempDir cut("trunc");
  SyntheticRunSpec spec;
  spec.truncate_bytes = 20;
  WriteSyntheticRun(cut.path(), spec);
  expect_error(cut / "poses.bin", "size 29084 bytes, the header says 101 frames of 5 bodies, which "
                                  "is 16 + 101 x 288 bytes (truncated or corrupt)");
  TempDir zero("zeroframes");
  spec = {};
  spec.write_n_frames = false;
  WriteSyntheticRun(zero.path(), spec);
  expect_error(zero / "poses.bin", "the header says 0 frames");
  TempDir padded("padded");
  WriteSyntheticRun(padded.path());
  std::ofstream(padded / "poses.bin", std::ios::binary | std::ios::app) << std::string(288, '\0');
  expect_error(padded / "poses.bin", "size 29392 bytes");
  testing::WritePoseFile(padded / "empty.bin", 5, {}, {}, 0);
  expect_error(padded / "empty.bin", "holds no pose frame");
  // The intact file loads every frame.
  TempDir intact("intact");
  WriteSyntheticRun(intact.path());
  EXPECT_EQ(LoadPoseTrack(intact / "poses.bin", 5, nullptr).frames(), 101);
}

TEST(RecordedRun, AFolderThatFailsItsManifestIsNotLoaded) {
  TempDir dir("damaged");
  WriteSyntheticRun(dir.path());
  ASSERT_NO_THROW(LoadRecordedRun(dir.path()));
  std::filesystem::resize_file(dir / "timeseries.csv", 100);
  try {
    LoadRecordedRun(dir.path());
    FAIL() << "a truncated folder was loaded";
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind((dir / "timeseries.csv").string() + ": size 100 bytes, manifest.json says ", 0), 0u)
        << msg;
  }
  // A folder from before the checksums (or without a manifest) is refused with that reason.
  std::ofstream(dir / "manifest.json") << "{\"tool\": \"refshape\", \"version\": \"0.1.0\"}\n";
  try {
    LoadRecordedRun(dir.path());
    FAIL() << "an unverifiable folder was loaded";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has no file checksums (written by an older refshape, or corrupt)"),
              std::string::npos)
        << e.what();
  }
}

TEST(RecordedRun, MissingPosesIsAClearError) {
  TempDir dir("noposes");
  WriteSyntheticRun(dir.path());
  std::filesystem::remove(dir / "poses.bin");
  try {
    LoadRecordedRun(dir.path());
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("poses.bin: does not exist"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
}

TEST(RecordedRun, BodyCountMismatchAndBadMagicAreErrors) {
  TempDir dir("mismatch");
  WriteSyntheticRun(dir.path());
  EXPECT_THROW(LoadPoseTrack(dir / "poses.bin", 4, nullptr), io::InputError);
  std::ofstream(dir / "bad.bin") << "NOTAPOSEFILE....";
  EXPECT_THROW(LoadPoseTrack(dir / "bad.bin", 5, nullptr), io::InputError);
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
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("scene.yaml:5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bodies[0].visuals[0].radius"), std::string::npos) << msg;
  }
  std::ofstream(dir / "scene.yaml") << "format: refshape-scene-1\n"
                                       "bodies:\n"
                                       "  - name: a\n"
                                       "    colour: red\n";
  EXPECT_THROW(LoadScene(dir / "scene.yaml", dir.path()), io::InputError);
  std::ofstream(dir / "scene.yaml") << "format: refshape-scene-1\n"
                                       "bodies: [{name: a}]\n"
                                       "sensor_body: b\n";
  EXPECT_THROW(LoadScene(dir / "scene.yaml", dir.path()), io::InputError);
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
}  // namespace refshape::run_folder
