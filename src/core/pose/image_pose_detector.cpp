#include "diffusion_facilitator/core/pose/image_pose_detector.h"

#include <algorithm>
#include <cmath>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

void checkImageBatch(const std::vector<cv::Mat>& images, const std::string& who) {
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Mat& image = images[i];
    if (image.empty()) throw InputError(who + ": image " + std::to_string(i) + " is empty");
    if (image.type() != CV_8UC3)
      throw InputError(who + ": image " + std::to_string(i) + " must be 8-bit BGR (CV_8UC3), got type " +
                       std::to_string(image.type()) + " with " + std::to_string(image.channels()) + " channels");
    if (image.size() != images.front().size())
      throw InputError(who + ": all images of a batch must have one size; image 0 is " +
                       std::to_string(images.front().cols) + "x" + std::to_string(images.front().rows) + ", image " +
                       std::to_string(i) + " is " + std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
}

NetworkInputBatch fitBatchToInput(const std::vector<cv::Mat>& images, const cv::Size& input) {
  NetworkInputBatch batch;
  if (images.empty()) return batch;
  const cv::Size size = images.front().size();
  batch.image_size = size;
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
    // Mid-grey is 0 after scaling.
    cv::copyMakeBorder(resized, fitted[i], 0, input.height - resized.rows, 0, input.width - resized.cols,
                       cv::BORDER_CONSTANT, cv::Scalar(127.5, 127.5, 127.5));
  }
  batch.to_image = size == input ? 1.0 : 1.0 / scale;
  batch.blob = cv::dnn::blobFromImages(fitted, 1.0 / 127.5, cv::Size(), cv::Scalar(127.5, 127.5, 127.5),
                                       /*swapRB=*/true, /*crop=*/false, CV_32F);
  return batch;
}

DetectedPose cocoPoseInImage(const std::array<Keypoint, 17>& coco17, double score, const NetworkInputBatch& batch,
                             double keypoint_threshold) {
  std::vector<Keypoint> coco;
  coco.reserve(coco17.size());
  for (Keypoint k : coco17) {
    k.x *= batch.to_image;
    k.y *= batch.to_image;
    const bool outside =
        k.x < -0.5 || k.y < -0.5 || k.x > batch.image_size.width - 0.5 || k.y > batch.image_size.height - 0.5;
    coco.push_back(k.confidence < keypoint_threshold || outside ? Keypoint{} : k);
  }
  DetectedPose detected;
  detected.keypoints = toBody25(KeypointFormat::kCoco17, coco);
  detected.score = score;
  return detected;
}

}  // namespace diffusion_facilitator
