#include "refshape/sim/robot_profile.h"

#include <algorithm>

#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/yaml_archive.h"
#include "refshape/io/yaml_reader.h"

namespace refshape::sim {

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

namespace {

// The profile file as the config archive reads it (robots/README.md "Profile schema"); the checks
// across keys, with the lines they name, follow in LoadRobotProfile.
constexpr std::string_view kProfileAngleMap = "{joint_name: angle_rad, ...}";

struct ProfileBasePose {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("xyz", &xyz, io::Range::Closed(-100, 100, "m"));
    a->Visit("rpy", &rpy, io::Range::Closed(-7, 7, "rad"));
  }
};

struct ProfileControlledPoint {
  std::string link;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("link", &link);
    a->Visit("offset", &offset, io::Range::Closed(-2, 2, "m"));
  }
};

struct ProfileGains {
  std::vector<double> kp, kd;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("kp", &kp, io::Range::Positive("N*m/rad"));
    a->Visit("kd", &kd, io::Range::Positive("N*m*s/rad"));
  }
};

struct ProfileDocument {
  std::string urdf;
  ProfileBasePose base_pose;
  std::vector<std::string> arm_joints;
  std::map<std::string, double> frozen_joints;
  std::vector<SensorSpec> sensors;
  ProfileControlledPoint controlled_point;
  std::map<std::string, double> home;
  ProfileGains controller;
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit("urdf", &urdf);
    a->Visit("base_pose", &base_pose);
    a->Visit("arm_joints", &arm_joints, io::ListRule{1, "[joint_a, joint_b, ...]", "a joint name"});
    a->Visit("frozen_joints", &frozen_joints, io::Range::Closed(-10.0, 10.0, "rad"), kProfileAngleMap);
    a->Visit("sensors", &sensors, io::ListRule{1, "[{name: ff, link: ff_sensor, radius: 0.01}, ...]"});
    a->Visit("controlled_point", &controlled_point);
    a->Visit("home", &home, io::Range::Closed(-10.0, 10.0, "rad"), kProfileAngleMap);
    a->Visit("controller", &controller);
  }
};

// joint -> line of its value in the mapping at `key`.
std::map<std::string, int> ProfileValueLines(io::YamlMap& root, const std::string& key) {
  std::map<std::string, int> lines;
  const YAML::Node node = root.Raw(key);
  if (node.IsDefined() && node.IsMap())
    for (auto it = node.begin(); it != node.end(); ++it) lines[io::NodeText(it->first)] = io::NodeLine(it->second);
  return lines;
}

}  // namespace

RobotProfile LoadRobotProfile(const std::filesystem::path& path) {
  ProfileDocument doc;
  io::YamlMap map = io::LoadYamlConfig(path, {}, &doc);
  RobotProfile p;
  p.file = path;
  if (doc.urdf.empty())
    throw io::InputError({path.string(), 0}, "key 'urdf' is missing; allowed: a URDF path relative to the profile");
  p.urdf = path.parent_path() / doc.urdf;
  p.X_WB = PoseFromXyzRpy(doc.base_pose.xyz, doc.base_pose.rpy);

  p.arm_joints = doc.arm_joints;
  for (std::size_t i = 0; i < p.arm_joints.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (p.arm_joints[i] == p.arm_joints[k])
        throw io::InputError(map.Where("arm_joints"), "key 'arm_joints[" + std::to_string(i) + "]'", p.arm_joints[i],
                             "names the same joint as arm_joints[" + std::to_string(k) + "]",
                             "each arm joint once");
  p.frozen_joints = doc.frozen_joints;
  p.frozen_lines = ProfileValueLines(map, "frozen_joints");
  for (const auto& [name, q] : p.frozen_joints)
    if (std::find(p.arm_joints.begin(), p.arm_joints.end(), name) != p.arm_joints.end())
      throw io::InputError({path.string(), p.frozen_lines[name]}, "key 'frozen_joints." + name + "'",
                           io::NumberText(q), "names an arm joint (arm_joints, line " +
                               std::to_string(map.LineOf("arm_joints")) + ")",
                           "a joint that the controller does not drive: each movable joint is in "
                           "arm_joints or in frozen_joints, not both");

  const YAML::Node sensors = map.Raw("sensors");
  for (std::size_t i = 0; i < doc.sensors.size(); ++i) {
    SensorSpec spec = doc.sensors[i];
    spec.line = io::NodeLine(sensors[i]);
    if (spec.name.empty() || spec.link.empty())
      throw io::InputError({path.string(), spec.line},
                           "key 'sensors[" + std::to_string(i) + "]' lacks " +
                               (spec.name.empty() && spec.link.empty() ? "'name' and 'link'"
                                : spec.name.empty()                    ? "'name'"
                                                                       : "'link'") +
                               "; allowed: {name: NAME, link: LINK, radius: R} with both a name and a link");
    for (std::size_t k = 0; k < p.sensors.size(); ++k) {
      const SensorSpec& other = p.sensors[k];
      const std::string earlier = "sensors[" + std::to_string(k) + "] (line " + std::to_string(other.line) + ")";
      if (other.name == spec.name)
        throw io::InputError({path.string(), spec.line}, "key 'sensors[" + std::to_string(i) + "].name'",
                             spec.name, "is also the name of " + earlier,
                             "a name of its own for each sensor (it names the sensor's columns and metrics)");
      if (other.link == spec.link)
        throw io::InputError({path.string(), spec.line}, "key 'sensors[" + std::to_string(i) + "].link'",
                             spec.link, "is also the link of " + earlier,
                             "one sensor per link (a link's contact forces would be counted twice)");
    }
    p.sensors.push_back(spec);
  }

  p.controlled_link = doc.controlled_point.link;
  p.controlled_offset = doc.controlled_point.offset;
  if (p.controlled_link.empty())
    throw io::InputError({path.string(), 0}, "key 'controlled_point.link' is missing; allowed: a link name");

  p.home = doc.home;
  p.home_lines = ProfileValueLines(map, "home");
  for (const auto& [name, q] : p.home)
    if (std::find(p.arm_joints.begin(), p.arm_joints.end(), name) == p.arm_joints.end()) {
      std::string arm;
      for (const std::string& j : p.arm_joints) arm += (arm.empty() ? "" : ", ") + j;
      const bool frozen = p.frozen_joints.count(name) != 0;
      throw io::InputError({path.string(), p.home_lines[name]}, "key 'home." + name + "'", io::NumberText(q),
                           frozen ? "names a frozen joint (frozen_joints holds its angle)"
                                  : "is not an arm joint",
                           "exactly the arm_joints: " + arm);
    }
  for (const std::string& j : p.arm_joints)
    if (!p.home.count(j))
      throw io::InputError({path.string(), map.LineOf("home")},
                       "key 'home." + j + "' is missing; allowed: a home angle [rad] for every arm joint");

  const std::size_t n = p.arm_joints.size();
  p.kp = doc.controller.kp;
  p.kd = doc.controller.kd;
  if (p.kp.size() != n || p.kd.size() != n)
    throw io::InputError({path.string(), map.LineOf("controller")},
                     "key 'controller': kp and kd need " + std::to_string(n) +
                         " values each (one per arm joint), got " + std::to_string(p.kp.size()) +
                         " and " + std::to_string(p.kd.size()));
  return p;
}

}  // namespace refshape::sim
