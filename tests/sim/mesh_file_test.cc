// The mesh pre-check (io::limits::ScanMesh, ReadMeshFile) and the bounded import (ImportMeshFile) that
// the URDF loader, the plant and the renderer share, against hostile meshes: the format is
// decided and the cost bounded before assimp sees a byte, and every refusal is one io::InputError line.
#include "refshape/io/mesh_file.h"

#include <assimp/scene.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <vector>

#include "common/hostile_meshes.h"
#include "plant_test_util.h"
#include "refshape/io/input_error.h"
#include "refshape/io/limits.h"
#include "refshape/sim/plant.h"
#include "refshape/sim/urdf_loader.h"

namespace refshape::sim {
namespace {

using io::limits::kMaxMeshVertices;
using io::limits::MeshFormat;
using io::limits::MeshScan;
using ::testing::AllOf;
using ::testing::HasSubstr;
using namespace refshape::testing;  // the mesh generators
using sim::testing::InertialXml;
using sim::testing::TestDir;
using sim::testing::WriteFile;
namespace fs = std::filesystem;

std::string Scan(const std::string& bytes, const std::string& name, io::limits::MeshScan* scan = nullptr) {
  io::limits::MeshScan unused;
  return io::limits::ScanMesh(bytes, name, scan ? scan : &unused);
}

std::string Repeat(const std::string& s, std::size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (std::size_t i = 0; i < n; ++i) out += s;
  return out;
}

TEST(MeshScan, WellFormedStlAndObjAreAcceptedWithTheirCounts) {
  io::limits::MeshScan s;
  EXPECT_EQ(Scan(BinaryStl(100), "a.stl", &s), "");
  EXPECT_EQ(s.format, MeshFormat::kBinaryStl);
  EXPECT_EQ(s.vertices, 300u);
  EXPECT_EQ(s.faces, 100u);
  // A binary header beginning with "solid" is still binary: the size decides, as in assimp.
  EXPECT_EQ(Scan(BinaryStl(10, "solid exported by a CAD program"), "A.STL", &s), "");
  EXPECT_EQ(s.format, MeshFormat::kBinaryStl);
  EXPECT_EQ(Scan(AsciiStl(2), "b.stl", &s), "");
  EXPECT_EQ(s.format, MeshFormat::kAsciiStl);
  EXPECT_EQ(s.vertices, 24u);
  EXPECT_EQ(s.parts, 2u);
  EXPECT_EQ(Scan(ObjTetrahedron(), "c.obj", &s), "");
  EXPECT_EQ(s.format, MeshFormat::kObj);
  EXPECT_EQ(s.vertices, 12u);
  EXPECT_EQ(s.faces, 4u);
  EXPECT_EQ(Scan("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2//1 -1/1\n", "d.obj", &s),
            "");
  EXPECT_EQ(s.vertices, 3u);
}

TEST(MeshScan, EveryShippedMeshIsAcceptedAsTheBinaryStlItIs) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(REFSHAPE_SOURCE_DIR) / "robots")) {
    if (e.path().extension() != ".stl") continue;
    std::string bytes;
    io::limits::MeshScan s;
    EXPECT_EQ(io::limits::ReadMeshFile(e.path(), &bytes, &s), "") << e.path();
    EXPECT_EQ(s.format, MeshFormat::kBinaryStl) << e.path();
    EXPECT_EQ(s.vertices, 3 * (fs::file_size(e.path()) - 84) / 50) << e.path();
    ++n;
  }
  EXPECT_GE(n, 20);
}

TEST(MeshScan, BinaryStlHeadersThatLieAreRefusedFromTheHeader) {
  // 2^31 + 1 facets in 134 bytes: in 32 bits 84 + 50 n wraps around to 134, so assimp read it as
  // binary and ran 2^31 facets past the end of the file.
  EXPECT_EQ(
      Scan(StlWithWrappingFacetCount(), "lie.stl"),
      "is a binary STL whose header declares 2147483649 facets (107374182534 bytes), but the file "
      "has 134 bytes");
  EXPECT_THAT(
      Scan(TruncatedBinaryStl(100, 50), "cut.stl"),
      HasSubstr("is not an STL: not binary (its header declares 100 facets, which need 5084 bytes, "
                "but the file has 2584) and not ASCII"));
  // A cut file whose header begins with "solid" would have gone to assimp's ASCII reader.
  EXPECT_THAT(Scan(TruncatedBinaryStl(100, 50, "solid part"), "cut.stl"),
              AllOf(HasSubstr("holds NUL bytes"), HasSubstr("100 facets, which need 5084 bytes")));
  EXPECT_EQ(Scan(BinaryStl(0), "empty.stl"), "is a binary STL without facets");
  // Over the vertex limit: known from the header (the file is all zeros but its size is right).
  const std::uint32_t facets = io::limits::kMaxMeshVertices / 3 + 1;
  std::string big = StlHeader(facets);
  big.resize(84 + 50 * static_cast<std::size_t>(facets), '\0');
  EXPECT_EQ(Scan(big, "big.stl"), "has 2000001 vertices (3 per facet)");
}

TEST(MeshScan, AsciiStlCountsBoundWhatAssimpAllocates) {
  io::limits::MeshScan s;
  // A keyword glued to a number still counts (assimp's cursor stops right after the number).
  EXPECT_EQ(Scan("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0vertex 1 0 0vertex 0 1 0\n"
                 "endloop\nendfacet\nendsolid x\n",
                 "glued.stl", &s),
            "");
  EXPECT_EQ(s.vertices, 3u);
  EXPECT_EQ(s.parts, 1u);
  EXPECT_EQ(
      Scan("solid x\n" + Repeat("facet ", io::limits::kMaxMeshVertices / 3 + 1) + "vertex 0 0 0\n", "f.stl"),
      "has 2000001 vertices (3 per facet)");
  EXPECT_EQ(Scan("solid x\n" + Repeat("vertex ", io::limits::kMaxMeshVertices + 1) + "facet\n", "v.stl"),
            "has 2000001 vertices (3 per facet)");
  EXPECT_EQ(Scan(AsciiStl(1001), "parts.stl"),
            "has 1001 parts (STL solids; OBJ o, g, usemtl, mtllib)");
  EXPECT_EQ(Scan("solid nothing\nendsolid nothing\n", "none.stl"), "is ASCII STL without facets");
}

TEST(MeshScan, ObjCountsAndCornersAreStrict) {
  EXPECT_EQ(Scan(ObjWithCorners(io::limits::kMaxMeshVertices + 1), "corners.obj"),
            "has 2000001 vertices (face corners)");
  EXPECT_EQ(Scan(Repeat("v 0 0 0\n", io::limits::kMaxMeshVertices + 1) + "f 1 2 3\n", "v.obj"),
            "has 2000001 vertex positions ('v')");
  EXPECT_EQ(Scan(Repeat("vn 0 0 1\n", io::limits::kMaxMeshVertices + 1) + "f 1 2 3\n", "vn.obj"),
            "has 2000001 normals ('vn')");
  EXPECT_EQ(Scan(ObjTetrahedron() + Repeat("p 1\n", io::limits::kMaxMeshFaces), "faces.obj"),
            "has 666670 faces");
  EXPECT_EQ(Scan(Repeat("o part\n", 1001) + ObjTetrahedron(), "parts.obj"),
            "has 1001 parts (STL solids; OBJ o, g, usemtl, mtllib)");
  // A line continuation: assimp's search for the next line end could run past its buffer.
  EXPECT_EQ(Scan("v 0 0 0\\\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "cont.obj"),
            "line 1: ends in '\\' (a line continuation), which is not accepted");
  // Leading zeros, '+' and overflowing indices made assimp store more than one corner per token.
  EXPECT_THAT(Scan(ObjTetrahedron() + "f 01 2 3\n", "zero.obj"),
              HasSubstr("line 10: face corner '01' is not"));
  EXPECT_THAT(Scan(ObjTetrahedron() + "f +1 2 3\n", "plus.obj"), HasSubstr("face corner '+1'"));
  EXPECT_THAT(Scan(ObjTetrahedron() + "f 1 2 12345678901\n", "long.obj"),
              HasSubstr("face corner '12345678901'"));
  EXPECT_THAT(Scan(ObjTetrahedron() + "f 1/2/3/4 2 3\n", "four.obj"),
              HasSubstr("face corner '1/2/3/4'"));
  EXPECT_EQ(Scan("v 0 0 0\n" + std::string(1, '\0') + "\n", "nul.obj"),
            "holds a NUL byte (line 2), so it is not OBJ text");
  EXPECT_EQ(Scan("# nothing\nv 0 0 0\n", "none.obj"), "is OBJ without faces ('f')");
  // Comments, blank lines, groups and a CRLF file are fine.
  io::limits::MeshScan s;
  EXPECT_EQ(
      Scan("# c\r\n\r\ng a\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3 # face\r\n", "crlf.obj", &s),
      "");
  EXPECT_EQ(s.vertices, 3u);
}

TEST(MeshScan, OnlyStlAndObjAreAccepted) {
  EXPECT_THAT(Scan(Collada(3, 1, 0), "m.dae"),
              HasSubstr("is COLLADA, which refshape does not read"));
  EXPECT_THAT(Scan(PlyTriangle(), "m.ply"),
              HasSubstr("has the extension '.ply', which is not an accepted"));
  EXPECT_EQ(Scan(PlyTriangle(), "mesh"), "has no file extension, so its format is unknown");
  // An unknown format renamed .stl is neither STL (assimp would have tried every importer on it).
  EXPECT_THAT(Scan(PlyTriangle(), "renamed.stl"),
              HasSubstr("is not an STL: not binary (its header declares"));
  EXPECT_THAT(Scan("ply\n", "short.stl"),
              HasSubstr("it is shorter than the 84-byte header of a binary STL"));
  EXPECT_EQ(Scan(Collada(3, 1, 0), "renamed.obj"), "is OBJ without faces ('f')");
}

// --- The URDF loader, the plant and the renderer use the same check --------------------------

std::string MeshRobot(const std::string& mesh, bool visual = false) {
  const std::string tag = visual ? "visual" : "collision";
  return "<robot name=\"t\"><link name=\"root\">" +
         InertialXml(1.0, "0 0 0", "0 0 0", "0.1 0 0 0.1 0 0.1") + "<" + tag +
         "><geometry><mesh filename=\"" + mesh + "\"/></geometry></" + tag + "></link></robot>\n";
}

std::string MeshLoadError(const std::string& urdf_name, const std::string& mesh, bool visual = false) {
  const fs::path urdf = WriteFile(urdf_name, MeshRobot(mesh, visual));
  try {
    LoadRobotDescription(urdf);
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_THAT(
        m,
        AllOf(HasSubstr(urdf.string() + ":1: link 'root' mesh filename: value '" + mesh + "'"),
              HasSubstr((TestDir() / mesh).string()), HasSubstr("allowed: a binary or ASCII STL")));
    return m;
  }
  ADD_FAILURE() << mesh << " loaded";
  return "";
}

TEST(MeshImport, EachHostileMeshIsOneInputErrorNamingTheUrdfLinkAndMesh) {
  WriteFile("deep.dae", Collada(3, 1, 200000));
  EXPECT_THAT(MeshLoadError("deep.urdf", "deep.dae"), HasSubstr("is COLLADA"));
  WriteFile("instanced.dae", Collada(19, 5000, 0));
  EXPECT_THAT(MeshLoadError("instanced.urdf", "instanced.dae"), HasSubstr("is COLLADA"));
  WriteFile("lie.stl", StlWithWrappingFacetCount());
  EXPECT_THAT(MeshLoadError("lie.urdf", "lie.stl"), HasSubstr("header declares 2147483649 facets"));
  WriteFile("cut.stl", TruncatedBinaryStl(100, 50, "solid cut"));
  EXPECT_THAT(MeshLoadError("cut.urdf", "cut.stl"), HasSubstr("holds NUL bytes"));
  WriteFile("corners.obj", ObjWithCorners(io::limits::kMaxMeshVertices + 1));
  EXPECT_THAT(MeshLoadError("corners.urdf", "corners.obj"),
              HasSubstr("has 2000001 vertices (face corners)"));
  WriteFile("renamed.stl", PlyTriangle());
  EXPECT_THAT(MeshLoadError("renamed.urdf", "renamed.stl"), HasSubstr("is not an STL"));
  // A visual mesh is checked when the robot is loaded too (not only when a video is rendered).
  EXPECT_THAT(MeshLoadError("visual.urdf", "lie.stl", /*visual=*/true), HasSubstr("header declares"));
  // Sparse: a consistent header of 10 M facets (500 MB) is refused by its size, before reading.
  std::string header = StlHeader(10'000'000);
  const fs::path huge = WriteFile("huge.stl", header);
  fs::resize_file(huge, 84 + 50ull * 10'000'000);
  EXPECT_THAT(MeshLoadError("huge.urdf", "huge.stl"), HasSubstr("is 476.8 MiB"));
}

TEST(MeshImport, ThePlantReadsOnlyWhatItChecked) {
  // The mesh is replaced after the robot was loaded: the plant checks it again, from the bytes it
  // hands to assimp, and refuses it naming the URDF, the link and the mesh.
  const fs::path mesh = WriteFile("swapped.stl", AsciiStl());
  const fs::path urdf = WriteFile("swapped.urdf", MeshRobot("swapped.stl"));
  const RobotDescription d = LoadRobotDescription(urdf);
  EXPECT_NO_THROW(Plant(d, Eigen::Isometry3d::Identity()));
  WriteFile("swapped.stl", StlWithWrappingFacetCount());
  try {
    Plant plant(d, Eigen::Isometry3d::Identity());
    ADD_FAILURE() << "the swapped mesh was imported";
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(urdf.string() + ": link 'root' mesh: value '" +
                                          mesh.string() + "'"),
                                HasSubstr("header declares 2147483649 facets")));
  }
}

TEST(MeshImport, AssimpOpensNoOtherFile) {
  // An OBJ naming a material library that would never end: the importer sees only the mesh itself.
  const fs::path obj = WriteFile("mtl.obj", "mtllib /dev/zero\nusemtl x\n" + ObjTetrahedron());
  unsigned meshes = 0, vertices = 0;
  io::ImportMeshFile(obj, 0, {}, "", [&](const aiScene& scene) {
    meshes = scene.mNumMeshes;
    for (unsigned i = 0; i < scene.mNumMeshes; ++i) vertices += scene.mMeshes[i]->mNumVertices;
  });
  EXPECT_EQ(meshes, 1u);
  EXPECT_EQ(vertices, 12u);
  // Without a location the message is at the mesh itself.
  const fs::path lie = WriteFile("lie2.stl", StlWithWrappingFacetCount());
  try {
    io::ImportMeshFile(lie, 0, {}, "", [](const aiScene&) { ADD_FAILURE() << "imported"; });
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(lie.string() + ": is a binary STL whose header declares"));
  }
}

// Max RSS [kB] of a forked child running `body`, minus what it had when it started.
long ChildPeakGrowthKb(const std::function<void()>& body) {
  int fd[2];
  if (pipe(fd) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    try {
      body();
    } catch (...) {
    }
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    const long growth = after.ru_maxrss - before.ru_maxrss;
    if (write(fd[1], &growth, sizeof growth) != sizeof growth) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  long growth = -1;
  if (read(fd[0], &growth, sizeof growth) != sizeof growth) growth = -1;
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "the child crashed: status " << status;
  return growth;
}

TEST(MeshImport, RefusingAHostileMeshTakesLittleMemory) {
  // Before the pre-check, loading these into a plant took 893 MB (the 5000 instances, accepted) and
  // crashed (the deep nesting, a stack overflow; a crash fails this test through the child's
  // status). The measurement itself: a child that touches 100 MB shows it.
  const long control = ChildPeakGrowthKb([] {
    std::vector<char> block(100u << 20);
    for (std::size_t i = 0; i < block.size(); i += 4096) block[i] = 1;
    std::printf("%d", block[block.size() / 2] + block.back());
  });
  EXPECT_GT(control, 90 * 1024);
  WriteFile("instanced.dae", Collada(19, 5000, 0));
  WriteFile("deep.dae", Collada(3, 1, 200000));
  WriteFile("lie.stl", StlWithWrappingFacetCount());
  for (const char* mesh : {"instanced.dae", "deep.dae", "lie.stl"}) {
    const fs::path urdf = WriteFile(std::string("rss_") + mesh + ".urdf", MeshRobot(mesh));
    const long kb = ChildPeakGrowthKb(
        [&] { Plant plant(LoadRobotDescription(urdf), Eigen::Isometry3d::Identity()); });
    std::cout << "[ measured ] " << mesh << ": max RSS growth " << kb << " kB\n";
    EXPECT_GE(kb, 0) << mesh;
    EXPECT_LT(kb, 50 * 1024) << mesh;
  }
}

}  // namespace
}  // namespace refshape::sim
