#include "diffusion_facilitator/core/pose/equirect_geometry.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

EquirectGeometry::EquirectGeometry(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw InputError("equirectangular frame size must be positive, got " + std::to_string(width) + "x" +
                     std::to_string(height));
}

SphericalDirection EquirectGeometry::pixelToSpherical(double x, double y) const {
  // Integer coordinates are pixel centres (as in OpenPose output and cv::remap), hence the + 0.5.
  const double u = (wrapX(x) + 0.5) / width_;
  double azimuth = (u - 0.5) * 2.0 * M_PI;
  if (azimuth >= M_PI) azimuth -= 2.0 * M_PI;
  return {azimuth, (0.5 - (y + 0.5) / height_) * M_PI};
}

Eigen::Vector2d EquirectGeometry::sphericalToPixel(const SphericalDirection& d) const {
  const double x = (d.azimuth / (2.0 * M_PI) + 0.5) * width_ - 0.5;
  const double y = (0.5 - d.elevation / M_PI) * height_ - 0.5;
  return {wrapX(x), y};
}

Eigen::Vector3d EquirectGeometry::pixelToDirection(double x, double y) const {
  const SphericalDirection s = pixelToSpherical(x, y);
  const double c = std::cos(s.elevation);
  return {c * std::cos(s.azimuth), -c * std::sin(s.azimuth), std::sin(s.elevation)};
}

Eigen::Vector2d EquirectGeometry::directionToPixel(const Eigen::Vector3d& v) const {
  const double norm = v.norm();
  if (!(norm > 0.0) || !std::isfinite(norm))
    throw InputError("cannot project a zero or non-finite direction onto the equirectangular frame");
  // atan2 of the horizontal part; at the poles the azimuth is arbitrary and atan2(0, 0) = 0 is fine.
  const double azimuth = std::atan2(-v.y(), v.x());
  const double elevation = std::atan2(v.z(), std::hypot(v.x(), v.y()));
  return sphericalToPixel({azimuth, elevation});
}

double EquirectGeometry::wrapX(double x) const {
  double w = std::fmod(x, static_cast<double>(width_));
  if (w < 0.0) w += width_;
  // fmod of a tiny negative number plus W can round to exactly W.
  if (w >= width_) w -= width_;
  return w;
}

double EquirectGeometry::wrappedDx(double from_x, double to_x) const {
  double dx = std::fmod(to_x - from_x, static_cast<double>(width_));
  const double half = width_ / 2.0;
  if (dx > half) dx -= width_;
  if (dx <= -half) dx += width_;
  return dx;
}

Eigen::Vector2d EquirectGeometry::seamAwareDifference(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const {
  return {wrappedDx(from.x(), to.x()), to.y() - from.y()};
}

double EquirectGeometry::seamAwareDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  return seamAwareDifference(a, b).norm();
}

double EquirectGeometry::angularDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const Eigen::Vector3d da = pixelToDirection(a.x(), a.y());
  const Eigen::Vector3d db = pixelToDirection(b.x(), b.y());
  // atan2 of cross and dot stays accurate for tiny and near-pi angles, unlike acos.
  return std::atan2(da.cross(db).norm(), da.dot(db));
}

}  // namespace diffusion_facilitator
