// Geometry of a W x H equirectangular (360 x 180 degree) frame, as the Theta Z1 stitches it.
//
// Conventions (also in the README):
//  - integer pixel coordinates are pixel centres (OpenPose and cv::remap agree on this).
//  - x wraps around with period W; azimuth = ((x + 0.5) / W - 0.5) * 2*pi, so x = (W - 1) / 2 looks
//    straight ahead (azimuth 0) and x = -0.5 == W - 0.5 is the seam behind the camera (azimuth -pi == +pi).
//    Azimuth grows to the right in the image, i.e. clockwise seen from above.
//  - elevation = (0.5 - (y + 0.5) / H) * pi: y = -0.5 is straight up, y = H - 0.5 straight down.
//  - the camera frame follows REP-103: x forward (azimuth 0), y left, z up. A direction at azimuth az and
//    elevation el is (cos el cos az, -cos el sin az, sin el).
#pragma once

#include <Eigen/Core>

namespace diffusion_facilitator {

struct SphericalDirection {
  double azimuth = 0.0;    // radians, in [-pi, pi)
  double elevation = 0.0;  // radians, in [-pi/2, pi/2]
};

class EquirectGeometry {
 public:
  // Throws InputError unless width > 0, height > 0.
  EquirectGeometry(int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }

  SphericalDirection pixelToSpherical(double x, double y) const;
  // x is wrapped into [0, W).
  Eigen::Vector2d sphericalToPixel(const SphericalDirection& direction) const;

  Eigen::Vector3d pixelToDirection(double x, double y) const;  // unit vector in the camera frame
  // Any non-zero vector; throws InputError for the zero vector.
  Eigen::Vector2d directionToPixel(const Eigen::Vector3d& direction) const;
  // Projection of a 3D point given in the camera frame (metres); same as directionToPixel.
  Eigen::Vector2d projectPoint(const Eigen::Vector3d& point_in_camera) const {
    return directionToPixel(point_in_camera);
  }

  // Shortest horizontal difference to - from across the seam, in (-W/2, W/2].
  double wrappedDx(double from_x, double to_x) const;
  // to - from with the seam taken into account.
  Eigen::Vector2d seamAwareDifference(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const;
  double seamAwareDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;
  // Wraps x into [0, W).
  double wrapX(double x) const;
  // Great-circle angle between the viewing directions of two pixels, radians.
  double angularDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

 private:
  int width_;
  int height_;
};

}  // namespace diffusion_facilitator
