// Poses at the camera's rate from a detector that cannot keep up with it: the network runs on every n-th
// frame, and on the frames between, the last frame's keypoints are carried to the new frame by sparse
// optical flow (pyramidal Lucas-Kanade on a grey, downscaled copy of the frame, wrap-padded at the seam so
// that a point crossing it is followed; each point checked by following it back). A keypoint the flow loses
// is reported missing until the next detection, a person with none left is dropped; people who appear
// between two detections are found at the next one.
#pragma once

#include <memory>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/pose_estimator.h"

namespace diffusion_facilitator {

struct DetectionIntervalOptions {
  int every_n_frames = 2;       // 1: the detector on every frame (no flow)
  int flow_width = 960;         // the grey copy's width (its height half of it)
  int window = 15;              // Lucas-Kanade window side, pixels of the grey copy
  int pyramid_levels = 2;       // above the grey copy itself
  double max_error = 30.0;      // a point whose flow residual (mean absolute grey difference) is larger is lost
  double max_round_trip = 1.0;  // a point followed back that misses its start by more (grey pixels) is lost
};

class IntervalPoseEstimator : public PoseEstimator {
 public:
  // Throws ConfigError for bad options or no detector.
  IntervalPoseEstimator(std::unique_ptr<PoseEstimator> detector, const DetectionIntervalOptions& options);

  // frame: BGR uint8, 2:1 equirectangular (InputError otherwise). frame_index counts every frame given.
  PeopleFrame estimate(const cv::Mat& frame, double stamp) override;

  // Whether the last frame was detected (true) or followed by flow (false).
  bool lastWasDetected() const { return last_detected_; }

 private:
  cv::Mat greyCopy(const cv::Mat& frame) const;
  PeopleFrame follow(const cv::Mat& grey, const cv::Size& frame_size, double stamp);

  std::unique_ptr<PoseEstimator> detector_;
  DetectionIntervalOptions options_;
  std::vector<cv::Mat> previous_pyramid_;
  PeopleFrame previous_;
  int pad_ = 0;
  std::int64_t frame_count_ = 0;
  int since_detection_ = 0;
  bool last_detected_ = false;
};

}  // namespace diffusion_facilitator
