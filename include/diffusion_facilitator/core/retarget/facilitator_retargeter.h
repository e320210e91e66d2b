// The whole retargeting step a node calls once per facilitator action: predicted 2D pose (current pose +
// the first lookahead_steps predicted deltas) -> measured angles -> gain/offset mapping onto the URDF's
// joints -> smoothing and limits. While the facilitator is lost (no usable keypoints) the robot holds its
// last pose; a single joint whose keypoints are missing holds on its own.
#pragma once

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
  double stamp = 0.0;               // seconds (the observation's stamp)
  int image_width = 0;              // the equirectangular frame the keypoints are in
  int image_height = 0;
  std::vector<int> joints;          // BODY_25 indices
  std::vector<Keypoint> current;    // one per joint; confidence 0 = unknown
  Eigen::MatrixXf dx;               // steps x joints, pixels per step (may have 0 rows: current pose only)
  Eigen::MatrixXf dy;
};

struct RetargetOutput {
  double stamp = 0.0;
  std::vector<double> positions;    // one per RobotJointLimits::joints()
  bool facilitator_seen = false;    // false: every joint held its last position
  int joints_updated = 0;           // how many robot joints got a new target
};

class FacilitatorRetargeter {
 public:
  // Throws ConfigError if an enabled mapping names a joint the URDF does not have as movable.
  FacilitatorRetargeter(const RetargetConfig& config, RobotJointLimits limits);

  // Throws InputError (and changes nothing) for inconsistent sizes, a BODY_25 index out of range, a
  // non-positive image size or a non-finite value.
  RetargetOutput update(const RetargetInput& input);
  // The facilitator is not seen at all at `stamp`: every joint holds.
  RetargetOutput hold(double stamp);

  // current + the first lookahead steps of deltas, as a BODY_25 pose (unpredicted joints missing).
  Body25Pose predictedPose(const RetargetInput& input) const;

  const RobotJointLimits& limits() const { return filter_.limits(); }
  const std::vector<double>& positions() const { return filter_.positions(); }

 private:
  void validate(const RetargetInput& input) const;

  RetargetConfig config_;
  SkeletonMapper mapper_;
  JointCommandFilter filter_;
  int target_index_[kMappedQuantityCount];  // robot joint of each quantity, -1 = disabled
};

}  // namespace diffusion_facilitator
