// PoseNet (MobileNetV1, TFJS graph model) as an OpenCV dnn network, built layer by layer from the model's
// JSON topology and its weights manifest (OpenCV 4.6 cannot read TFJS itself). The graph is only 2D
// convolutions, depthwise convolutions, bias and ReLU6, which map one to one onto cv::dnn layers.
#pragma once

#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

namespace diffusion_facilitator {

// The model scripts/install-models.sh installs (shared/REFERENCE.md section 5).
struct PoseNetModelFiles {
  std::string topology_path;  // posenet.json
  std::string weights_path;   // posenet.bin
  // Expected sha256 of each; empty skips the check (a user's own conversion of another PoseNet).
  std::string topology_sha256;
  std::string weights_sha256;
};

// ${DF_MODEL_DIR}, else ${XDG_CACHE_HOME:-$HOME/.cache}/diffusion_facilitator/models.
std::string defaultModelDir();
// posenet.json/.bin in `model_dir` (defaultModelDir() when empty) with the pinned checksums.
PoseNetModelFiles defaultPoseNetFiles(const std::string& model_dir = "");

class PoseNetModel {
 public:
  // Verifies the checksums, parses the topology and reads the weights. Throws FormatError naming the file
  // (and for a checksum mismatch the expected value and how to reinstall) if anything is missing or wrong.
  explicit PoseNetModel(const PoseNetModelFiles& files);

  int outputStride() const { return output_stride_; }
  // An input side is valid if it is k * stride + 1: TensorFlow's SAME padding is then symmetric at every
  // strided layer, which is what cv::dnn's explicit padding can express.
  bool validInputSide(int side) const { return side > output_stride_ && (side - 1) % output_stride_ == 0; }

  // Forward pass of a batch: blob NCHW float, RGB in [-1, 1]. Returns heatmaps (N,17,h,w; logits),
  // offsets (N,34,h,w), displacement_fwd and displacement_bwd (N,32,h,w).
  struct Outputs {
    cv::Mat heatmaps, offsets, displacement_fwd, displacement_bwd;
  };
  Outputs forward(const cv::Mat& blob);

  int layerCount() const { return layer_count_; }

 private:
  cv::dnn::Net net_;
  std::vector<cv::String> output_names_;  // heatmaps, offsets, fwd, bwd
  int output_stride_ = 1;
  int layer_count_ = 0;
};

}  // namespace diffusion_facilitator
