// How a 2D facilitator skeleton becomes robot joint angles: the geometric constants of the mapping, the
// per-joint gains and offsets, and the smoothing, all read from config/retarget.yaml through ConfigNode.
#pragma once

#include <map>
#include <string>

#include "diffusion_facilitator/core/config/config_node.h"

namespace diffusion_facilitator {

// target = gain * measured + offset; then clamped to the URDF limits.
struct JointMapping {
  std::string robot_joint;  // name in the URDF
  double gain = 1.0;
  double offset = 0.0;  // radians
  bool enabled = true;
};

// The quantities SkeletonMapper measures; each one drives one robot joint.
enum class MappedQuantity {
  kHeadPan,
  kHeadTilt,
  kRightShoulderPitch,
  kRightShoulderRoll,
  kRightElbow,
  kLeftShoulderPitch,
  kLeftShoulderRoll,
  kLeftElbow
};
constexpr int kMappedQuantityCount = 8;
// "head_pan", "head_tilt", "right_shoulder_pitch", ... (the keys under `joints:` in the YAML).
const char* mappedQuantityKey(MappedQuantity quantity);

struct SkeletonGeometry {
  // Keypoints below this confidence count as missing.
  double min_confidence = 0.1;
  // Length of the upper arm seen square-on, in shoulder widths. A shorter projection means the arm points
  // towards or away from the camera, which is read as shoulder pitch.
  double upper_arm_ratio = 0.75;
  // Lateral offset of the nose from the neck, in shoulder widths, when the head is turned 90 degrees.
  double head_yaw_ratio = 0.25;
  // Height of the nose above the neck, in shoulder widths, with the head upright, and its change for a
  // 90-degree nod.
  double head_neutral_height = 0.45;
  double head_pitch_ratio = 0.35;
  // A projected upper arm shorter than this (shoulder widths) gives no usable roll direction: roll holds.
  double min_arm_projection = 0.15;
  // Shoulder widths (pixels) below this are taken as a broken detection.
  double min_shoulder_width_px = 4.0;
};

struct RetargetConfig {
  SkeletonGeometry geometry;
  JointMapping mappings[kMappedQuantityCount];
  // Which predicted step the robot is driven to: 0 = the current (observed) pose, k >= 1 = the pose after
  // k predicted steps (current + sum of the first k deltas).
  int lookahead_steps = 1;
  // First-order low-pass time constant of the commanded angles, seconds; 0 disables smoothing.
  double smoothing_time_constant = 0.08;
  // Longest time step the velocity limit allows for: a gap in the input (a dropped frame, a paused bag)
  // moves the robot no further than this many seconds at full speed.
  double max_step_seconds = 0.1;
  // Scale applied to the URDF's velocity limits (safety margin), in (0, 1].
  double velocity_scale = 1.0;
  // Velocity limit (rad/s) of a joint whose URDF gives none (before velocity_scale): conservative, so that
  // an incomplete robot description slows the robot down rather than letting it jump.
  double default_velocity = 1.0;

  // Reads the `retarget` section of a configuration (the whole file when `node` is its root); absent keys
  // keep the defaults above; unknown keys and invalid values are ConfigErrors naming the key.
  static RetargetConfig fromConfig(const ConfigNode& node);
  // The defaults: the mapping onto urdf/facilitator_robot.urdf.
  static RetargetConfig defaults();
};

}  // namespace diffusion_facilitator
