// LoadRobotDescription and FreezeJoints: structure, values, and one io::InputError per broken-URDF class
// (each message must name the file and the offending link or joint).
#include "refshape/sim/urdf_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "plant_test_util.h"
#include "refshape/io/input_error.h"
#include "refshape/io/limits.h"

namespace refshape::sim {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::InertialXml;
using testing::WriteFile;

std::string Robot(const std::string& body) { return "<robot name=\"t\">\n" + body + "</robot>\n"; }

std::string LinkXml(const std::string& name, const std::string& extra = "") {
  return "<link name=\"" + name + "\">" + InertialXml(1.0, "0 0 0", "0 0 0", "0.1 0 0 0.1 0 0.1") +
         extra + "</link>\n";
}

std::string JointXml(const std::string& name, const std::string& type, const std::string& parent,
                     const std::string& child, const std::string& extra = "") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><axis xyz=\"0 0 1\"/>" +
         "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>" + extra + "</joint>\n";
}

// Loads `text` as a file and returns the io::InputError message ("" if it loaded).
std::string LoadError(const std::string& file, const std::string& text) {
  const auto path = WriteFile(file, text);
  try {
    LoadRobotDescription(path);
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string())) << "the message must name the file";
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
    return e.what();
  }
  return "";
}

// Hostile sizes: each ends in one io::InputError line, not a stack overflow, a stall or an
// exhausted memory.
TEST(UrdfLoaderLimits, DeepElementNestingIsRefusedBeforeTheXmlParser) {
  // 300000 nested elements overflowed TinyXML's recursive parser (a segmentation fault) before the
  // depth check; the file is 2 MB, well inside the size limit.
  std::string deep = "<robot name=\"t\">";
  for (int i = 0; i < 300000; ++i) deep += "<a>";
  for (int i = 0; i < 300000; ++i) deep += "</a>";
  deep += "</robot>\n";
  EXPECT_THAT(LoadError("deep.urdf", deep), HasSubstr("nests XML elements more than 64 deep"));
  // Comments, declarations and quoted '>' do not count as nesting.
  EXPECT_EQ(io::limits::XmlNestingDepth("<?xml version=\"1.0\"?><!-- <a><a> --><r a=\"x>y\"><b/><c></c></r>", 64), 2);
}

TEST(UrdfLoaderLimits, TooManyLinksAreRefused) {
  std::string body = LinkXml("l0");
  for (int i = 1; i <= 1001; ++i) {
    std::string link = "l", parent = "l", joint = "j";  // (GCC 12 -Wrestrict misfires on "l" + ...)
    link += std::to_string(i);
    parent += std::to_string(i - 1);
    joint += std::to_string(i);
    body += LinkXml(link);
    body += JointXml(joint, "fixed", parent, link);
  }
  EXPECT_THAT(LoadError("many.urdf", Robot(body)),
              HasSubstr("has 1002 links and 1001 joints; allowed: at most 1000 of each"));
}

TEST(UrdfLoaderLimits, AnOversizeFileOrMeshOrANonFileIsRefused) {
  namespace fs = std::filesystem;
  // Sparse files: the size is checked before anything is read.
  const auto big = WriteFile("big.urdf", "");
  fs::resize_file(big, io::limits::kMaxUrdfBytes + 1);
  try {
    LoadRobotDescription(big);
    ADD_FAILURE() << "an oversize URDF loaded";
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("big.urdf: is 16 MiB"), HasSubstr("at most 16 MiB")));
  }
  const auto huge_mesh = WriteFile("huge.stl", "");
  fs::resize_file(huge_mesh, io::limits::kMaxMeshBytes + 1);
  const std::string mesh = "<collision><geometry><mesh filename=\"huge.stl\"/></geometry></collision>";
  EXPECT_THAT(LoadError("hugemesh.urdf", Robot(LinkXml("root", mesh))),
              AllOf(HasSubstr("link 'root' mesh filename"), HasSubstr("at most 64 MiB")));
  // A device is not a URDF (reading /dev/zero would never end).
  try {
    LoadRobotDescription("/dev/zero");
    ADD_FAILURE() << "/dev/zero loaded";
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/dev/zero: is not a regular file"));
  }
  const std::string dev_mesh = "<collision><geometry><mesh filename=\"/dev/zero\"/></geometry></collision>";
  EXPECT_THAT(LoadError("devmesh.urdf", Robot(LinkXml("root", dev_mesh))),
              HasSubstr("does not name an existing file"));
}

TEST(UrdfLoader, DepthFirstPreOrderWithSiblingsInFileOrder) {
  // urdfdom lists children in joint-name order (a_joint first); the loader keeps the file order,
  // so z_joint's child comes first.
  WriteFile("tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  const std::string mesh = "<collision><geometry><mesh filename=\"tet.obj\" scale=\"0.1 0.1 0.1\"/>"
                           "</geometry></collision>";
  const auto path = WriteFile(
      "tree.urdf",
      Robot(LinkXml("root") + LinkXml("b", mesh) + LinkXml("a") + LinkXml("a_child") +
            JointXml("z_joint", "revolute", "root", "b") +
            JointXml("a_joint", "continuous", "root", "a") +
            JointXml("m_joint", "fixed", "a", "a_child")));
  const RobotDescription d = LoadRobotDescription(path);
  ASSERT_EQ(d.links.size(), 4u);
  EXPECT_EQ(d.links[0].name, "root");
  EXPECT_EQ(d.links[1].name, "b");  // z_joint comes first in the file
  EXPECT_EQ(d.links[2].name, "a");
  EXPECT_EQ(d.links[3].name, "a_child");
  for (std::size_t i = 0; i < d.joints.size(); ++i) {
    EXPECT_EQ(d.joints[i].child_link, static_cast<int>(i) + 1);
    EXPECT_EQ(d.links[i + 1].parent_joint, static_cast<int>(i));
    EXPECT_LT(d.joints[i].parent_link, d.joints[i].child_link);
  }
  EXPECT_EQ(d.joints[1].type, JointType::kContinuous);
  EXPECT_TRUE(std::isinf(d.joints[1].lower) && d.joints[1].lower < 0);
  EXPECT_DOUBLE_EQ(d.joints[0].upper, 1.0);
  EXPECT_DOUBLE_EQ(d.joints[0].effort_limit, 10.0);
  ASSERT_EQ(d.links[1].collisions.size(), 1u);
  EXPECT_EQ(d.links[1].collisions[0].mesh_path, (testing::TestDir() / "tet.obj").string());
  EXPECT_DOUBLE_EQ(d.links[1].collisions[0].mesh_scale.x(), 0.1);
  EXPECT_EQ(d.MovableJoints(), (std::vector<int>{0, 1}));
  EXPECT_EQ(d.LinkIndex("a_child"), 3);
  EXPECT_EQ(d.JointIndex("m_joint"), 2);
  EXPECT_EQ(d.LinkIndex("nope"), -1);
}

TEST(UrdfLoaderErrors, MissingFile) {
  try {
    LoadRobotDescription(testing::TestDir() / "absent.urdf");
    FAIL() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("absent.urdf"), HasSubstr("does not exist")));
  }
}

TEST(UrdfLoaderErrors, UnparsableXmlNamesTheLine) {
  const std::string msg = LoadError("bad.urdf", "<robot name=\"t\">\n<link name=\"a\">\n</robot>\n");
  EXPECT_THAT(msg, HasSubstr("well-formed"));
  EXPECT_THAT(msg, HasSubstr("bad.urdf:"));
}

TEST(UrdfLoaderErrors, UrdfdomRejectionIsQuotedNotPrinted) {
  // A revolute joint without <limit> is invalid URDF; urdfdom's reason goes into the message.
  ::testing::internal::CaptureStderr();
  const std::string msg = LoadError(
      "nolimit.urdf",
      Robot(LinkXml("a") + LinkXml("b") +
            "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>"));
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(msg, AllOf(HasSubstr("not a valid URDF"), HasSubstr("j")));
  EXPECT_EQ(printed, "") << "urdfdom must not print to the console";
}

TEST(UrdfLoaderErrors, MissingParentLink) {
  const std::string msg =
      LoadError("noparent.urdf", Robot(LinkXml("b") + JointXml("j1", "revolute", "ghost", "b")));
  EXPECT_THAT(msg, AllOf(HasSubstr("joint 'j1'"), HasSubstr("ghost"), HasSubstr("noparent.urdf:")));
}

TEST(UrdfLoaderErrors, JointCycleNamesTheJoints) {
  const std::string msg = LoadError(
      "cycle.urdf", Robot(LinkXml("root") + LinkXml("a") + LinkXml("b") +
                          JointXml("ja", "revolute", "root", "a") +
                          JointXml("jb", "revolute", "a", "b") +
                          JointXml("jr", "revolute", "b", "root")));
  EXPECT_THAT(msg, AllOf(HasSubstr("cycle"), HasSubstr("'ja'"), HasSubstr("'jb'"),
                         HasSubstr("'jr'")));
  // A detached cycle (the root exists, two links point at each other).
  const std::string msg2 = LoadError(
      "cycle2.urdf", Robot(LinkXml("root") + LinkXml("a") + LinkXml("b") + LinkXml("c") +
                           JointXml("ja", "revolute", "root", "a") +
                           JointXml("jb", "revolute", "c", "b") +
                           JointXml("jc", "revolute", "b", "c")));
  EXPECT_THAT(msg2, AllOf(HasSubstr("cycle"), HasSubstr("joint 'jb'")));
}

TEST(UrdfLoaderErrors, TwoParents) {
  const std::string msg = LoadError(
      "twoparents.urdf", Robot(LinkXml("root") + LinkXml("a") + LinkXml("b") +
                               JointXml("ja", "revolute", "root", "a") +
                               JointXml("jb", "revolute", "root", "b") +
                               JointXml("jx", "revolute", "a", "b")));
  EXPECT_THAT(msg, AllOf(HasSubstr("link 'b'"), HasSubstr("'jb'"), HasSubstr("'jx'")));
}

TEST(UrdfLoaderErrors, UnknownMeshFile) {
  const std::string msg = LoadError(
      "nomesh.urdf",
      Robot(LinkXml("root") +
            LinkXml("a", "<visual><geometry><mesh filename=\"meshes/missing.stl\"/></geometry>"
                         "</visual>") +
            JointXml("ja", "revolute", "root", "a")));
  EXPECT_THAT(msg, AllOf(HasSubstr("link 'a'"), HasSubstr("meshes/missing.stl"),
                         HasSubstr("does not name an existing file")));
}

TEST(UrdfLoaderErrors, PackageUriIsNotSupported) {
  const std::string msg = LoadError(
      "package.urdf",
      Robot(LinkXml("root") +
            LinkXml("a", "<collision><geometry><mesh filename=\"package://x/m.stl\"/></geometry>"
                         "</collision>") +
            JointXml("ja", "revolute", "root", "a")));
  EXPECT_THAT(msg, AllOf(HasSubstr("link 'a'"), HasSubstr("package://"),
                         HasSubstr("relative to the URDF")));
}

TEST(UrdfLoaderErrors, MovableLinkWithoutInertialOrMass) {
  const std::string msg = LoadError(
      "noinertial.urdf",
      Robot(LinkXml("root") + "<link name=\"a\"/>\n" + JointXml("ja", "prismatic", "root", "a")));
  EXPECT_THAT(msg, AllOf(HasSubstr("link 'a'"), HasSubstr("joint 'ja'"), HasSubstr("<inertial>")));
  const std::string msg0 = LoadError(
      "zeromass.urdf",
      Robot(LinkXml("root") + "<link name=\"a\">" +
            InertialXml(0.0, "0 0 0", "0 0 0", "0.1 0 0 0.1 0 0.1") + "</link>\n" +
            JointXml("ja", "revolute", "root", "a")));
  EXPECT_THAT(msg0, AllOf(HasSubstr("link 'a' mass"), HasSubstr("'ja'"), HasSubstr("> 0")));
  // On a fixed joint a massless frame is fine.
  const auto ok = WriteFile("fixedframe.urdf", Robot(LinkXml("root") + "<link name=\"tool\"/>\n" +
                                                     JointXml("jt", "fixed", "root", "tool")));
  EXPECT_EQ(LoadRobotDescription(ok).links[1].inertial.mass, 0.0);
}

TEST(UrdfLoaderErrors, InertiaNotPositiveDefinite) {
  const std::string msg = LoadError(
      "notpd.urdf", Robot(LinkXml("root") + "<link name=\"a\">" +
                          InertialXml(1.0, "0 0 0", "0 0 0", "0.1 0.2 0 0.1 0 0.1") + "</link>\n" +
                          JointXml("ja", "revolute", "root", "a")));
  EXPECT_THAT(msg, AllOf(HasSubstr("link 'a' inertia"), HasSubstr("positive definite")));
}

TEST(UrdfLoaderErrors, InertiaViolatesTriangleInequality) {
  const std::string msg = LoadError(
      "triangle.urdf", Robot(LinkXml("root") + "<link name=\"a\">" +
                             InertialXml(1.0, "0 0 0", "0 0 0", "0.1 0 0 0.1 0 0.3") + "</link>\n" +
                             JointXml("ja", "revolute", "root", "a")));
  EXPECT_THAT(msg, AllOf(HasSubstr("link 'a' inertia"), HasSubstr("triangle inequality")));
}

TEST(UrdfLoaderErrors, UnsupportedJointTypes) {
  for (const std::string type : {"floating", "planar"}) {
    const std::string msg = LoadError(
        type + ".urdf",
        Robot(LinkXml("root") + LinkXml("a") + JointXml("jf", type, "root", "a")));
    EXPECT_THAT(msg, AllOf(HasSubstr("joint 'jf' type"), HasSubstr(type),
                           HasSubstr("revolute, continuous, prismatic, fixed")));
  }
}

TEST(UrdfLoaderErrors, MimicOfUnknownJoint) {
  const std::string msg = LoadError(
      "mimic.urdf",
      Robot(LinkXml("root") + LinkXml("a") + LinkXml("b") + JointXml("ja", "revolute", "root", "a") +
            JointXml("jb", "revolute", "a", "b", "<mimic joint=\"nobody\" multiplier=\"2\"/>")));
  EXPECT_THAT(msg, AllOf(HasSubstr("joint 'jb' mimic"), HasSubstr("nobody")));
}

class FreezeJointsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto path = WriteFile(
        "freeze.urdf",
        Robot(LinkXml("root") + LinkXml("a") + LinkXml("b") + LinkXml("c") +
              JointXml("ja", "revolute", "root", "a", "<origin xyz=\"0.1 0 0.2\" rpy=\"0.3 0 0\"/>") +
              JointXml("jb", "prismatic", "a", "b") +
              JointXml("jc", "revolute", "b", "c",
                       "<mimic joint=\"ja\" multiplier=\"-0.5\" offset=\"0.1\"/>")));
    d_ = LoadRobotDescription(path);
  }
  RobotDescription d_;
};

TEST_F(FreezeJointsTest, KeepsPosesAndFreezesMimics) {
  const Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  const double qa = 0.7, qb = 0.05;
  const double qc = -0.5 * qa + 0.1;
  const auto before = testing::ForwardKinematics(d_, X_WB, Eigen::Vector3d(qa, qb, qc));
  RobotDescription frozen = d_;
  FreezeJoints(frozen, {{"ja", qa}});
  ASSERT_EQ(frozen.MovableJoints(), (std::vector<int>{1}));  // jc froze with its leader ja
  Eigen::VectorXd q(1);
  q << qb;
  const auto after = testing::ForwardKinematics(frozen, X_WB, q);
  for (std::size_t i = 0; i < before.size(); ++i) {
    EXPECT_LT(testing::DistanceBetween(before[i], after[i]), 1e-15) << i;
    EXPECT_LT(testing::AngleBetween(before[i], after[i]), 1e-15) << i;
  }
  EXPECT_TRUE(frozen.joints[2].mimic_joint.empty());
}

TEST_F(FreezeJointsTest, Errors) {
  auto message = [&](const std::map<std::string, double>& m) -> std::string {
    RobotDescription d = d_;
    try {
      FreezeJoints(d, m);
    } catch (const io::InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_THAT(message({{"nope", 0.0}}),
              AllOf(HasSubstr("freeze.urdf"), HasSubstr("nope"), HasSubstr("ja, jb, jc")));
  EXPECT_THAT(message({{"ja", 1.5}}), AllOf(HasSubstr("joint 'ja'"), HasSubstr("outside")));
  // ja = -1 puts its mimic jc at 0.6: inside; ja = 1 -> jc = -0.4: inside; jc's own limits apply.
  EXPECT_EQ(message({{"ja", -1.0}}), "");
  EXPECT_THAT(message({{"ja", 0.2}, {"jc", 0.5}}),
              AllOf(HasSubstr("joint 'jc'"), HasSubstr("mimic")));
}

TEST_F(FreezeJointsTest, ValuesFromAProfileAreBlamedOnItsLineTheRightWayRound) {
  // Before: the URDF was named, the given and the implied value were swapped, and the hint was to
  // leave mimic joints out (robots/README.md and the shipped profile list them).
  const FreezeSource source{"p.yaml", "frozen_joints", {{"ja", 4}, {"jc", 5}}};
  auto message = [&](const std::map<std::string, double>& m) -> std::string {
    RobotDescription d = d_;
    try {
      FreezeJoints(d, m, &source);
    } catch (const io::InputError& e) {
      return e.what();
    }
    return "";
  };
  // ja = 0.2 implies jc = -0.5 x 0.2 + 0.1 = 0; 0.5 is the value given for jc (line 5).
  EXPECT_EQ(message({{"ja", 0.2}, {"jc", 0.5}}),
            "p.yaml:5: key 'frozen_joints.jc': value '0.5' contradicts its <mimic> of 'ja' in " + d_.source +
                ": jc = -0.5 x ja + 0.1 = 0 at ja = 0.2 (key 'frozen_joints.ja'); allowed: 0, the value its "
                "<mimic> implies (or leave jc out: it then freezes with ja)");
  EXPECT_EQ(message({{"ja", 0.2}, {"jc", 0.0}}), "");  // the implied value, as the shipped profile lists it
  EXPECT_THAT(message({{"ja", 1.5}}), AllOf(HasSubstr("p.yaml:4: key 'frozen_joints.ja': value '1.5' is outside "
                                                      "the limits of joint 'ja' in "),
                                            HasSubstr("; allowed: a finite value in [")));
  EXPECT_THAT(message({{"nope", 0.0}}), AllOf(HasSubstr("p.yaml: key 'frozen_joints.nope': value '0' is not a joint "
                                                        "of the robot in "),
                                              HasSubstr("allowed: a movable joint: ja, jb, jc")));
}

}  // namespace
}  // namespace refshape::sim
