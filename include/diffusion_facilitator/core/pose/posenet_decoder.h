// Multi-person decoding of PoseNet's outputs (the "greedy part-based" decoder of the PoseNet paper,
// Papandreou et al. 2018): local maxima of the part heatmaps seed poses, strongest first; each seed grows
// a skeleton along a tree of parts with the forward/backward displacement fields and snaps every part with
// the short-range offsets; seeds near a part already claimed are suppressed (non-maximum suppression).
#pragma once

#include <array>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

constexpr int kPoseNetParts = 17;  // COCO-17
constexpr int kPoseNetEdges = 16;  // edges of the part tree (rooted at the nose)

// The tree PoseNet's displacement channels are laid out by: edge e goes from parent to child.
const std::array<std::pair<int, int>, kPoseNetEdges>& poseNetPartTree();

// One image's outputs, channel-major (C x height x width, as one item of an NCHW blob).
struct PoseNetMaps {
  int height = 0;
  int width = 0;
  const float* heatmaps = nullptr;          // 17 channels, logits (the decoder applies the sigmoid)
  const float* offsets = nullptr;           // 34: y of part k in channel k, x in channel k + 17 (pixels)
  const float* displacement_fwd = nullptr;  // 32: y of edge e in channel e, x in e + 16 (pixels)
  const float* displacement_bwd = nullptr;  // 32, same layout, child -> parent
};

struct PoseNetDecoderOptions {
  int output_stride = 16;
  double part_score_threshold = 0.5;  // a seed's minimum heatmap score
  int local_maximum_radius = 1;       // cells
  double nms_radius = 20.0;           // pixels of the network input
  double min_pose_score = 0.25;       // mean part score over the non-suppressed parts
  int max_poses = 10;
  int refine_steps = 2;  // offset refinements when following a displacement
};

struct PoseNetPose {
  std::array<Keypoint, kPoseNetParts> keypoints{};  // COCO-17, pixels of the network input
  double score = 0.0;
};

// Throws InputError for missing channels or a non-positive grid.
std::vector<PoseNetPose> decodePoseNetPoses(const PoseNetMaps& maps, const PoseNetDecoderOptions& options);

}  // namespace diffusion_facilitator
