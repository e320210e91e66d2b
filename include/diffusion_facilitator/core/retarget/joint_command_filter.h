// Turns per-joint targets into positions a robot can follow: low-pass smoothing, the URDF's velocity limit
// and position limits, in that order, so every output is within the limits and every step within the
// velocity limit times the time step. A joint without a target (NaN) holds where it is.
#pragma once

#include <vector>

#include "diffusion_facilitator/core/retarget/joint_limits.h"

namespace diffusion_facilitator {

struct JointCommandFilterOptions {
  double smoothing_time_constant = 0.08;  // seconds; 0 = none
  double max_step_seconds = 0.1;          // a longer gap counts as this long for the velocity limit
  double velocity_scale = 1.0;            // fraction of the URDF velocity limit used
};

class JointCommandFilter {
 public:
  // Starts every joint at 0 clamped into its limits (the robot's rest pose). Throws ConfigError for
  // invalid options.
  JointCommandFilter(RobotJointLimits limits, const JointCommandFilterOptions& options);

  // targets: one per joint of limits().joints(), NaN = no target. stamp in seconds. The first call only
  // records the stamp (the robot starts at rest); a stamp not after the previous one (a repeated frame,
  // a bag that loops) moves nothing. Throws InputError if targets has the wrong size or an infinite value.
  const std::vector<double>& update(double stamp, const std::vector<double>& targets);

  const std::vector<double>& positions() const { return positions_; }
  const RobotJointLimits& limits() const { return limits_; }
  // Sets positions (clamped) and forgets the last stamp.
  void reset(const std::vector<double>& positions);

 private:
  RobotJointLimits limits_;
  JointCommandFilterOptions options_;
  std::vector<double> positions_;
  bool has_stamp_ = false;
  double last_stamp_ = 0.0;
};

}  // namespace diffusion_facilitator
