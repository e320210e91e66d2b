#include "diffusion_facilitator/core/pose/equirect_pose_estimator.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"

namespace diffusion_facilitator {

EquirectPoseEstimator::EquirectPoseEstimator(std::unique_ptr<ImagePoseDetector> detector,
                                             const EquirectPoseOptions& options)
    : detector_(std::move(detector)), options_(options) {
  if (!detector_) throw ConfigError("equirect pose estimator: no detector");
  input_size_ = detector_->preferredInputSize();
  if (options.wrap_pad < 0 || input_size_.width - 2 * options.wrap_pad < 32)
    throw ConfigError("equirect pose estimator: wrap_pad " + std::to_string(options.wrap_pad) +
                      " leaves less than 32 columns of the " + std::to_string(input_size_.width) +
                      "-pixel network input for the frame");
  if (input_size_.height < 1) throw ConfigError("equirect pose estimator: the network input has no rows");
  if (!(std::abs(options.band_elevation) < M_PI / 2))
    throw ConfigError("equirect pose estimator: band elevation must lie within (-90, 90) degrees");
}

PeopleFrame EquirectPoseEstimator::estimate(const cv::Mat& frame, double stamp) {
  checkEquirectFrame(frame);
  const int pad = options_.wrap_pad;
  const int scaled_width = input_size_.width - 2 * pad;
  const double scale = double(scaled_width) / frame.cols;
  // The band: the network's rows at this scale, centred at the band's elevation, inside the frame.
  const int band_rows = std::min(frame.rows, int(std::lround(input_size_.height / scale)));
  const double centre_row = (0.5 - options_.band_elevation / M_PI) * frame.rows;
  const int top = std::clamp(int(std::lround(centre_row - band_rows / 2.0)), 0, frame.rows - band_rows);
  const int scaled_rows = std::min(input_size_.height, int(std::lround(band_rows * scale)));
  // Halving with a Gaussian pyramid before the last, area-averaging step is as well anti-aliased and cheaper
  // than one large area step (2.2 instead of 3.7 ms from 1920 to 416 columns).
  cv::Mat source = frame.rowRange(top, top + band_rows), halved, scaled;
  while (source.cols >= 4 * scaled_width && source.rows >= 4 * scaled_rows) {
    cv::pyrDown(source, halved);
    source = halved;
  }
  cv::resize(source, scaled, cv::Size(scaled_width, scaled_rows), 0, 0, cv::INTER_AREA);
  cv::copyMakeBorder(scaled, input_, 0, input_size_.height - scaled_rows, pad, pad, cv::BORDER_WRAP);
  const std::vector<std::vector<DetectedPose>> detections = detector_->detect({input_});

  const EquirectGeometry geometry(frame.cols, frame.rows);
  const double to_frame_x = double(frame.cols) / scaled_width, to_frame_y = double(band_rows) / scaled_rows;
  PeopleFrame out;
  out.frame_index = frame_count_++;
  out.stamp = stamp;
  out.image_width = frame.cols;
  out.image_height = frame.rows;
  // Every person near the seam is seen twice, once in the padding; the copies' keypoint means lie a
  // frame's width apart (within a few pixels, not exactly), so the weaker of two people closer than half
  // the padding after wrapping is dropped.
  struct Seen {
    const DetectedPose* pose;
    double x, y;  // mean of the valid keypoints, network pixels, x wrapped into [0, scaled_width)
  };
  std::vector<Seen> seen;
  for (const DetectedPose& d : detections.front()) {
    double sum_x = 0.0, sum_y = 0.0;
    int count = 0;
    for (const Keypoint& k : d.keypoints)
      if (k.valid()) {
        sum_x += k.x;
        sum_y += k.y;
        ++count;
      }
    if (count < std::max(1, options_.min_keypoints) || d.score < options_.min_pose_score) continue;
    const double x = sum_x / count - pad;
    seen.push_back({&d, x - std::floor(x / scaled_width) * scaled_width, sum_y / count});
  }
  std::stable_sort(seen.begin(), seen.end(),
                   [](const Seen& a, const Seen& b) { return a.pose->score > b.pose->score; });
  std::vector<Seen> kept;
  for (const Seen& s : seen) {
    bool copy = false;
    for (const Seen& k : kept) {
      const double dx = std::abs(s.x - k.x), wrapped_dx = std::min(dx, scaled_width - dx);
      copy |= std::hypot(wrapped_dx, s.y - k.y) < std::max(1.0, pad / 2.0);
    }
    if (!copy) kept.push_back(s);
  }
  for (const Seen& s : kept) {
    Person person;
    for (std::size_t j = 0; j < s.pose->keypoints.size(); ++j) {
      const Keypoint& k = s.pose->keypoints[j];
      if (!k.valid()) continue;
      person.keypoints[j] = {geometry.wrapX((k.x - pad + 0.5) * to_frame_x - 0.5), top + (k.y + 0.5) * to_frame_y - 0.5,
                             k.confidence};
    }
    out.people.push_back(person);
  }
  return out;
}

}  // namespace diffusion_facilitator
