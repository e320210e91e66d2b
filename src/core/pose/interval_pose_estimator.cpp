#include "diffusion_facilitator/core/pose/interval_pose_estimator.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"

namespace diffusion_facilitator {

IntervalPoseEstimator::IntervalPoseEstimator(std::unique_ptr<PoseEstimator> detector,
                                             const DetectionIntervalOptions& options)
    : detector_(std::move(detector)), options_(options) {
  if (!detector_) throw ConfigError("interval pose estimator: no detector");
  if (options.every_n_frames < 1) throw ConfigError("detection.every_n_frames must be at least 1");
  if (options.flow_width < 64 || options.flow_width % 2 != 0)
    throw ConfigError("detection.flow_width must be an even number of at least 64 pixels");
  if (options.window < 3 || options.window % 2 == 0)
    throw ConfigError("detection.flow_window must be odd and at least 3");
  if (options.pyramid_levels < 0 || options.pyramid_levels > 6)
    throw ConfigError("detection.flow_pyramid_levels must be within [0, 6]");
  // Wide enough for the window at the coarsest level, so a point at the seam sees the other side.
  pad_ = options.window << options.pyramid_levels;
}

cv::Mat IntervalPoseEstimator::greyCopy(const cv::Mat& frame) const {
  cv::Mat small, grey, padded;
  cv::resize(frame, small, cv::Size(options_.flow_width, options_.flow_width / 2), 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
  cv::copyMakeBorder(grey, padded, 0, 0, pad_, pad_, cv::BORDER_WRAP);
  return padded;
}

PeopleFrame IntervalPoseEstimator::follow(const cv::Mat& grey, const cv::Size& frame_size, double stamp) {
  const double scale = double(options_.flow_width) / frame_size.width;
  std::vector<cv::Point2f> from, to;
  for (const Person& p : previous_.people)
    for (const Keypoint& k : p.keypoints)
      if (k.valid()) from.emplace_back(float(k.x * scale + pad_), float(k.y * scale));
  std::vector<unsigned char> found;
  std::vector<float> error;
  const cv::Size window(options_.window, options_.window);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(grey, pyramid, window, options_.pyramid_levels);
  // Forward, then back again (Kalal et al.'s forward-backward check): a point whose way back does not end
  // where it started was not really followed (an occlusion, a flat or changed scene).
  std::vector<cv::Point2f> back;
  std::vector<unsigned char> found_back;
  std::vector<float> error_back;
  if (!from.empty()) {
    cv::calcOpticalFlowPyrLK(previous_pyramid_, pyramid, from, to, found, error, window, options_.pyramid_levels);
    cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid_, to, back, found_back, error_back, window,
                             options_.pyramid_levels);
  }
  previous_pyramid_ = std::move(pyramid);

  const EquirectGeometry geometry(frame_size.width, frame_size.height);
  PeopleFrame out = previous_;
  out.stamp = stamp;
  std::size_t i = 0;
  for (Person& p : out.people)
    for (Keypoint& k : p.keypoints) {
      if (!k.valid()) continue;
      const std::size_t n = i++;
      const bool followed = found[n] && found_back[n] && error[n] <= options_.max_error &&
                            cv::norm(back[n] - from[n]) <= options_.max_round_trip;
      if (!followed || to[n].y < 0 || to[n].y > grey.rows - 1) {
        k = Keypoint{};
        continue;
      }
      k.x = geometry.wrapX((to[n].x - pad_) / scale);
      k.y = to[n].y / scale;
    }
  // Someone the flow lost entirely is gone until a detection finds them again.
  out.people.erase(
      std::remove_if(out.people.begin(), out.people.end(), [](const Person& p) { return p.validCount() == 0; }),
      out.people.end());
  return out;
}

PeopleFrame IntervalPoseEstimator::estimate(const cv::Mat& frame, double stamp) {
  checkEquirectFrame(frame);
  if (options_.every_n_frames == 1) {
    PeopleFrame out = detector_->estimate(frame, stamp);
    out.frame_index = frame_count_++;
    last_detected_ = true;
    return out;
  }
  const cv::Mat grey = greyCopy(frame);
  const bool same_size = previous_.image_width == frame.cols && previous_.image_height == frame.rows;
  PeopleFrame out;
  if (since_detection_ == 0 || !same_size || previous_pyramid_.empty()) {
    out = detector_->estimate(frame, stamp);
    cv::buildOpticalFlowPyramid(grey, previous_pyramid_, cv::Size(options_.window, options_.window),
                                options_.pyramid_levels);
    last_detected_ = true;
  } else {
    out = follow(grey, frame.size(), stamp);
    last_detected_ = false;
  }
  since_detection_ = (since_detection_ + 1) % options_.every_n_frames;
  out.frame_index = frame_count_++;
  previous_ = out;
  return out;
}

}  // namespace diffusion_facilitator
