#include "diffusion_facilitator/core/pose/movenet_detector.h"

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

constexpr char kTopologySha256[] = "3c76e18669efc50148b28d0be97db491dc055cb2be292d248ec129031c5aa5de";
constexpr char kWeightsSha256[] = "19828492d4a69c2e08915916c70f4d22c421c3b59152dfa5601834fc54f54118";
// The trunk's total stride: each input side must be a multiple of it for the FPN's upsampled levels to
// line up with the skip connections.
constexpr int kTrunkStride = 32;

// The graph's input scaling (x / 127.5 - 1, in its Cast, Sub, Mul and Sub nodes) is done by
// fitBatchToInput, so the network starts after it; everything after the six heads is decodeMoveNetPoses.
TfjsGraphSpec moveNetSpec() {
  return {"MoveNet",
          "StatefulPartitionedCall/sub_1",
          {"center_0/", "kpt_regress_0/", "kpt_heatmap_0/", "kpt_offset_0/", "box_scale_0/", "box_offset_0/"}};
}

}  // namespace

ModelFiles defaultMoveNetFiles(const std::string& model_dir) {
  const std::string dir = model_dir.empty() ? defaultModelDir() : model_dir;
  return {dir + "/movenet-multipose.json", dir + "/movenet-multipose.bin", kTopologySha256, kWeightsSha256};
}

MoveNetDetector::MoveNetDetector(const ModelFiles& files, const MoveNetDetectorOptions& options) : options_(options) {
  if (options.input_width < kTrunkStride || options.input_height < kTrunkStride ||
      options.input_width % kTrunkStride != 0 || options.input_height % kTrunkStride != 0)
    throw ConfigError("movenet input size must be a multiple of 32 on each side (e.g. 256x256, 576x256), got " +
                      std::to_string(options.input_width) + "x" + std::to_string(options.input_height));
  if (options.decoder.max_poses < 1) throw ConfigError("movenet max_poses must be at least 1");
  model_ = std::make_unique<TfjsGraphModel>(files, moveNetSpec());
}

std::vector<std::vector<DetectedPose>> MoveNetDetector::detect(const std::vector<cv::Mat>& images) {
  checkImageBatch(images, "MoveNet detector");
  std::vector<std::vector<DetectedPose>> result(images.size());
  if (images.empty()) return result;
  const NetworkInputBatch batch = fitBatchToInput(images, {options_.input_width, options_.input_height});
  const std::vector<cv::Mat> heads = model_->forward(batch.blob);
  const int h = heads[0].size[2], w = heads[0].size[3];
  const std::size_t plane = static_cast<std::size_t>(h) * w;
  const auto head = [&](int index, int channels, std::size_t image) {
    if (heads[index].size[1] != channels || heads[index].size[2] != h || heads[index].size[3] != w)
      throw FormatError("MoveNet head " + std::to_string(index) + " has an unexpected shape");
    return heads[index].ptr<float>() + image * plane * channels;
  };
  for (std::size_t i = 0; i < images.size(); ++i) {
    MoveNetMaps maps;
    maps.height = h;
    maps.width = w;
    maps.stride = model_->outputStride();
    maps.centers = head(0, 1, i);
    maps.regress = head(1, 2 * kMoveNetKeypoints, i);
    maps.heatmaps = head(2, kMoveNetKeypoints, i);
    maps.offsets = head(3, 2 * kMoveNetKeypoints, i);
    maps.box_scale = head(4, 2, i);
    maps.box_offset = head(5, 2, i);
    for (const MoveNetPose& pose : decodeMoveNetPoses(maps, options_.decoder)) {
      if (pose.score < options_.min_pose_score) continue;
      result[i].push_back(cocoPoseInImage(pose.keypoints, pose.score, batch, options_.keypoint_threshold));
    }
  }
  return result;
}

}  // namespace diffusion_facilitator
