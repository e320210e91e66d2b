#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/perspective_view.h"

namespace diffusion_facilitator {
namespace {

const EquirectGeometry kFrame(1920, 960);

// Intensity-weighted centroid of a blob: sub-pixel position of a dot in an image.
Eigen::Vector2d centroid(const cv::Mat& gray) {
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) {
      const double w = gray.at<float>(y, x);
      sum += w;
      sx += w * x;
      sy += w * y;
    }
  return {sx / sum, sy / sum};
}

// A smooth Gaussian dot centred at (cx, cy) of an equirect frame, drawn seam-aware.
cv::Mat dotFrame(double cx, double cy, double sigma = 2.0) {
  cv::Mat f(kFrame.height(), kFrame.width(), CV_32FC1, cv::Scalar(0));
  for (int y = std::max(0, int(cy) - 12); y <= std::min(kFrame.height() - 1, int(cy) + 12); ++y)
    for (int dx = -12; dx <= 12; ++dx) {
      const int x = static_cast<int>(kFrame.wrapX(std::floor(cx) + dx));
      const double ddx = kFrame.wrappedDx(cx, x), ddy = y - cy;
      f.at<float>(y, x) = static_cast<float>(std::exp(-(ddx * ddx + ddy * ddy) / (2 * sigma * sigma)));
    }
  return f;
}

TEST(PerspectiveView, CentreOfViewIsItsYawAndPitch) {
  const PerspectiveView view(kFrame, {0.7, -0.2, 1.6, 641, 481});
  const Eigen::Vector2d centre = view.viewToFrame(320, 240);
  const SphericalDirection s = kFrame.pixelToSpherical(centre.x(), centre.y());
  EXPECT_NEAR(s.azimuth, 0.7, 1e-9);
  EXPECT_NEAR(s.elevation, -0.2, 1e-9);
}

TEST(PerspectiveView, ViewFrameRoundTrip) {
  const PerspectiveView view(kFrame, {M_PI - 0.1, -0.15, 1.7, 640, 480});  // straddles the seam
  for (double v : {0.0, 100.0, 239.5, 479.0})
    for (double u : {0.0, 50.0, 319.5, 639.0}) {
      const Eigen::Vector2d p = view.viewToFrame(u, v);
      const auto back = view.frameToView(p.x(), p.y());
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x(), u, 1e-6);
      EXPECT_NEAR(back->y(), v, 1e-6);
    }
  // Straight behind the view is not in it.
  const Eigen::Vector2d behind = kFrame.sphericalToPixel({-0.1, 0.15});
  EXPECT_FALSE(view.frameToView(behind.x(), behind.y()).has_value());
}

// A dot drawn in the frame, sampled into a view with cv::remap and found there, maps back to where it was.
TEST(PerspectiveView, RenderedDotMapsBackWithinHalfAPixel) {
  struct Case {
    double x, y, yaw, pitch;
  };
  for (const Case c :
       {Case{700.3, 520.6, -0.6, -0.2}, Case{1917.2, 430.4, M_PI - 0.05, 0.0}, Case{3.7, 610.2, -M_PI + 0.1, -0.3}}) {
    const PerspectiveView view(kFrame, {c.yaw, c.pitch, 1.6, 480, 360});
    cv::Mat map_x, map_y, sampled;
    view.buildRemapMaps(map_x, map_y);
    cv::remap(dotFrame(c.x, c.y), sampled, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_WRAP);
    const Eigen::Vector2d uv = centroid(sampled);
    ASSERT_TRUE(view.contains(uv));
    const Eigen::Vector2d back = view.viewToFrame(uv.x(), uv.y());
    EXPECT_LT(kFrame.seamAwareDistance(back, {c.x, c.y}), 0.5) << c.x << "," << c.y;
  }
}

TEST(PerspectiveView, RenderChecksFrameSizeAndSpec) {
  const PerspectiveView view(kFrame, {0, 0, 1.5, 64, 48});
  EXPECT_THROW(view.render(cv::Mat(100, 200, CV_8UC3)), InputError);
  const cv::Mat out = view.render(cv::Mat(960, 1920, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_EQ(out.cols, 64);
  EXPECT_EQ(out.rows, 48);
  EXPECT_EQ(out.at<cv::Vec3b>(10, 10)[2], 3);
  EXPECT_THROW(PerspectiveView(kFrame, {0, 0, M_PI, 64, 48}), InputError);
  EXPECT_THROW(PerspectiveView(kFrame, {0, 0, 1.0, 0, 48}), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
