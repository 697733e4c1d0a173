#include "plant_test_util.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace refshape::sim::testing {

std::filesystem::path TestDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "refshape_plant_" + std::to_string(::getpid());
  if (info) name += std::string("_") + info->test_suite_name() + "_" + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path WriteFile(const std::string& name, const std::string& text) {
  const auto path = TestDir() / name;
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
  return path;
}

std::vector<Eigen::Isometry3d> ForwardKinematics(const RobotDescription& d,
                                                 const Eigen::Isometry3d& X_WB,
                                                 const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> X(d.links.size(), Eigen::Isometry3d::Identity());
  X[0] = X_WB;
  std::vector<int> dof_of_joint(d.joints.size(), -1);
  const std::vector<int> movable = d.MovableJoints();
  for (std::size_t k = 0; k < movable.size(); ++k) dof_of_joint[movable[k]] = static_cast<int>(k);
  for (std::size_t j = 0; j < d.joints.size(); ++j) {
    const Joint& joint = d.joints[j];
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    const int k = dof_of_joint[j];
    if (joint.type == JointType::kRevolute || joint.type == JointType::kContinuous)
      motion.linear() = Eigen::AngleAxisd(q[k], joint.axis).toRotationMatrix();
    else if (joint.type == JointType::kPrismatic)
      motion.translation() = q[k] * joint.axis;
    X[joint.child_link] = X[joint.parent_link] * joint.X_PJ * motion;
  }
  return X;
}

double AngleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

double DistanceBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

std::string InertialXml(double mass, const std::string& xyz, const std::string& rpy,
                        const std::string& inertia) {
  std::istringstream in(inertia);
  double v[6] = {0, 0, 0, 0, 0, 0};
  for (double& x : v) in >> x;
  std::ostringstream s;
  s.precision(17);
  s << "<inertial><origin xyz=\"" << xyz << "\" rpy=\"" << rpy << "\"/><mass value=\"" << mass
    << "\"/><inertia ixx=\"" << v[0] << "\" ixy=\"" << v[1] << "\" ixz=\"" << v[2] << "\" iyy=\""
    << v[3] << "\" iyz=\"" << v[4] << "\" izz=\"" << v[5] << "\"/></inertial>";
  return s.str();
}

}  // namespace refshape::sim::testing

namespace refshape::sim::testing {

std::string SevenDofArmUrdf() {
  struct L {
    double z, mass;
    const char* axis;
    const char* com;
    const char* inertia;
    const char* collision;
  };
  const L links[7] = {
      {0.1100, 2.303, "0 0 1", "0 0.0233 0.118", "0.0156 0 0 0.0153 0 0.0044",
       "<origin xyz=\"0 0 0.1\"/><geometry><cylinder radius=\"0.07\" length=\"0.2\"/></geometry>"},
      {0.2005, 2.303, "0 -1 0", "0 -0.0327 0.074", "0.0142 0 0 0.0141 0 0.0042",
       "<origin xyz=\"0 0 0.1\"/><geometry><cylinder radius=\"0.07\" length=\"0.2\"/></geometry>"},
      {0.2000, 2.303, "0 0 1", "0 -0.0233 0.118", "0.0156 0 0 0.0153 0 0.0044",
       "<origin xyz=\"0 0 0.1\"/><geometry><cylinder radius=\"0.07\" length=\"0.2\"/></geometry>"},
      {0.2000, 2.303, "0 1 0", "0 0.0327 0.074", "0.0142 0 0 0.0141 0 0.0042",
       "<origin xyz=\"0 0 0.1\"/><geometry><cylinder radius=\"0.07\" length=\"0.2\"/></geometry>"},
      {0.2000, 1.601, "0 0 1", "0 0.0208 0.086", "0.0088 0 0 0.0081 0 0.0036",
       "<origin xyz=\"0 0 0.1\"/><geometry><cylinder radius=\"0.07\" length=\"0.18\"/></geometry>"},
      {0.1900, 1.493, "0 -1 0", "0 -0.0045 -0.003", "0.0025 0 0 0.0025 0 0.0025",
       "<geometry><sphere radius=\"0.08\"/></geometry>"},
      {0.0780, 0.109, "0 0 1", "0 0 -0.016", "5.2e-5 0 0 5.2e-5 0 8.7e-5",
       "<origin xyz=\"0 0 0.025\"/><geometry><cylinder radius=\"0.04\" length=\"0.05\"/></geometry>"},
  };
  std::ostringstream s;
  s.precision(17);
  s << "<robot name=\"arm7\">\n<link name=\"link0\">"
    << InertialXml(1.21, "0 0 0.048", "0 0 0", "0.0263 0 0 0.0281 0 0.0307") << "</link>\n";
  for (int i = 0; i < 7; ++i) {
    const L& l = links[i];
    s << "<link name=\"link" << i + 1 << "\">" << InertialXml(l.mass, l.com, "0 0 0", l.inertia)
      << "<collision>" << l.collision << "</collision></link>\n"
      << "<joint name=\"a" << i + 1 << "\" type=\"revolute\"><parent link=\"link" << i
      << "\"/><child link=\"link" << i + 1 << "\"/><origin xyz=\"0 0 " << l.z << "\"/><axis xyz=\""
      << l.axis << "\"/><limit lower=\"-2.96\" upper=\"2.96\" effort=\"176\" velocity=\"2\"/>"
      << "</joint>\n";
  }
  s << "<link name=\"sensor\">" << InertialXml(0.02, "0 0 0", "0 0 0", "1e-6 0 0 1e-6 0 1e-6")
    << "<collision><geometry><sphere radius=\"0.01\"/></geometry></collision></link>\n"
    << "<joint name=\"sensor_mount\" type=\"fixed\"><parent link=\"link7\"/><child "
       "link=\"sensor\"/><origin xyz=\"0 0 0.07\"/></joint>\n</robot>\n";
  return s.str();
}

Eigen::VectorXd SevenDofDownPosture() {
  Eigen::VectorXd q(7);
  q << 0.0, 0.8, 0.0, -1.6, 0.0, 0.7416, 0.0;  // -0.8 - 1.6 - 0.7416 = -pi about y: tool down
  return q;
}

}  // namespace refshape::sim::testing
