// Turns per-joint targets into positions a robot can follow: low-pass smoothing, the URDF's velocity limit
// and position limits, in that order, so every output is within the limits and every step within the
// velocity limit times the time step. A joint without a target (NaN) holds where it is.
//
// The time step is the shorter of two clocks: the targets' stamps and, where the caller gives it, the wall
// (monotonic) time at which each output is published. Stamps alone are not enough: a backlog or a replay
// faster than real time delivers stamps 0.1 s apart within milliseconds, and a robot that follows each
// output as it arrives would move many times faster than its limit. The wall time alone is not enough
// either: a bag replayed slower than real time must still not move faster than the recording allows.
// The filter reads no clock itself; the caller passes wall time in (tests pass synthetic times).
#pragma once

#include <string>
#include <vector>

#include "diffusion_facilitator/core/retarget/joint_limits.h"

namespace diffusion_facilitator {

struct JointCommandFilterOptions {
  double smoothing_time_constant = 0.08;  // seconds; 0 = none
  double max_step_seconds = 0.1;          // a longer gap counts as this long for the velocity limit
  double velocity_scale = 1.0;            // fraction of the URDF velocity limit used
  // Velocity limit (rad/s, m/s for a prismatic joint) of a joint whose URDF gives none, before
  // velocity_scale: a robot description without limits must not let the robot jump.
  double default_velocity = 1.0;
};

class JointCommandFilter {
 public:
  // Starts every joint at 0 clamped into its limits (the robot's rest pose). Throws ConfigError for
  // invalid options.
  JointCommandFilter(RobotJointLimits limits, const JointCommandFilterOptions& options);

  // targets: one per joint of limits().joints(), NaN = no target. stamp in seconds. The first call only
  // records the stamp (the robot starts at rest); a stamp not after the previous one (a repeated frame,
  // a bag that loops) moves nothing. Throws InputError if targets has the wrong size or an infinite value.
  // This overload limits in stamp time only (offline callers that publish nothing in real time).
  const std::vector<double>& update(double stamp, const std::vector<double>& targets);
  // The same, and wall_time (seconds on a monotonic clock) is when the result is published: smoothing and
  // the velocity limit use dt = min(stamp step, wall step), each capped at max_step_seconds, so a wall
  // time not after the previous one (two actions in the same instant) moves nothing either. NaN = not
  // given: this step is limited in stamp time only and the wall reference is forgotten (the wall limit
  // holds between consecutive updates that both give wall time). Throws InputError for an infinite
  // wall_time.
  const std::vector<double>& update(double stamp, double wall_time, const std::vector<double>& targets);
  // positions() were published again, unchanged, at wall_time (a hold timer republishing between
  // actions): the next update's wall step counts from here, not from the last update. The stamp is not
  // touched, so a republish stamped "now" cannot make the next action's stamp look old. Throws
  // InputError for a non-finite wall_time.
  void notePublished(double wall_time);

  const std::vector<double>& positions() const { return positions_; }
  // The URDF's limits as given (velocity +inf where it gives none; see velocityLimits()).
  const RobotJointLimits& limits() const { return limits_; }
  // The velocity limit enforced on each joint: the URDF's or default_velocity, times velocity_scale.
  const std::vector<double>& velocityLimits() const { return velocity_limits_; }
  // The joints whose URDF gives no velocity limit and that got default_velocity (for a warning).
  const std::vector<std::string>& defaultVelocityJoints() const { return default_velocity_joints_; }
  // Sets positions (clamped) and forgets the last stamp and wall time.
  void reset(const std::vector<double>& positions);

 private:
  RobotJointLimits limits_;
  JointCommandFilterOptions options_;
  std::vector<double> velocity_limits_;
  std::vector<std::string> default_velocity_joints_;
  std::vector<double> positions_;
  bool has_stamp_ = false;
  double last_stamp_ = 0.0;
  bool has_wall_time_ = false;
  double last_wall_time_ = 0.0;
};

}  // namespace diffusion_facilitator
