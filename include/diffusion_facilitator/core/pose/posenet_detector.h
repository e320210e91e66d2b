// PoseNet as an ImagePoseDetector: preprocessing (RGB in [-1, 1], aspect-preserving fit into the network
// input), the network (PoseNetModel), multi-person decoding and COCO-17 -> BODY_25.
#pragma once

#include <memory>

#include "diffusion_facilitator/core/pose/image_pose_detector.h"
#include "diffusion_facilitator/core/pose/posenet_decoder.h"
#include "diffusion_facilitator/core/pose/posenet_model.h"

namespace diffusion_facilitator {

struct PoseNetDetectorOptions {
  // Network input; each side k * 16 + 1 (checked). Images of another size are fitted in, aspect kept.
  int input_width = 289;
  int input_height = 289;
  PoseNetDecoderOptions decoder;
  // Keypoints scoring below this are reported missing (confidence 0).
  double keypoint_threshold = 0.15;
};

class PoseNetDetector : public ImagePoseDetector {
 public:
  // Throws FormatError (model files) or ConfigError (an input size the network cannot take).
  PoseNetDetector(const ModelFiles& files, const PoseNetDetectorOptions& options);

  std::vector<std::vector<DetectedPose>> detect(const std::vector<cv::Mat>& images) override;
  cv::Size preferredInputSize() const override { return {options_.input_width, options_.input_height}; }
  std::string name() const override { return "posenet"; }

  const PoseNetDetectorOptions& options() const { return options_; }

 private:
  std::unique_ptr<PoseNetModel> model_;
  PoseNetDetectorOptions options_;
};

}  // namespace diffusion_facilitator
