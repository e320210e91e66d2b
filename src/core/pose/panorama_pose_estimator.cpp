#include "diffusion_facilitator/core/pose/panorama_pose_estimator.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

PanoramaPoseEstimator::PanoramaPoseEstimator(std::unique_ptr<ImagePoseDetector> detector,
                                             const PanoramaPoseOptions& options)
    : detector_(std::move(detector)), options_(options) {
  if (!detector_) throw ConfigError("panorama pose estimator: no detector");
  const PanoramaViewOptions& v = options.views;
  if (v.count < 1) throw ConfigError("views.count must be at least 1, got " + std::to_string(v.count));
  if (!(v.horizontal_fov > 0.0 && v.horizontal_fov < M_PI))
    throw ConfigError("views.horizontal_fov must be in (0, 180) degrees, got " +
                      std::to_string(v.horizontal_fov * 180.0 / M_PI));
  if (v.horizontal_fov * v.count < 2.0 * M_PI)
    throw ConfigError("views do not cover the full circle: " + std::to_string(v.count) + " views of " +
                      std::to_string(v.horizontal_fov * 180.0 / M_PI) + " degrees leave gaps; raise views.count or " +
                      "views.horizontal_fov_deg (count x fov must be >= 360 degrees, more to overlap)");
  const cv::Size preferred = detector_->preferredInputSize();
  const int width = v.width > 0 ? v.width : preferred.width;
  const int height = v.height > 0 ? v.height : preferred.height;
  for (int i = 0; i < v.count; ++i) {
    PerspectiveViewSpec spec;
    spec.yaw = std::remainder(v.yaw_offset + 2.0 * M_PI * i / v.count, 2.0 * M_PI);
    spec.pitch = v.pitch;
    spec.horizontal_fov = v.horizontal_fov;
    spec.width = width;
    spec.height = height;
    specs_.push_back(spec);
  }
}

void PanoramaPoseEstimator::prepare(const cv::Size& frame_size) {
  if (frame_size == frame_size_) return;
  const EquirectGeometry geometry(frame_size.width, frame_size.height);
  projections_.clear();
  map_x_.assign(specs_.size(), cv::Mat());
  map_y_.assign(specs_.size(), cv::Mat());
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    projections_.emplace_back(geometry, specs_[i]);
    projections_.back().buildRemapMaps(map_x_[i], map_y_[i]);
    // Fixed-point maps make cv::remap about twice as fast, and they are reused for every frame.
    cv::Mat fixed_xy, fixed_frac;
    cv::convertMaps(map_x_[i], map_y_[i], fixed_xy, fixed_frac, CV_16SC2);
    map_x_[i] = fixed_xy;
    map_y_[i] = fixed_frac;
  }
  frame_size_ = frame_size;
}

PeopleFrame PanoramaPoseEstimator::estimate(const cv::Mat& frame, double stamp) {
  checkEquirectFrame(frame);
  prepare(frame.size());
  const EquirectGeometry geometry(frame.cols, frame.rows);

  views_.resize(specs_.size());
  for (std::size_t i = 0; i < specs_.size(); ++i)
    cv::remap(frame, views_[i], map_x_[i], map_y_[i], cv::INTER_LINEAR, cv::BORDER_WRAP);
  const std::vector<std::vector<DetectedPose>> detections = detector_->detect(views_);

  std::vector<ViewPerson> found;
  for (std::size_t v = 0; v < specs_.size(); ++v) {
    const double half_w = specs_[v].width / 2.0, half_h = specs_[v].height / 2.0;
    for (const DetectedPose& d : detections[v]) {
      ViewPerson p;
      p.view = static_cast<int>(v);
      p.score = d.score;
      for (int k = 0; k < 25; ++k) {
        const Keypoint& kp = d.keypoints[k];
        if (!kp.valid()) continue;
        const Eigen::Vector2d xy = projections_[v].viewToFrame(kp.x, kp.y);
        p.keypoints[k] = {xy.x(), xy.y(), kp.confidence};
        const double du = std::abs(kp.x - (specs_[v].width - 1) / 2.0) / half_w;
        const double dv = std::abs(kp.y - (specs_[v].height - 1) / 2.0) / half_h;
        p.centrality[k] = std::clamp(1.0 - std::max(du, dv), 0.0, 1.0) + 1e-3;
      }
      found.push_back(p);
    }
  }

  PeopleFrame out;
  out.frame_index = frame_count_++;
  out.stamp = stamp;
  out.image_width = frame.cols;
  out.image_height = frame.rows;
  for (const MergedPerson& m : mergeViewPeople(geometry, found, options_.merge)) {
    Person person;
    person.keypoints = m.keypoints;
    if (m.score < options_.min_pose_score || person.validCount() < options_.min_keypoints) continue;
    out.people.push_back(person);
  }
  return out;
}

}  // namespace diffusion_facilitator
