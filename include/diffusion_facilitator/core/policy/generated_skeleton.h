// The robot's own facilitator pose in closed loop: a BODY_25 skeleton in the camera frame at the robot's
// seat, started at the checkpoint's rest pose and moved by the policy's predicted displacements, one frame
// at a time. Integrating a policy's steps open-ended lets small biases add up; three bounds keep the
// skeleton one a person could have (documented in docs/ros.md, "Closed loop"):
//   - a soft pull toward the rest pose: after each step every joint's offset from rest shrinks by
//     exp(-dt / rest_pull_time_s), so a hand that was raised drifts home within a few time constants unless
//     the policy keeps it up (a person at rest does the same);
//   - every joint stays within its reach of its rest position (the rest pose's reach: where the training
//     facilitator took that joint in 98% of the frames), and the root (the neck; a joint whose parent is
//     absent) also within max_root_offset radians;
//   - every bone of the BODY_25 tree keeps [bone_min_ratio, bone_max_ratio] times its rest length (a 2D
//     view shortens a bone that points at the camera, it never lengthens it much): a child keeps the
//     direction the step gave it from its parent, at a bounded length, and its subtree moves with it.
// Joints the policy does not predict (hips, and any the spec leaves out) move rigidly with their parent.
// Positions are kept as offsets from the seat's column, so the skeleton is whole across the image seam;
// pose() wraps them into the frame.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "diffusion_facilitator/core/policy/rest_pose.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct SkeletonBounds {
  double rest_pull_time_s = 5.0;  // time constant of the pull toward rest; 0 = no pull
  double max_root_offset = 0.10;  // radians
  double bone_min_ratio = 0.5;
  double bone_max_ratio = 1.2;
  // Throws ConfigError for a negative time, a non-positive offset, or ratios outside 0 < min <= 1 <= max.
  void validate() const;
};

class GeneratedSkeleton {
 public:
  // Throws ConfigError for an empty rest pose or invalid bounds.
  GeneratedSkeleton(const RestPose& rest, const EquirectGeometry& frame, double seat_azimuth, double fps,
                    const SkeletonBounds& bounds);

  // One frame: joints[c] moves by (dx[c], dy[c]) pixels, then the bounds apply. Joints the rest pose lacks
  // are ignored. Throws InputError (changing nothing) for sizes that disagree or a non-finite value.
  void step(const std::vector<int>& joints, const Eigen::VectorXf& dx, const Eigen::VectorXf& dy);
  // Back to the rest pose.
  void reset();

  // In pixels of the frame (x wrapped into [0, W)); joints the rest pose lacks are missing.
  Body25Pose pose() const;
  Body25Pose restPose() const;
  const EquirectGeometry& frame() const { return frame_; }

 private:
  Body25Pose toFrame(const std::array<Eigen::Vector2d, 25>& positions) const;

  EquirectGeometry frame_;
  double seat_x_ = 0.0;  // pixel column of the seat direction
  double decay_ = 1.0;   // per-step factor of the pull toward rest
  double max_root_px_ = 0.0;
  SkeletonBounds bounds_;
  std::array<bool, 25> present_{};
  std::array<double, 25> confidence_{};
  std::array<Eigen::Vector2d, 25> rest_{};  // x: pixels from seat_x_ (seam-free), y: image row
  std::array<double, 25> reach_px_{};       // bound of each joint's distance from rest, pixels
  std::array<Eigen::Vector2d, 25> current_{};
};

}  // namespace diffusion_facilitator
