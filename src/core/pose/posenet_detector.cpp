#include "diffusion_facilitator/core/pose/posenet_detector.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

PoseNetDetector::PoseNetDetector(const PoseNetModelFiles& files, const PoseNetDetectorOptions& options)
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
  const cv::Size input(options_.input_width, options_.input_height);
  const cv::Size size = images.front().size();
  // Fit the image into the input keeping its aspect; the rest is padded with mid-grey (0 after scaling).
  const double scale = std::min(double(input.width) / size.width, double(input.height) / size.height);
  std::vector<cv::Mat> fitted(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (size == input) {
      fitted[i] = images[i];
      continue;
    }
    cv::Mat resized;
    cv::resize(
        images[i], resized,
        cv::Size(std::max(1, int(std::lround(size.width * scale))), std::max(1, int(std::lround(size.height * scale)))),
        0, 0, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::copyMakeBorder(resized, fitted[i], 0, input.height - resized.rows, 0, input.width - resized.cols,
                       cv::BORDER_CONSTANT, cv::Scalar(127.5, 127.5, 127.5));
  }
  const double back = size == input ? 1.0 : 1.0 / scale;
  const cv::Mat blob = cv::dnn::blobFromImages(fitted, 1.0 / 127.5, cv::Size(), cv::Scalar(127.5, 127.5, 127.5),
                                               /*swapRB=*/true, /*crop=*/false, CV_32F);
  const PoseNetModel::Outputs out = model_->forward(blob);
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
      std::vector<Keypoint> coco(pose.keypoints.begin(), pose.keypoints.end());
      for (Keypoint& k : coco) {
        k.x *= back;
        k.y *= back;
        // Outside the real image (in the padding) or too weak: missing.
        if (k.confidence < options_.keypoint_threshold || k.x < -0.5 || k.y < -0.5 || k.x > size.width - 0.5 ||
            k.y > size.height - 0.5)
          k = Keypoint{};
      }
      DetectedPose detected;
      detected.keypoints = toBody25(KeypointFormat::kCoco17, coco);
      detected.score = pose.score;
      result[i].push_back(detected);
    }
  }
  return result;
}

}  // namespace diffusion_facilitator
