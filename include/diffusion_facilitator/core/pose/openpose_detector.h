// OpenPose models the user brings (Caffe .prototxt + .caffemodel, or ONNX; BODY_25 or COCO) run through
// OpenCV dnn, decoded with part affinity fields (openpose_decoder.h).
#pragma once

#include <string>

#include <opencv2/dnn.hpp>

#include "diffusion_facilitator/core/pose/image_pose_detector.h"
#include "diffusion_facilitator/core/pose/openpose_decoder.h"

namespace diffusion_facilitator {

struct OpenPoseDetectorOptions {
  std::string model_path;   // .caffemodel or .onnx
  std::string config_path;  // .prototxt for Caffe; empty for ONNX
  KeypointFormat format = KeypointFormat::kBody25;
  int input_width = 368;  // network input, multiples of 8 (OpenPose's default height is 368)
  int input_height = 368;
  OpenPoseDecoderOptions decoder;
};

class OpenPoseDetector : public ImagePoseDetector {
 public:
  // Throws FormatError naming the file if a model file is missing or OpenCV cannot read it, ConfigError for
  // a bad input size or format.
  explicit OpenPoseDetector(const OpenPoseDetectorOptions& options);

  std::vector<std::vector<DetectedPose>> detect(const std::vector<cv::Mat>& images) override;
  cv::Size preferredInputSize() const override { return {options_.input_width, options_.input_height}; }
  std::string name() const override { return "openpose"; }

 private:
  OpenPoseDetectorOptions options_;
  const OpenPoseLayout& layout_;
  cv::dnn::Net net_;
};

}  // namespace diffusion_facilitator
