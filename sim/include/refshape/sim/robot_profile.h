// RobotProfile: what the simulator needs to know about a robot beyond its URDF (robots/README.md):
// where its base stands, which joints the embedded controller drives, which hand joints are held
// rigid, which links carry force sensors, which point the Cartesian reference drives, the home
// posture and the controller gains. Any URDF with such a profile works the same way.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "refshape/io/range.h"

namespace refshape::sim {

struct SensorSpec {
  std::string name;   // e.g. "ff"
  std::string link;   // the sensor link (its origin is the dome centre)
  double radius = 0.010;  // radius of the collision sphere centred at the link origin [m]
  int line = 0;           // of this entry in the profile (for messages)

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("name", &name);
    a->Visit("link", &link);
    a->Visit("radius", &radius, io::Range::OpenClosed(0.0, 0.1, "m"));
  }
};

struct RobotProfile {
  std::filesystem::path file;   // the profile itself
  std::filesystem::path urdf;   // resolved against the profile's folder
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  // robot base in the world
  std::vector<std::string> arm_joints;                      // driven by the embedded controller
  std::map<std::string, double> frozen_joints;              // held rigid at these angles [rad]
  std::map<std::string, int> frozen_lines;                  // joint -> line of its value (messages)
  std::vector<SensorSpec> sensors;
  std::string controlled_link;                              // the point the reference drives...
  Eigen::Vector3d controlled_offset = Eigen::Vector3d::Zero();  // ...at this offset in that link [m]
  std::map<std::string, double> home;                       // arm home posture [rad]
  std::map<std::string, int> home_lines;                    // joint -> line of its value (messages)
  std::vector<double> kp;                                   // joint PD gains [N m/rad], per arm joint
  std::vector<double> kd;                                   // [N m s/rad]
};

// Reads and checks a profile through the config archive (strict YAML; io::InputError with file, line, key, value, allowed): also
// that no joint is named twice in arm_joints or in both arm_joints and frozen_joints, that no two
// sensors share a name or a link, and that `home` names exactly the arm joints. Names and values are
// checked against the URDF later, when the robot is built (FreezeJoints with the profile as source).
RobotProfile LoadRobotProfile(const std::filesystem::path& path);

// X from {xyz: [..], rpy: [..]} (URDF convention: fixed-axis roll-pitch-yaw, R = Rz(y) Ry(p) Rx(r)).
Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

}  // namespace refshape::sim
