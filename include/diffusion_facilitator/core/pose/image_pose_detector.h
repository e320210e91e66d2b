// A multi-person pose network for ordinary (perspective) images: what the 360-degree wrapper runs on each
// sub-view. PoseNet and OpenPose implement it; keypoints come back in BODY_25, in the image's pixels.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct DetectedPose {
  Body25Pose keypoints{};
  double score = 0.0;  // the detector's score of the whole pose, in [0, 1]
};

class ImagePoseDetector {
 public:
  virtual ~ImagePoseDetector() = default;
  // images: BGR uint8, all of one size (batched through the network together). Returns, per image, the
  // poses found. Throws InputError for an empty image, another type or mixed sizes.
  virtual std::vector<std::vector<DetectedPose>> detect(const std::vector<cv::Mat>& images) = 0;
  // The image size the network runs at best (views are rendered at this size so nothing is resized).
  virtual cv::Size preferredInputSize() const = 0;
  virtual std::string name() const = 0;
};

// Checks a batch as detect() requires; `who` names the caller in the message.
void checkImageBatch(const std::vector<cv::Mat>& images, const std::string& who);

// A checked batch as a TensorFlow-style network input: each image fitted into `input` with its aspect
// kept (the rest padded with mid-grey at the right and bottom), as an N x 3 x H x W float blob, RGB scaled
// to [-1, 1]. `to_image` maps the input's pixels back to the images'.
struct NetworkInputBatch {
  cv::Mat blob;
  double to_image = 1.0;
  cv::Size image_size;
};
NetworkInputBatch fitBatchToInput(const std::vector<cv::Mat>& images, const cv::Size& input);

// A COCO-17 pose found in the network input as a BODY_25 pose in the image's pixels: a keypoint scoring below
// `keypoint_threshold` or lying outside the image (in the padding) is missing (confidence 0).
DetectedPose cocoPoseInImage(const std::array<Keypoint, 17>& coco17, double score, const NetworkInputBatch& batch,
                             double keypoint_threshold);

}  // namespace diffusion_facilitator
