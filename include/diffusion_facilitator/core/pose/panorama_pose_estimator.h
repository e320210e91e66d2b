// The 360-degree wrapper: covers the equirectangular frame with perspective sub-views around the horizon,
// runs an ImagePoseDetector on all views in one batch, maps the keypoints back to the frame and merges the
// copies of a person seen by two views, so that a person across the seam comes out as one person.
#pragma once

#include <memory>
#include <vector>

#include "diffusion_facilitator/core/pose/image_pose_detector.h"
#include "diffusion_facilitator/core/pose/perspective_view.h"
#include "diffusion_facilitator/core/pose/pose_estimator.h"
#include "diffusion_facilitator/core/pose/view_merge.h"

namespace diffusion_facilitator {

struct PanoramaViewOptions {
  int count = 6;                   // views evenly spaced in azimuth
  double horizontal_fov = 1.5708;  // radians (90 degrees); count x fov must exceed 2 pi (overlap)
  double pitch = -0.1745;          // radians (-10 degrees: looks slightly down at seated people)
  double yaw_offset = 0.0;         // azimuth of the first view, radians
  int width = 0, height = 0;       // view size in pixels; 0 takes the detector's preferred size
};

struct PanoramaPoseOptions {
  PanoramaViewOptions views;
  ViewMergeOptions merge;
  double min_pose_score = 0.0;  // people scoring less after merging are dropped
  int min_keypoints = 3;        // people with fewer valid keypoints are dropped
};

class PanoramaPoseEstimator : public PoseEstimator {
 public:
  // Throws ConfigError for a view layout that leaves gaps or invalid sizes.
  PanoramaPoseEstimator(std::unique_ptr<ImagePoseDetector> detector, const PanoramaPoseOptions& options);

  // frame: BGR uint8, 2:1 equirectangular. Throws InputError otherwise. People are untracked (id -1).
  PeopleFrame estimate(const cv::Mat& frame, double stamp) override;

  const std::vector<PerspectiveViewSpec>& viewSpecs() const { return specs_; }
  // The views of the last frame (for debugging and documentation figures).
  const std::vector<cv::Mat>& lastViews() const { return views_; }

 private:
  void prepare(const cv::Size& frame_size);

  std::unique_ptr<ImagePoseDetector> detector_;
  PanoramaPoseOptions options_;
  std::vector<PerspectiveViewSpec> specs_;
  cv::Size frame_size_;
  std::vector<PerspectiveView> projections_;
  std::vector<cv::Mat> map_x_, map_y_;  // per view, built once per frame size
  std::vector<cv::Mat> views_;
  std::int64_t frame_count_ = 0;
};

}  // namespace diffusion_facilitator
