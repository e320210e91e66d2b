// Keypoints extracted offline (a folder of OpenPose `--write_json` files, one per frame) passed through as
// if they were estimated now: for replays of sessions whose keypoints exist already.
#pragma once

#include <string>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/pose_estimator.h"

namespace diffusion_facilitator {

class RecordedPoseEstimator : public PoseEstimator {
 public:
  // Lists the folder's `*_keypoints.json` files (FormatError if the folder is missing or holds none).
  // Frames without a usable image (empty Mat) take image_width x image_height.
  RecordedPoseEstimator(const std::string& folder, KeypointFormat format, int image_width = 1920,
                        int image_height = 960);

  // Returns the next file's people, in order. The frame is only checked (BGR uint8 if not empty) and gives
  // the image size. Throws InputError once every file has been returned, FormatError for a corrupt file.
  PeopleFrame estimate(const cv::Mat& frame, double stamp) override;

  std::size_t size() const { return files_.size(); }
  std::size_t position() const { return next_; }
  void seek(std::size_t index);

 private:
  std::vector<std::string> files_;
  KeypointFormat format_;
  int image_width_, image_height_;
  std::size_t next_ = 0;
};

}  // namespace diffusion_facilitator
