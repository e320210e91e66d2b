#include "diffusion_facilitator/core/pose/openpose_detector.h"

#include <fstream>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

void requireFile(const std::string& path, const std::string& what) {
  if (path.empty()) throw ConfigError("openpose: " + what + " is not set");
  if (!std::ifstream(path).good()) throw FormatError("openpose: " + what + " '" + path + "' is missing or unreadable");
}

}  // namespace

OpenPoseDetector::OpenPoseDetector(const OpenPoseDetectorOptions& options)
    : options_(options), layout_(openPoseLayout(options.format)) {
  if (options.input_width < 8 || options.input_height < 8 || options.input_width % 8 || options.input_height % 8)
    throw ConfigError("openpose: input size must be positive multiples of 8, got " +
                      std::to_string(options.input_width) + "x" + std::to_string(options.input_height));
  requireFile(options.model_path, "model");
  if (!options.config_path.empty()) requireFile(options.config_path, "config");
  try {
    net_ = cv::dnn::readNet(options.model_path, options.config_path);
  } catch (const cv::Exception& e) {
    throw FormatError("openpose: OpenCV cannot read the model '" + options.model_path + "'" +
                      (options.config_path.empty() ? "" : " with '" + options.config_path + "'") + ": " + e.what());
  }
  if (net_.empty()) throw FormatError("openpose: the model '" + options.model_path + "' has no layers");
}

std::vector<std::vector<DetectedPose>> OpenPoseDetector::detect(const std::vector<cv::Mat>& images) {
  checkImageBatch(images, "OpenPose detector");
  std::vector<std::vector<DetectedPose>> result(images.size());
  if (images.empty()) return result;
  const cv::Size input(options_.input_width, options_.input_height);
  // OpenPose's Caffe models take BGR in [0, 1].
  const cv::Mat blob = cv::dnn::blobFromImages(images, 1.0 / 255.0, input, cv::Scalar(), false, false, CV_32F);
  net_.setInput(blob);
  cv::Mat out = net_.forward();
  if (out.dims != 4 || out.size[0] != static_cast<int>(images.size()) || out.size[1] < layout_.channelCount())
    throw FormatError("openpose: the model '" + options_.model_path + "' outputs " + std::to_string(out.size[1]) +
                      " channels; a " + formatInfo(layout_.format).name + " model has " +
                      std::to_string(layout_.channelCount()) + " (heatmaps, background, PAFs)");
  const int h = out.size[2], w = out.size[3];
  const double scale_x = double(images.front().cols) / input.width;
  const double scale_y = double(images.front().rows) / input.height;
  for (std::size_t i = 0; i < images.size(); ++i) {
    // Upsampled to the input resolution, as OpenPose does, for sub-cell keypoints and PAF sampling.
    std::vector<cv::Mat> maps(layout_.channelCount());
    for (int c = 0; c < layout_.channelCount(); ++c) {
      const cv::Mat channel(h, w, CV_32F, out.ptr<float>(static_cast<int>(i), c));
      cv::resize(channel, maps[c], input, 0, 0, cv::INTER_CUBIC);
    }
    result[i] = decodeOpenPose(maps, layout_, scale_x, scale_y, options_.decoder);
  }
  return result;
}

}  // namespace diffusion_facilitator
