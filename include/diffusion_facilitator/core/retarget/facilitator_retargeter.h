// The whole retargeting step a node calls once per facilitator action: predicted 2D pose (current pose +
// the first lookahead_steps predicted deltas) -> measured angles -> gain/offset mapping onto the URDF's
// joints -> smoothing and limits. While the facilitator is lost (no usable keypoints) the robot holds its
// last pose; a single joint whose keypoints are missing holds on its own.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/retarget/joint_command_filter.h"
#include "diffusion_facilitator/core/retarget/joint_limits.h"
#include "diffusion_facilitator/core/retarget/retarget_config.h"
#include "diffusion_facilitator/core/retarget/skeleton_mapper.h"

namespace diffusion_facilitator {

// What a FacilitatorAction message carries, without ROS.
struct RetargetInput {
  double stamp = 0.0;  // seconds (the observation's stamp)
  // When the result is published, seconds on a monotonic clock (retarget_node: the action's arrival);
  // NaN = not given (offline): the velocity limit then holds in stamp time only. See JointCommandFilter.
  double wall_time = std::numeric_limits<double>::quiet_NaN();
  int image_width = 0;  // the equirectangular frame the keypoints are in
  int image_height = 0;
  std::vector<int> joints;        // BODY_25 indices
  std::vector<Keypoint> current;  // one per joint; confidence 0 = unknown
  Eigen::MatrixXf dx;             // steps x joints, pixels per step (may have 0 rows: current pose only)
  Eigen::MatrixXf dy;
};

struct RetargetOutput {
  double stamp = 0.0;
  std::vector<double> positions;  // one per RobotJointLimits::joints()
  bool facilitator_seen = false;  // false: every joint held its last position
  int joints_updated = 0;         // how many robot joints got a new target
};

class FacilitatorRetargeter {
 public:
  // Throws ConfigError if an enabled mapping names a joint the URDF does not have as movable.
  FacilitatorRetargeter(const RetargetConfig& config, RobotJointLimits limits);

  // Throws InputError (and changes nothing) for inconsistent sizes, a BODY_25 index out of range, a
  // non-positive image size or a non-finite value (wall_time may be NaN, not infinite).
  RetargetOutput update(const RetargetInput& input);
  // The facilitator is not seen at all at `stamp` (published at wall_time, NaN = not given): every joint
  // holds.
  RetargetOutput hold(double stamp, double wall_time = std::numeric_limits<double>::quiet_NaN());
  // positions() were republished unchanged at wall_time without a new stamp (retarget_node's hold timer):
  // the next update's wall-clock step counts from then. InputError for a non-finite wall_time.
  void notePublished(double wall_time) { filter_.notePublished(wall_time); }

  // current + the first lookahead steps of deltas, as a BODY_25 pose (unpredicted joints missing).
  Body25Pose predictedPose(const RetargetInput& input) const;

  const RobotJointLimits& limits() const { return filter_.limits(); }
  const std::vector<double>& positions() const { return filter_.positions(); }
  // Joints whose URDF gives no velocity limit and that move at most at config.default_velocity.
  const std::vector<std::string>& defaultVelocityJoints() const { return filter_.defaultVelocityJoints(); }

 private:
  void validate(const RetargetInput& input) const;

  RetargetConfig config_;
  SkeletonMapper mapper_;
  JointCommandFilter filter_;
  int target_index_[kMappedQuantityCount];  // robot joint of each quantity, -1 = disabled
};

}  // namespace diffusion_facilitator
