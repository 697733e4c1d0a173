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
