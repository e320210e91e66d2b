// A TFJS graph model (model.json + its weights file) as an OpenCV dnn network, built layer by layer from the
// JSON topology and the weights manifest (OpenCV 4.6 cannot read TFJS itself). Only the part of the graph
// that computes the requested heads is built: the convolutional trunk (2D and depthwise convolutions with
// their fused bias and ReLU/ReLU6, additions, bilinear upsampling). What a model does around it in
// TensorFlow ops (MoveNet's input scaling and its post-processing) its caller does in C++.
// Weights may be float32 or float16-quantized (dequantized once while loading).
#pragma once

#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

namespace diffusion_facilitator {

// The files of one model as scripts/install-models.sh installs them (shared/REFERENCE.md section 5).
struct ModelFiles {
  std::string topology_path;  // *.json
  std::string weights_path;   // *.bin
  // Expected sha256 of each; empty skips the check (a user's own conversion of another model).
  std::string topology_sha256;
  std::string weights_sha256;
};

// ${DF_MODEL_DIR}, else ${XDG_CACHE_HOME:-$HOME/.cache}/diffusion_facilitator/models.
std::string defaultModelDir();

// Which part of the graph to build.
struct TfjsGraphSpec {
  std::string model_name;  // names the model in error messages ("PoseNet", "MoveNet")
  // The node whose output the network's input replaces; nodes before it are not built. Empty: the graph's
  // input placeholder.
  std::string input_node;
  // One entry per output: a part of the head's node names. The head is the last layer among the layers
  // whose name contains it (the one no other of them reads).
  std::vector<std::string> heads;
};

class TfjsGraphModel {
 public:
  // Verifies the checksums, parses the topology, reads the weights and builds the heads' layers. Throws
  // FormatError naming the file (for a checksum mismatch the expected value and how to reinstall) if
  // anything is missing, corrupt or an operation this builder does not support.
  TfjsGraphModel(const ModelFiles& files, const TfjsGraphSpec& spec);

  // blob: N x C x H x W float, already scaled as the input node expects. Returns the heads, in the spec's
  // order, each N x channels x h x w.
  std::vector<cv::Mat> forward(const cv::Mat& blob);

  // The heads' stride from the input (they must share it).
  int outputStride() const { return output_stride_; }
  // Layers built (convolutions, activations, additions, resizes).
  int layerCount() const { return layer_count_; }

 private:
  cv::dnn::Net net_;
  std::vector<cv::String> output_layers_;
  int output_stride_ = 1;
  int layer_count_ = 0;
};

}  // namespace diffusion_facilitator
