#include "diffusion_facilitator/core/pose/perspective_view.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

PerspectiveView::PerspectiveView(const EquirectGeometry& frame, const PerspectiveViewSpec& spec)
    : frame_(frame), spec_(spec) {
  if (spec.width <= 0 || spec.height <= 0)
    throw InputError("perspective view size must be positive, got " + std::to_string(spec.width) + "x" +
                     std::to_string(spec.height));
  if (!(spec.horizontal_fov > 0.0 && spec.horizontal_fov < M_PI))
    throw InputError("perspective view field of view must be in (0, pi) radians, got " +
                     std::to_string(spec.horizontal_fov));
  focal_ = (spec.width / 2.0) / std::tan(spec.horizontal_fov / 2.0);
  // Optics coordinates: x right, y down, z along the optical axis. At yaw = pitch = 0 they are
  // camera -y, -z and +x; the view is then pitched up by `pitch` (about -y) and turned by `yaw`
  // (azimuth grows clockwise from above, i.e. about -z).
  Eigen::Matrix3d base;
  base.col(0) = Eigen::Vector3d(0, -1, 0);
  base.col(1) = Eigen::Vector3d(0, 0, -1);
  base.col(2) = Eigen::Vector3d(1, 0, 0);
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(-spec.pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(-spec.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  view_to_camera_ = yaw * pitch * base;
}

Eigen::Vector2d PerspectiveView::viewToFrame(double u, double v) const {
  // Pixel centres: pixel (0, 0) covers [0, 1) and its centre 0.5 is where OpenCV's remap samples u = 0;
  // keep the convention of integer coordinates = pixel centres for both images.
  const Eigen::Vector3d ray((u - (spec_.width - 1) / 2.0) / focal_, (v - (spec_.height - 1) / 2.0) / focal_, 1.0);
  return frame_.directionToPixel(view_to_camera_ * ray);
}

std::optional<Eigen::Vector2d> PerspectiveView::frameToView(double x, double y) const {
  const Eigen::Vector3d ray = view_to_camera_.transpose() * frame_.pixelToDirection(x, y);
  if (ray.z() <= 1e-9) return std::nullopt;
  return Eigen::Vector2d(focal_ * ray.x() / ray.z() + (spec_.width - 1) / 2.0,
                         focal_ * ray.y() / ray.z() + (spec_.height - 1) / 2.0);
}

bool PerspectiveView::contains(const Eigen::Vector2d& uv) const {
  return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < spec_.width - 0.5 && uv.y() < spec_.height - 0.5;
}

void PerspectiveView::buildRemapMaps(cv::Mat& map_x, cv::Mat& map_y) const {
  map_x.create(spec_.height, spec_.width, CV_32FC1);
  map_y.create(spec_.height, spec_.width, CV_32FC1);
  for (int v = 0; v < spec_.height; ++v) {
    auto* mx = map_x.ptr<float>(v);
    auto* my = map_y.ptr<float>(v);
    for (int u = 0; u < spec_.width; ++u) {
      const Eigen::Vector2d p = viewToFrame(u, v);
      mx[u] = static_cast<float>(p.x());
      my[u] = static_cast<float>(p.y());
    }
  }
}

cv::Mat PerspectiveView::render(const cv::Mat& frame) const {
  if (frame.cols != frame_.width() || frame.rows != frame_.height())
    throw InputError("perspective view expects a " + std::to_string(frame_.width()) + "x" +
                     std::to_string(frame_.height()) + " frame, got " + std::to_string(frame.cols) + "x" +
                     std::to_string(frame.rows));
  cv::Mat map_x, map_y, view;
  buildRemapMaps(map_x, map_y);
  cv::remap(frame, view, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_WRAP);
  return view;
}

}  // namespace diffusion_facilitator
