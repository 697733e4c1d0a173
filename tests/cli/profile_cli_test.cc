// Robot profiles as a user writes them: a sensor's `radius` is its collision sphere
// (robots/README.md). A sensor link without <collision> gets the sphere; a sphere of another radius
// is exit 2 naming the profile, the key, the link and both values -- never exit 1.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_test_util.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

const fs::path kProfileArm = fs::path(REFSHAPE_SOURCE_DIR) / "robots" / "lwr4plus";

std::string ReadProfileText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shipped arm + tool in `d`, its sensor's <collision> replaced by `collision` and the profile's
// sensor radius by `radius`.
void WriteRobot(const ScratchDir& d, const std::string& collision, const std::string& radius) {
  std::string urdf = ReadProfileText(kProfileArm / "lwr4plus_tool.urdf");
  for (std::size_t at = 0; (at = urdf.find("filename=\"meshes/", at)) != std::string::npos;)
    urdf.replace(at, 17, "filename=\"" + (kProfileArm / "meshes").string() + "/");
  const std::string sphere =
      "<collision><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><geometry><sphere "
      "radius=\"0.01\"/></geometry></collision>";
  const std::size_t sensor = urdf.find("<link name=\"tool_sensor\">");
  const std::size_t at = urdf.find(sphere, sensor);
  ASSERT_TRUE(sensor != std::string::npos && at != std::string::npos);
  urdf.replace(at, sphere.size(), collision);
  d.Write("robot.urdf", urdf);
  std::string profile = ReadProfileText(kProfileArm / "profile.yaml");
  profile.replace(profile.find("urdf: lwr4plus_tool.urdf"), 24, "urdf: robot.urdf");
  profile.replace(profile.find("radius: 0.01}"), 13, "radius: " + radius + "}");
  d.Write("profile.yaml", profile);
  d.Write("scenario.yaml", "robot: profile.yaml\nduration: 0.1\n");
}

TEST(ProfileCli, ASensorLinkWithoutCollisionGetsTheProfilesSphere) {
  // Before: exit 1, "refshape: failed: Plant::SetLinkContactMaterial: link 'tool_sensor' has no
  // collision geometry".
  ScratchDir d("profile_nocollision");
  WriteRobot(d, "", "0.01");
  const CliResult r = RunRefshape({"validate", (d / "scenario.yaml").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("is a valid scenario"), std::string::npos) << r.err;
}

TEST(ProfileCli, ASensorRadiusOtherThanTheUrdfSphereIsExitTwo) {
  // Before: accepted, and the radius silently ignored.
  ScratchDir d("profile_radius");
  WriteRobot(d, "<collision><geometry><sphere radius=\"0.01\"/></geometry></collision>", "0.012");
  const CliResult r = RunRefshape({"validate", (d / "scenario.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(
      r.err,
      "refshape: error: " + (d / "profile.yaml").string() +
          ":9: key 'sensors[0].radius': value '0.012' differs from the collision sphere of link "
          "'tool_sensor' of " +
          (d / "robot.urdf").string() +
          " (radius 0.01 m); allowed: the URDF's radius 0.01 m, or a link without <collision> "
          "(the profile's sphere is then created)\n");
}

TEST(ProfileCli, ASensorLinkWithoutASphereIsExitTwo) {
  ScratchDir d("profile_box");
  WriteRobot(d, "<collision><geometry><box size=\"0.02 0.02 0.02\"/></geometry></collision>",
             "0.01");
  const CliResult r = RunRefshape({"validate", (d / "scenario.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  for (const std::string& s :
       {(d / "profile.yaml").string() + ":9: key 'sensors[0].radius'",
        std::string("link 'tool_sensor'"), std::string("its <collision> is box")})
    EXPECT_NE(r.err.find(s), std::string::npos) << s << " in: " << r.err;
}

}  // namespace
}  // namespace refshape::testing
