#include "diffusion_facilitator/core/pose/posenet_detector.h"

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

PoseNetDetector::PoseNetDetector(const ModelFiles& files, const PoseNetDetectorOptions& options)
    : model_(std::make_unique<PoseNetModel>(files)), options_(options) {
  const int stride = model_->outputStride();
  if (!model_->validInputSide(options.input_width) || !model_->validInputSide(options.input_height))
    throw ConfigError("posenet input size must be k*" + std::to_string(stride) + "+1 on each side (e.g. 257, 321, " +
                      "353, 513), got " + std::to_string(options.input_width) + "x" +
                      std::to_string(options.input_height));
  options_.decoder.output_stride = stride;
}

std::vector<std::vector<DetectedPose>> PoseNetDetector::detect(const std::vector<cv::Mat>& images) {
  checkImageBatch(images, "PoseNet detector");
  std::vector<std::vector<DetectedPose>> result(images.size());
  if (images.empty()) return result;
  const NetworkInputBatch batch = fitBatchToInput(images, {options_.input_width, options_.input_height});
  const PoseNetModel::Outputs out = model_->forward(batch.blob);
  const int h = out.heatmaps.size[2], w = out.heatmaps.size[3];
  const std::size_t plane = static_cast<std::size_t>(h) * w;
  for (std::size_t i = 0; i < images.size(); ++i) {
    PoseNetMaps maps;
    maps.height = h;
    maps.width = w;
    maps.heatmaps = out.heatmaps.ptr<float>() + i * plane * kPoseNetParts;
    maps.offsets = out.offsets.ptr<float>() + i * plane * 2 * kPoseNetParts;
    maps.displacement_fwd = out.displacement_fwd.ptr<float>() + i * plane * 2 * kPoseNetEdges;
    maps.displacement_bwd = out.displacement_bwd.ptr<float>() + i * plane * 2 * kPoseNetEdges;
    for (const PoseNetPose& pose : decodePoseNetPoses(maps, options_.decoder)) {
      result[i].push_back(cocoPoseInImage(pose.keypoints, pose.score, batch, options_.keypoint_threshold));
    }
  }
  return result;
}

}  // namespace diffusion_facilitator
