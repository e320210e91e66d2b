// The movable joints of a robot and their limits, read from its URDF with urdfdom. retarget_node clamps
// every command to these, so the robot description is the one source of truth for what the robot can do.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace diffusion_facilitator {

struct JointLimit {
  std::string name;
  bool continuous = false;  // no position limits (lower/upper are then -inf/+inf)
  double lower = 0.0;       // radians (metres for prismatic joints)
  double upper = 0.0;
  double velocity = 0.0;  // rad/s; +inf when the URDF gives none (0 in a URDF means "not given")

  // Clamps a position into [lower, upper].
  double clamp(double position) const;
  bool contains(double position, double tolerance = 0.0) const;
};

class RobotJointLimits {
 public:
  // Parses URDF XML text (what robot_description holds). Every revolute, continuous and prismatic joint is
  // movable; fixed and floating/planar joints are not (a floating or planar joint is a FormatError: a
  // facilitator robot has none). Mimic joints are not commanded and are left out. Joints are sorted by
  // name (urdfdom keeps them in a map). Throws FormatError if the text is not a valid URDF, naming
  // `source_name`, or if a revolute/prismatic joint has no <limit> or lower > upper.
  static RobotJointLimits fromUrdfString(const std::string& urdf_xml, const std::string& source_name = "<urdf>");
  // Reads a URDF file; FormatError if it is missing.
  static RobotJointLimits fromUrdfFile(const std::string& path);

  const std::string& robotName() const { return robot_name_; }
  const std::vector<JointLimit>& joints() const { return joints_; }
  std::vector<std::string> jointNames() const;
  // Index of a joint in joints(), or -1.
  int indexOf(const std::string& name) const;
  // The limits of a joint; throws ConfigError listing the movable joints if there is no such joint.
  const JointLimit& at(const std::string& name) const;

 private:
  std::string robot_name_;
  std::vector<JointLimit> joints_;
};

}  // namespace diffusion_facilitator
