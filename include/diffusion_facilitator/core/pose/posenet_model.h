// PoseNet (MobileNetV1 0.75, stride 16, TFJS graph model) as an OpenCV dnn network (tfjs_graph_model.h):
// its graph is only 2D convolutions, depthwise convolutions, bias and ReLU6.
#pragma once

#include <memory>
#include <string>

#include "diffusion_facilitator/core/pose/tfjs_graph_model.h"

namespace diffusion_facilitator {

// posenet.json/.bin in `model_dir` (defaultModelDir() when empty) with the pinned checksums.
ModelFiles defaultPoseNetFiles(const std::string& model_dir = "");

class PoseNetModel {
 public:
  // Verifies the checksums, parses the topology and reads the weights. Throws FormatError naming the file
  // (and for a checksum mismatch the expected value and how to reinstall) if anything is missing or wrong.
  explicit PoseNetModel(const ModelFiles& files);

  int outputStride() const { return graph_.outputStride(); }
  // An input side is valid if it is k * stride + 1: TensorFlow's SAME padding is then symmetric at every
  // strided layer, so the output cells sit where the decoder expects them (cell i at i * stride).
  bool validInputSide(int side) const { return side > outputStride() && (side - 1) % outputStride() == 0; }

  // Forward pass of a batch: blob NCHW float, RGB in [-1, 1]. Returns heatmaps (N,17,h,w; logits),
  // offsets (N,34,h,w), displacement_fwd and displacement_bwd (N,32,h,w).
  struct Outputs {
    cv::Mat heatmaps, offsets, displacement_fwd, displacement_bwd;
  };
  Outputs forward(const cv::Mat& blob);

  int layerCount() const { return graph_.layerCount(); }

 private:
  TfjsGraphModel graph_;
};

}  // namespace diffusion_facilitator
