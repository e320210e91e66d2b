// The whole 360-degree frame through the detector at once, for a network that takes any input size
// (MoveNet): the frame is scaled to the network's width less the wrap padding, cropped to a band around
// the horizon (where people sit around a table), and padded at both sides with the columns from across
// the seam, so that a person across the seam is seen whole. One network call per frame instead of one
// per perspective view; the price is the equirectangular distortion away from the horizon.
#pragma once

#include <memory>

#include "diffusion_facilitator/core/pose/image_pose_detector.h"
#include "diffusion_facilitator/core/pose/pose_estimator.h"

namespace diffusion_facilitator {

struct EquirectPoseOptions {
  // Columns of the network input (not of the frame) copied from across the seam onto each side; a person
  // narrower than this at the seam is seen whole on one side.
  int wrap_pad = 32;
  double band_elevation = 0.0;  // radians: the elevation of the band's centre (0: the horizon)
  double min_pose_score = 0.0;  // people scoring less are dropped
  int min_keypoints = 3;        // people with fewer valid keypoints are dropped
};

class EquirectPoseEstimator : public PoseEstimator {
 public:
  // The detector's preferred input size is the network input: width = scaled frame + 2 x wrap_pad, height
  // = the band's rows. Throws ConfigError if the padding leaves no room or the band is empty.
  EquirectPoseEstimator(std::unique_ptr<ImagePoseDetector> detector, const EquirectPoseOptions& options);

  // frame: BGR uint8, 2:1 equirectangular. Throws InputError otherwise. People are untracked (id -1).
  PeopleFrame estimate(const cv::Mat& frame, double stamp) override;

  // The network input of the last frame (for debugging and documentation figures).
  const cv::Mat& lastInput() const { return input_; }

 private:
  std::unique_ptr<ImagePoseDetector> detector_;
  EquirectPoseOptions options_;
  cv::Size input_size_;
  cv::Mat input_;
  std::int64_t frame_count_ = 0;
};

}  // namespace diffusion_facilitator
