#include "diffusion_facilitator/core/pose/image_pose_detector.h"

#include "diffusion_facilitator/core/errors.h"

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

}  // namespace diffusion_facilitator
