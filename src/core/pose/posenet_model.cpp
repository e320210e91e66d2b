#include "diffusion_facilitator/core/pose/posenet_model.h"

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

constexpr char kTopologySha256[] = "a0070d53d9e2b085a9df22be217658f9416df055770a020ee0bef9bfa44ff0d4";
constexpr char kWeightsSha256[] = "15e9a22e499fe09307b077ee9bd37939987a5e20acb1a17506ccdf1cb72cd433";

}  // namespace

ModelFiles defaultPoseNetFiles(const std::string& model_dir) {
  const std::string dir = model_dir.empty() ? defaultModelDir() : model_dir;
  return {dir + "/posenet.json", dir + "/posenet.bin", kTopologySha256, kWeightsSha256};
}

PoseNetModel::PoseNetModel(const ModelFiles& files)
    : graph_(files, {"PoseNet", "", {"heatmap", "offset", "displacement_fwd", "displacement_bwd"}}) {}

PoseNetModel::Outputs PoseNetModel::forward(const cv::Mat& blob) {
  if (blob.dims != 4 || blob.size[1] != 3 || blob.type() != CV_32F)
    throw InputError("PoseNet expects an N x 3 x H x W float blob");
  if (!validInputSide(blob.size[2]) || !validInputSide(blob.size[3]))
    throw InputError("PoseNet input sides must be k*" + std::to_string(outputStride()) + "+1 pixels, got " +
                     std::to_string(blob.size[3]) + "x" + std::to_string(blob.size[2]));
  const std::vector<cv::Mat> outs = graph_.forward(blob);
  return {outs[0], outs[1], outs[2], outs[3]};
}

}  // namespace diffusion_facilitator
