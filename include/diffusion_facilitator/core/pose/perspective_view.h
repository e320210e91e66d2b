// A perspective (pinhole) sub-view of an equirectangular frame: what a normal camera looking at a given
// yaw and pitch would see. Pose networks trained on normal photos see people undistorted in such views;
// keypoints found in a view map back to the frame with viewToFrame.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"

namespace diffusion_facilitator {

struct PerspectiveViewSpec {
  double yaw = 0.0;                // azimuth of the view's optical axis, radians (same sense as azimuth)
  double pitch = 0.0;              // elevation of the optical axis, radians (negative looks down)
  double horizontal_fov = 1.5708;  // radians, in (0, pi)
  int width = 640;
  int height = 480;
};

class PerspectiveView {
 public:
  // Throws InputError for a non-positive size or a field of view outside (0, pi).
  PerspectiveView(const EquirectGeometry& frame, const PerspectiveViewSpec& spec);

  const PerspectiveViewSpec& spec() const { return spec_; }
  double focalLength() const { return focal_; }

  // Pixel (u, v) of the view -> pixel of the equirectangular frame.
  Eigen::Vector2d viewToFrame(double u, double v) const;
  // Pixel of the frame -> pixel of the view; empty if the direction is behind the view's image plane.
  // The result can lie outside the view's bounds; check with contains().
  std::optional<Eigen::Vector2d> frameToView(double x, double y) const;
  bool contains(const Eigen::Vector2d& uv) const;

  // Maps for cv::remap (CV_32FC1 each, view-sized) that sample the view from the frame.
  void buildRemapMaps(cv::Mat& map_x, cv::Mat& map_y) const;
  // Samples the view out of a frame of the geometry's size (bilinear, wrapping across the seam).
  // Throws InputError for a frame of another size.
  cv::Mat render(const cv::Mat& frame) const;

 private:
  EquirectGeometry frame_;
  PerspectiveViewSpec spec_;
  double focal_;
  Eigen::Matrix3d view_to_camera_;  // rotates a ray in view optics coordinates into the camera frame
};

}  // namespace diffusion_facilitator
