// Multi-person decoding of MoveNet MultiPose's output heads, in C++ what the TFJS graph does after its
// heads (a CenterNet-style decoder, read off the graph's post-processing nodes): person centres are the
// local maxima of the centre heatmap (5 x 5 window), strongest first; each centre regresses all 17
// keypoints; each keypoint is then snapped to the best keypoint-heatmap cell inside the person's box,
// weighted by a Gaussian around the regressed position, and refined by the keypoint offsets.
#pragma once

#include <array>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

constexpr int kMoveNetKeypoints = 17;  // COCO-17

// One image's heads, channel-major (C x height x width, as one item of an NCHW blob), in cells.
struct MoveNetMaps {
  int height = 0;
  int width = 0;
  int stride = 4;                     // input pixels per cell
  const float* centers = nullptr;     // 1 channel, logits
  const float* regress = nullptr;     // 34: keypoint k's dy from the centre in channel 2k, dx in 2k + 1
  const float* heatmaps = nullptr;    // 17, logits
  const float* offsets = nullptr;     // 34: dy of keypoint k in channel 2k, dx in 2k + 1
  const float* box_scale = nullptr;   // 2: box height, width
  const float* box_offset = nullptr;  // 2: box centre's dy, dx from the person centre
};

struct MoveNetDecoderOptions {
  int max_poses = 6;  // the graph's top-k; more is allowed (a group of six plus passers-by)
};

struct MoveNetPose {
  std::array<Keypoint, kMoveNetKeypoints> keypoints{};  // COCO-17, pixels of the network input
  double score = 0.0;  // centre score x mean score of the keypoints above the graph's floor
};

// Throws InputError for a missing head or a non-positive grid.
std::vector<MoveNetPose> decodeMoveNetPoses(const MoveNetMaps& maps, const MoveNetDecoderOptions& options);

}  // namespace diffusion_facilitator
