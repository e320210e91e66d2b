// What the rostest checkers share: the robot's joint limits from the parameter server and a joint_states
// message read in the limits' joint order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include "diffusion_facilitator/core/retarget/joint_limits.h"

namespace diffusion_facilitator {
namespace test {

// The URDF the launch file put on robot_description before any node started; throws if it is missing.
inline RobotJointLimits robotLimitsFromParameter(ros::NodeHandle& nh) {
  std::string urdf;
  if (!nh.getParam("robot_description", urdf)) throw std::runtime_error("robot_description is not set");
  return RobotJointLimits::fromUrdfString(urdf);
}

// The same for a checker's main(): false, with the reason on stderr, when the limits cannot be read.
inline bool readRobotLimits(ros::NodeHandle& nh, RobotJointLimits& limits, const char* checker) {
  try {
    limits = robotLimitsFromParameter(nh);
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", checker, e.what());
    return false;
  }
}

// The message's positions in the order of limits.joints(), NaN where the message lacks a joint.
inline std::vector<double> positionsInLimitsOrder(const sensor_msgs::JointState& m, const RobotJointLimits& limits) {
  std::vector<double> out;
  for (const JointLimit& j : limits.joints()) {
    const auto it = std::find(m.name.begin(), m.name.end(), j.name);
    const auto i = static_cast<std::size_t>(it - m.name.begin());
    out.push_back(it == m.name.end() || i >= m.position.size() ? NAN : m.position[i]);
  }
  return out;
}

}  // namespace test
}  // namespace diffusion_facilitator
