// Hostile meshes as a user meets them: `refshape validate` on a scenario whose robot
// profile points at a URDF that uses the mesh. Each is exit 2 with one stderr line naming the URDF,
// the link and the mesh, in little memory; none crashes the importer.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "cli_test_util.h"
#include "common/hostile_meshes.h"

namespace refshape::testing {
namespace {
namespace fs = std::filesystem;

const fs::path kArm = fs::path(REFSHAPE_SOURCE_DIR) / "robots" / "lwr4plus";

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void Replace(std::string* text, const std::string& from, const std::string& to) {
  const std::size_t at = text->find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text->replace(at, from.size(), to);
}

// The shipped arm + tool (its own meshes, by absolute path) with the collision of `tool_stem`
// replaced by `mesh_file`, its profile, and a scenario using it.
void WriteRobot(const ScratchDir& d, const std::string& mesh_file) {
  std::string urdf = ReadText(kArm / "lwr4plus_tool.urdf");
  for (std::size_t at = 0; (at = urdf.find("filename=\"meshes/", at)) != std::string::npos;)
    urdf.replace(at, 17, "filename=\"" + (kArm / "meshes").string() + "/");
  const std::size_t stem = urdf.find("<link name=\"tool_stem\">");
  ASSERT_NE(stem, std::string::npos);
  const std::size_t begin = urdf.find("<collision>", stem), end = urdf.find("</collision>", stem);
  ASSERT_TRUE(begin != std::string::npos && end != std::string::npos);
  urdf.replace(begin, end - begin,
               "<collision><geometry><mesh filename=\"" + mesh_file + "\"/></geometry>");
  d.Write("robot.urdf", urdf);
  std::string profile = ReadText(kArm / "profile.yaml");
  Replace(&profile, "urdf: lwr4plus_tool.urdf", "urdf: robot.urdf");
  d.Write("profile.yaml", profile);
  d.Write("scenario.yaml", "robot: profile.yaml\nduration: 0.1\n");
}

// `refshape validate` of the scenario, in a forked child so that its max RSS [kB] is its own.
CliResult ValidateMeasured(const fs::path& scenario, long* max_rss_kb) {
  int fd[2];
  EXPECT_EQ(pipe(fd), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const CliResult r = RunRefshape({"validate", scenario.string()});
    rusage u{};
    getrusage(RUSAGE_CHILDREN, &u);  // the largest of the shell and refshape
    const std::string text =
        std::to_string(r.exit_code) + "\n" + std::to_string(u.ru_maxrss) + "\n" + r.err;
    if (write(fd[1], text.data(), text.size()) != static_cast<ssize_t>(text.size())) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;)
    text.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  CliResult r;
  std::istringstream in(text);
  in >> r.exit_code >> *max_rss_kb;
  in.get();
  r.err = text.substr(static_cast<std::size_t>(in.tellg()));
  return r;
}

// Max RSS [kB] of `refshape validate` on the same robot with a well-formed 4-facet stem mesh
// (about 60 MB in the release build; the sanitizer build takes more).
long BaselineRssKb() {
  static const long kb = [] {
    ScratchDir d("mesh_baseline");
    d.Write("good.stl", BinaryStl(4));
    WriteRobot(d, "good.stl");
    long rss = -1;
    const CliResult r = ValidateMeasured(d / "scenario.yaml", &rss);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::cout << "[ measured ] baseline (a good mesh): max RSS " << rss / 1024 << " MB\n";
    return rss;
  }();
  return kb;
}

void ExpectRefusedMesh(const ScratchDir& d, const std::string& mesh, const std::string& must) {
  long rss = -1;
  const CliResult r = ValidateMeasured(d / "scenario.yaml", &rss);
  std::cout << "[ measured ] " << mesh << ": exit " << r.exit_code << ", max RSS " << rss / 1024
            << " MB\n";
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  for (const std::string& s :
       {(d / "robot.urdf").string() + ":", std::string("link 'tool_stem' mesh filename"),
        "value '" + mesh + "'", (d / mesh).string(), must})
    EXPECT_NE(r.err.find(s), std::string::npos) << s << " in: " << r.err;
  // Refusing takes no more than reading the file (at most 64 MiB) on top of the baseline. Before
  // the pre-check the 5000 instances took 893 MB.
  EXPECT_GT(rss, 0);
  EXPECT_LT(rss, BaselineRssKb() + 80 * 1024) << mesh;
}

TEST(MeshCli, DeeplyNestedColladaIsRefusedNotACrash) {
  // Before: exit 139 (a stack overflow in assimp's recursive COLLADA reader).
  ScratchDir d("mesh_deep");
  d.Write("deep.dae", Collada(3, 1, 200000));
  WriteRobot(d, "deep.dae");
  ExpectRefusedMesh(d, "deep.dae", "is COLLADA, which refshape does not read");
}

TEST(MeshCli, HeavilyInstancedColladaIsRefusedBeforeItIsParsed) {
  // Before: a 0.8 MB file of 300 instances of a 16 900-vertex grid took 204 MB before the vertex
  // limit refused it; 5000 instances of a 361-vertex grid (0.4 MB) took 893 MB and were accepted.
  ScratchDir d("mesh_instanced");
  d.Write("inst300.dae", Collada(130, 300, 0));
  WriteRobot(d, "inst300.dae");
  ExpectRefusedMesh(d, "inst300.dae", "is COLLADA");
  d.Write("inst5000.dae", Collada(19, 5000, 0));
  WriteRobot(d, "inst5000.dae");
  ExpectRefusedMesh(d, "inst5000.dae", "is COLLADA");
}

TEST(MeshCli, BinaryStlHeadersThatLieAreRefused) {
  ScratchDir d("mesh_stl");
  // 2^31 + 1 facets declared in 134 bytes (assimp read 2^31 facets from it).
  d.Write("wrap.stl", StlWithWrappingFacetCount());
  WriteRobot(d, "wrap.stl");
  ExpectRefusedMesh(d, "wrap.stl", "is a binary STL whose header declares 2147483649 facets");
  // 10 M facets, and the file really is that long (sparse): refused by its size, never read.
  d.Write("huge.stl", StlHeader(10'000'000));
  fs::resize_file(d / "huge.stl", 84 + 50ull * 10'000'000);
  WriteRobot(d, "huge.stl");
  ExpectRefusedMesh(d, "huge.stl", "is 476.8 MiB");
  // 700 000 facets in 35 MB: under the size limit, over the vertex limit, known from the header.
  d.Write("many.stl", StlHeader(700'000));
  fs::resize_file(d / "many.stl", 84 + 50ull * 700'000);
  WriteRobot(d, "many.stl");
  ExpectRefusedMesh(d, "many.stl", "has 2100000 vertices (3 per facet)");
  // Cut short, with and without "solid" at the start of the header.
  d.Write("cut.stl", TruncatedBinaryStl(1000, 10));
  WriteRobot(d, "cut.stl");
  ExpectRefusedMesh(
      d, "cut.stl",
      "its header declares 1000 facets, which need 50084 bytes, but the file has 584");
  d.Write("cut_solid.stl", TruncatedBinaryStl(1000, 10, "solid exported"));
  WriteRobot(d, "cut_solid.stl");
  ExpectRefusedMesh(d, "cut_solid.stl", "holds NUL bytes");
}

TEST(MeshCli, AnObjWithTooManyVerticesAndAnUnknownFormatAreRefused) {
  ScratchDir d("mesh_obj");
  d.Write("corners.obj", ObjWithCorners(2'000'001));
  WriteRobot(d, "corners.obj");
  ExpectRefusedMesh(d, "corners.obj", "has 2000001 vertices (face corners)");
  d.Write("ply.stl", PlyTriangle());
  WriteRobot(d, "ply.stl");
  ExpectRefusedMesh(d, "ply.stl", "is not an STL: not binary");
  d.Write("part.ply", PlyTriangle());
  WriteRobot(d, "part.ply");
  ExpectRefusedMesh(d, "part.ply",
                    "has the extension '.ply', which is not an accepted mesh format");
}

TEST(MeshCli, WellFormedStlAndObjCollisionMeshesWork) {
  ScratchDir d("mesh_good");
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"tet.obj", ObjTetrahedron()},
                                   {"tet.stl", AsciiStl()},
                                   {"tri.stl", BinaryStl(4)}}) {
    d.Write(name, text);
    WriteRobot(d, name);
    const CliResult r = RunRefshape({"validate", (d / "scenario.yaml").string()});
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
}

}  // namespace
}  // namespace refshape::testing
