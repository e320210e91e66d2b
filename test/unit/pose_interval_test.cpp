// Detection on every n-th frame with optical flow between: keypoints follow a moving textured scene,
// across the seam too, and a detection frame replaces what the flow carried.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/interval_pose_estimator.h"

namespace diffusion_facilitator {
namespace {

// A panorama of smooth random blobs (texture the flow can follow), turned by `shift` columns.
cv::Mat scene(int shift) {
  static const cv::Mat base = [] {
    cv::Mat noise(960, 1920, CV_8UC3);
    cv::RNG rng(3);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
    cv::Mat blurred;
    cv::GaussianBlur(noise, blurred, cv::Size(0, 0), 4.0, 4.0, cv::BORDER_WRAP);
    cv::normalize(blurred, blurred, 0, 255, cv::NORM_MINMAX);
    return blurred;
  }();
  cv::Mat out(base.size(), base.type());
  for (int x = 0; x < base.cols; ++x) base.col(x).copyTo(out.col((x + shift) % base.cols));
  return out;
}

// Reports one person whose keypoints sit at the scene's features turned by the frames seen so far x 6 px,
// counting its calls.
class MovingPersonDetector : public PoseEstimator {
 public:
  PeopleFrame estimate(const cv::Mat& frame, double stamp) override {
    ++calls;
    PeopleFrame out;
    out.stamp = stamp;
    out.image_width = frame.cols;
    out.image_height = frame.rows;
    Person p;
    p.keypoints[0] = {geometry.wrapX(base_x + 6.0 * frames), 400.0, 0.9};
    p.keypoints[1] = {geometry.wrapX(base_x + 40 + 6.0 * frames), 470.0, 0.8};
    out.people.push_back(p);
    return out;
  }
  EquirectGeometry geometry{1920, 960};
  double base_x = 600.0;
  int frames = 0;  // set by the test before each call
  int calls = 0;
};

TEST(IntervalPoseEstimator, FlowCarriesKeypointsBetweenDetections) {
  for (const double start : {600.0, 1880.0}) {  // in the open, and crossing the seam
    auto owned = std::make_unique<MovingPersonDetector>();
    MovingPersonDetector* detector = owned.get();
    detector->base_x = start;
    DetectionIntervalOptions o;
    o.every_n_frames = 3;
    IntervalPoseEstimator estimator(std::move(owned), o);
    const EquirectGeometry g(1920, 960);
    for (int i = 0; i < 9; ++i) {
      detector->frames = i;
      const PeopleFrame out = estimator.estimate(scene(6 * i), i / 30.0);
      EXPECT_EQ(out.frame_index, i);
      EXPECT_EQ(estimator.lastWasDetected(), i % 3 == 0) << i;
      ASSERT_EQ(out.people.size(), 1u);
      const Keypoint& k = out.people[0].keypoints[0];
      ASSERT_TRUE(k.valid()) << "start " << start << ", frame " << i;
      EXPECT_NEAR(g.wrappedDx(k.x, start + 6.0 * i), 0.0, 1.0) << "start " << start << ", frame " << i;
      EXPECT_NEAR(k.y, 400.0, 1.0);
      EXPECT_NEAR(g.wrappedDx(out.people[0].keypoints[1].x, start + 40 + 6.0 * i), 0.0, 1.0);
      EXPECT_FALSE(out.people[0].keypoints[2].valid());  // missing stays missing
    }
    EXPECT_EQ(detector->calls, 3);
  }
}

TEST(IntervalPoseEstimator, EveryFrameDetectsAndBadInputIsRefused) {
  auto owned = std::make_unique<MovingPersonDetector>();
  MovingPersonDetector* detector = owned.get();
  DetectionIntervalOptions o;
  o.every_n_frames = 1;
  IntervalPoseEstimator estimator(std::move(owned), o);
  for (int i = 0; i < 3; ++i) estimator.estimate(scene(0), 0.0);
  EXPECT_EQ(detector->calls, 3);
  EXPECT_THROW(estimator.estimate(cv::Mat(480, 640, CV_8UC3), 0.0), InputError);
  o.every_n_frames = 0;
  EXPECT_THROW(IntervalPoseEstimator(std::make_unique<MovingPersonDetector>(), o), ConfigError);
}

TEST(IntervalPoseEstimator, AKeypointTheFlowCannotMatchIsLost) {
  auto owned = std::make_unique<MovingPersonDetector>();
  DetectionIntervalOptions o;
  o.every_n_frames = 2;
  IntervalPoseEstimator estimator(std::move(owned), o);
  estimator.estimate(scene(0), 0.0);
  // The next frame is dark (the lights went out): nothing matches, the keypoints are lost and the person
  // with none left is dropped.
  const cv::Mat other(960, 1920, CV_8UC3, cv::Scalar(0, 0, 0));
  const PeopleFrame out = estimator.estimate(other, 1 / 30.0);
  EXPECT_TRUE(out.people.empty());
}

}  // namespace
}  // namespace diffusion_facilitator
