#include "diffusion_facilitator/core/pose/pose_plot.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

cv::Scalar bgr(int joint) {
  const auto& c = body25Colors()[static_cast<std::size_t>(joint)];
  return cv::Scalar(c[2], c[1], c[0]);
}

}  // namespace

cv::Mat plotPeople(const PeopleFrame& frame, const PosePlotOptions& options) {
  if (options.size <= 0) throw InputError("plot size must be positive");
  cv::Mat image(options.size, options.size, CV_8UC3, cv::Scalar(255, 255, 255));
  drawPeople(image, frame, options);
  return image;
}

void drawPeople(cv::Mat& image, const PeopleFrame& frame, const PosePlotOptions& options) {
  if (frame.image_width <= 0 || frame.image_height <= 0)
    throw InputError("cannot plot people of a frame with no size (" + std::to_string(frame.image_width) + "x" +
                     std::to_string(frame.image_height) + ")");
  if (image.empty() || image.type() != CV_8UC3) throw InputError("people are drawn onto a BGR image");
  const EquirectGeometry geometry(frame.image_width, frame.image_height);
  const double sx = static_cast<double>(image.cols) / frame.image_width;
  const double sy = static_cast<double>(image.rows) / frame.image_height;
  // Sub-pixel drawing: 4 fractional bits keep thin limbs in place at 128x128.
  constexpr int kShift = 4;
  const double scale = 1 << kShift;
  auto toPoint = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(x * sx * scale)), static_cast<int>(std::lround(y * sy * scale)));
  };
  auto usable = [&](const Keypoint& k) { return k.valid() && k.confidence >= options.min_confidence; };

  for (const Person& person : frame.people) {
    for (const LimbPair& limb : body25DrawnLimbs()) {
      const Keypoint& a = person.keypoints[static_cast<std::size_t>(limb.first)];
      const Keypoint& b = person.keypoints[static_cast<std::size_t>(limb.second)];
      if (!usable(a) || !usable(b)) continue;
      // OpenPose colours a limb by its second joint.
      const cv::Scalar colour = bgr(limb.second);
      const double dx = geometry.wrappedDx(a.x, b.x);
      const double bx = a.x + dx;  // b as seen from a, possibly outside [0, W)
      cv::line(image, toPoint(a.x, a.y), toPoint(bx, b.y), colour, options.limb_thickness, cv::LINE_AA, kShift);
      if (bx < 0 || bx >= frame.image_width) {
        // The limb crosses the seam: draw it again from b's side.
        const double ax = b.x - dx;
        cv::line(image, toPoint(ax, a.y), toPoint(b.x, b.y), colour, options.limb_thickness, cv::LINE_AA, kShift);
      }
    }
    if (options.joint_radius > 0) {
      for (int j = 0; j < kBody25Count; ++j) {
        const Keypoint& k = person.keypoints[static_cast<std::size_t>(j)];
        if (usable(k))
          cv::circle(image, toPoint(geometry.wrapX(k.x), k.y), options.joint_radius * (1 << kShift), bgr(j), cv::FILLED,
                     cv::LINE_AA, kShift);
      }
    }
  }
}

}  // namespace diffusion_facilitator
