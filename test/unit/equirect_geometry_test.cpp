#include <cmath>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"

namespace diffusion_facilitator {
namespace {

const EquirectGeometry kFrame(1920, 960);

TEST(EquirectGeometry, CentreLooksForwardAndAxesFollowRep103) {
  const Eigen::Vector3d forward = kFrame.pixelToDirection(959.5, 479.5);
  EXPECT_NEAR(forward.x(), 1.0, 1e-12);
  EXPECT_NEAR(forward.y(), 0.0, 1e-12);
  EXPECT_NEAR(forward.z(), 0.0, 1e-12);
  // A quarter of the width to the right is azimuth +pi/2: the camera's right, -y.
  const Eigen::Vector3d right = kFrame.pixelToDirection(959.5 + 480, 479.5);
  EXPECT_NEAR(right.y(), -1.0, 1e-12);
  // The top row looks up.
  EXPECT_GT(kFrame.pixelToDirection(100, 0).z(), 0.999);
  const Eigen::Vector2d left = kFrame.projectPoint(Eigen::Vector3d(0, 2.0, 0));
  EXPECT_NEAR(left.x(), 959.5 - 480, 1e-9);
}

TEST(EquirectGeometry, PixelDirectionPixelRoundTripEverywhere) {
  for (double y : {0.0, 0.25, 1.0, 3.0, 240.0, 479.5, 700.0, 957.0, 958.75, 959.0}) {
    for (double x : {0.0, 0.001, 0.5, 1.0, 480.0, 959.5, 1500.25, 1918.0, 1919.0, 1919.499, 1919.9}) {
      const Eigen::Vector2d back = kFrame.directionToPixel(kFrame.pixelToDirection(x, y));
      EXPECT_NEAR(back.y(), y, 1e-6) << x << "," << y;
      // Across the seam x and x +- W are the same point.
      EXPECT_NEAR(std::abs(kFrame.wrappedDx(x, back.x())), 0.0, 1e-6) << x << "," << y;
    }
  }
}

TEST(EquirectGeometry, SphericalRoundTripAndRanges) {
  const SphericalDirection s = kFrame.pixelToSpherical(1919.9, 10);
  EXPECT_GE(s.azimuth, -M_PI);
  EXPECT_LT(s.azimuth, M_PI);
  const Eigen::Vector2d p = kFrame.sphericalToPixel(s);
  EXPECT_NEAR(p.x(), 1919.9, 1e-6);
  EXPECT_NEAR(p.y(), 10, 1e-6);
}

TEST(EquirectGeometry, SeamAwareDifferences) {
  EXPECT_DOUBLE_EQ(kFrame.wrappedDx(1918, 2), 4.0);
  EXPECT_DOUBLE_EQ(kFrame.wrappedDx(2, 1918), -4.0);
  EXPECT_DOUBLE_EQ(kFrame.wrappedDx(100, 140), 40.0);
  EXPECT_DOUBLE_EQ(kFrame.seamAwareDistance({1918, 10}, {2, 13}), 5.0);
  EXPECT_DOUBLE_EQ(kFrame.wrapX(-2), 1918.0);
  EXPECT_DOUBLE_EQ(kFrame.wrapX(1921), 1.0);
  EXPECT_LT(kFrame.wrapX(-1e-15), 1920.0);
  // Half a turn either way is the same; the result stays in (-W/2, W/2].
  EXPECT_DOUBLE_EQ(kFrame.wrappedDx(0, 960), 960.0);
  EXPECT_DOUBLE_EQ(kFrame.wrappedDx(960, 0), 960.0);
}

TEST(EquirectGeometry, AngularDistance) {
  EXPECT_NEAR(kFrame.angularDistance({1918, 479.5}, {2, 479.5}), 4.0 * 2 * M_PI / 1920, 1e-9);
  EXPECT_NEAR(kFrame.angularDistance({0, 479.5}, {960, 479.5}), M_PI, 1e-9);
}

TEST(EquirectGeometry, BadInput) {
  EXPECT_THROW(EquirectGeometry(0, 960), InputError);
  EXPECT_THROW(kFrame.directionToPixel(Eigen::Vector3d::Zero()), InputError);
  EXPECT_THROW(kFrame.directionToPixel(Eigen::Vector3d(NAN, 0, 0)), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
