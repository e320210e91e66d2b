#include "diffusion_facilitator/core/retarget/joint_limits.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <urdf_parser/urdf_parser.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

double JointLimit::clamp(double position) const {
  if (continuous) return position;
  return std::min(upper, std::max(lower, position));
}

bool JointLimit::contains(double position, double tolerance) const {
  if (!std::isfinite(position)) return false;
  if (continuous) return true;
  return position >= lower - tolerance && position <= upper + tolerance;
}

RobotJointLimits RobotJointLimits::fromUrdfString(const std::string& urdf_xml, const std::string& source_name) {
  if (urdf_xml.empty()) throw FormatError(source_name + ": the robot description is empty");
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(urdf_xml);
  } catch (const std::exception& e) {
    throw FormatError(source_name + ": not a valid URDF: " + e.what());
  }
  if (!model) throw FormatError(source_name + ": not a valid URDF (urdfdom could not parse it; see its message above)");

  RobotJointLimits out;
  out.robot_name_ = model->getName();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const auto& [name, joint] : model->joints_) {
    if (!joint || joint->mimic) continue;
    JointLimit limit;
    limit.name = name;
    switch (joint->type) {
      case urdf::Joint::FIXED:
        continue;
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
      case urdf::Joint::UNKNOWN:
        throw FormatError(source_name + ": joint '" + name +
                          "' is floating, planar or of unknown type; only revolute, continuous, prismatic and "
                          "fixed joints are supported");
      case urdf::Joint::CONTINUOUS:
        limit.continuous = true;
        limit.lower = -kInf;
        limit.upper = kInf;
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC:
        if (!joint->limits) throw FormatError(source_name + ": joint '" + name + "' has no <limit> element");
        limit.lower = joint->limits->lower;
        limit.upper = joint->limits->upper;
        if (!(limit.lower <= limit.upper))
          throw FormatError(source_name + ": joint '" + name + "' has lower limit above its upper limit");
        break;
    }
    limit.velocity = kInf;
    if (joint->limits && joint->limits->velocity > 0.0) limit.velocity = joint->limits->velocity;
    out.joints_.push_back(limit);
  }
  return out;
}

RobotJointLimits RobotJointLimits::fromUrdfFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FormatError(path + ": URDF file not found or not readable");
  std::stringstream ss;
  ss << in.rdbuf();
  return fromUrdfString(ss.str(), path);
}

std::vector<std::string> RobotJointLimits::jointNames() const {
  std::vector<std::string> names;
  for (const JointLimit& j : joints_) names.push_back(j.name);
  return names;
}

int RobotJointLimits::indexOf(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

const JointLimit& RobotJointLimits::at(const std::string& name) const {
  const int i = indexOf(name);
  if (i < 0) {
    std::string names;
    for (const JointLimit& j : joints_) names += (names.empty() ? "" : ", ") + j.name;
    throw ConfigError("robot '" + robot_name_ + "' has no movable joint '" + name +
                      "'; its movable joints are: " + names);
  }
  return joints_[static_cast<std::size_t>(i)];
}

}  // namespace diffusion_facilitator
