#include "diffusion_facilitator/core/pose/recorded_pose_estimator.h"

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/openpose_json.h"

namespace diffusion_facilitator {

RecordedPoseEstimator::RecordedPoseEstimator(const std::string& folder, KeypointFormat format, int image_width,
                                             int image_height)
    : files_(listOpenPoseJsonFiles(folder)), format_(format), image_width_(image_width), image_height_(image_height) {
  if (files_.empty()) throw FormatError("recorded keypoints: no *_keypoints.json files in '" + folder + "'");
  if (format != KeypointFormat::kBody25 && format != KeypointFormat::kCoco18)
    throw ConfigError("recorded keypoints: OpenPose JSON holds BODY_25 or COCO-18, got " + formatInfo(format).name);
}

void RecordedPoseEstimator::seek(std::size_t index) {
  if (index > files_.size())
    throw InputError("recorded keypoints: cannot seek to " + std::to_string(index) + " of " +
                     std::to_string(files_.size()) + " files");
  next_ = index;
}

PeopleFrame RecordedPoseEstimator::estimate(const cv::Mat& frame, double stamp) {
  if (!frame.empty() && frame.type() != CV_8UC3)
    throw InputError("recorded keypoints: the frame must be 8-bit BGR (CV_8UC3), got type " +
                     std::to_string(frame.type()));
  if (next_ >= files_.size())
    throw InputError("recorded keypoints: all " + std::to_string(files_.size()) +
                     " keypoint files have been used; the video has more frames than the keypoint folder");
  PeopleFrame out = readOpenPoseJsonFile(files_[next_], format_);
  out.frame_index = static_cast<std::int64_t>(next_++);
  out.stamp = stamp;
  if (!frame.empty()) {
    out.image_width = frame.cols;
    out.image_height = frame.rows;
  } else if (out.image_width <= 0 || out.image_height <= 0) {
    out.image_width = image_width_;
    out.image_height = image_height_;
  }
  return out;
}

}  // namespace diffusion_facilitator
