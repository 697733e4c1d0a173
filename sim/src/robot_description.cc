#include "refshape/sim/robot_description.h"

namespace refshape::sim {

int RobotDescription::LinkIndex(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == link_name) return static_cast<int>(i);
  return -1;
}

int RobotDescription::JointIndex(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

std::vector<int> RobotDescription::MovableJoints() const {
  std::vector<int> movable;
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].type != JointType::kFixed) movable.push_back(static_cast<int>(i));
  return movable;
}

}  // namespace refshape::sim
