// Multi-person assembly from OpenPose's outputs (Cao et al., "Realtime Multi-Person 2D Pose Estimation using
// Part Affinity Fields"): peaks of the part heatmaps are candidate keypoints; each limb's candidates are
// connected by the line integral of its part affinity field (PAF), the best connections first, and the
// connections are joined into people.
#pragma once

#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/image_pose_detector.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

// The channel layout of an OpenPose model's output: `parts` heatmaps, one background heatmap, then two PAF
// channels (x, y) per limb.
struct OpenPoseLayout {
  KeypointFormat format;                          // BODY_25 or COCO-18
  int parts = 0;                                  // 25 or 18
  std::vector<std::pair<int, int>> limbs;         // the limbs the network has PAFs for, in assembly order
  std::vector<std::pair<int, int>> paf_channels;  // per limb: (x, y) channel, counted from the first PAF
  int channelCount() const { return parts + 1 + 2 * static_cast<int>(limbs.size()); }
};
const OpenPoseLayout& openPoseLayout(KeypointFormat format);  // throws ConfigError unless BODY_25 / COCO-18

struct OpenPoseDecoderOptions {
  double peak_threshold = 0.1;       // minimum heatmap value of a candidate keypoint
  double paf_threshold = 0.05;       // minimum PAF . limb direction of a sample along a connection
  int paf_samples = 10;              // samples of the line integral
  double min_sample_fraction = 0.8;  // fraction of samples that must pass paf_threshold
  int min_parts = 3;                 // people with fewer keypoints are dropped
  double min_mean_score = 0.2;       // (sum of keypoint scores + connection scores) / keypoints
};

// maps: the layout's channels (CV_32FC1, all of one size: heatmaps, background, PAFs). A point (u, v) of
// the maps is the image point (u * scale_x, v * scale_y). Returns BODY_25 poses in image pixels.
// Throws InputError for a wrong channel count, type or size.
std::vector<DetectedPose> decodeOpenPose(const std::vector<cv::Mat>& maps, const OpenPoseLayout& layout, double scale_x,
                                         double scale_y, const OpenPoseDecoderOptions& options);

}  // namespace diffusion_facilitator
