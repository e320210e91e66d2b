// The facilitator's typical pose relative to their seat, taken from the training data: where a generated
// facilitator starts, and what it is pulled back to, when a robot takes the facilitator's seat
// (closed_loop_rollout.h). Stored in the checkpoint, so a node needs nothing but the checkpoint.
//
// Angles, not pixels, so that it serves any frame size: per BODY_25 joint the azimuth offset from the seat
// direction and the elevation (both radians, EquirectGeometry's convention), and the joint's typical
// estimator confidence (the keypoints conditioning reads confidences, so a generated person should carry
// the ones the policy saw). A joint the training facilitator showed in fewer than half of the frames is not
// part of the rest pose (confidence 0): the generated facilitator has no such joint either. Each joint also
// has a reach: how far (radians, in the image) the training facilitator took it from its rest position in
// all but the widest 2% of frames, the bound of where a generated facilitator may take it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct RestPose {
  std::array<double, 25> azimuth{};     // radians from the seat direction (positive: to the right in the image)
  std::array<double, 25> elevation{};   // radians
  std::array<double, 25> confidence{};  // 0: not part of the rest pose
  std::array<double, 25> reach{};       // radians from the rest position (98th percentile); +inf: unbounded
  int frames = 0;                       // how many frames it was estimated from (0: none, an empty pose)

  bool empty() const;
  bool has(int joint) const { return confidence[static_cast<std::size_t>(joint)] > 0.0; }
  // The pose in pixels of `frame` with the seat at `seat_azimuth` (radians); x is wrapped into [0, W).
  Body25Pose toPixels(const EquirectGeometry& frame, double seat_azimuth) const;

  YAML::Node toYaml() const;  // joint names as keys: [azimuth, elevation, confidence, reach]
  // Throws FormatError naming `source` for a malformed record, an unknown joint name or a non-finite value.
  static RestPose fromYaml(const YAML::Node& node, const std::string& source);
};

// The rest pose of one person seen in `poses` (pixels of `frame`, e.g. the training facilitator's every
// frame): the seat direction is the circular mean of the neck's azimuth (of the person's centre where the
// neck is missing), and each joint's offsets and confidence are medians over the frames in which it has at
// least `min_confidence`; its reach is the 98th percentile of its distance from that rest position. Throws
// InputError when no pose has a usable keypoint.
RestPose estimateRestPose(const std::vector<Body25Pose>& poses, const EquirectGeometry& frame, double min_confidence);

}  // namespace diffusion_facilitator
