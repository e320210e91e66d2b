// The pose node's engine: finds everyone's BODY_25 keypoints in one equirectangular frame.
// Backends (MoveNet, PoseNet, OpenPose through OpenCV dnn, recorded keypoints) implement this interface.
#pragma once

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

class PoseEstimator {
 public:
  virtual ~PoseEstimator() = default;
  // frame: BGR uint8 equirectangular image. Returns the people found, keypoints in the frame's pixels,
  // image_width/height set. Throws InputError for an empty image or one of the wrong type.
  virtual PeopleFrame estimate(const cv::Mat& frame, double stamp) = 0;
};

// Throws InputError unless `frame` is a non-empty BGR uint8 image twice as wide as high.
void checkEquirectFrame(const cv::Mat& frame);

}  // namespace diffusion_facilitator
