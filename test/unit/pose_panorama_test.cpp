// The 360-degree wrapper: sub-views, mapping back, merging the copies of a person seen by two views (also
// across the seam), and bad input. A scripted detector "sees" known people in each view by projecting
// them, so the geometry and the merging are checked without a network.
#include <random>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/panorama_pose_estimator.h"
#include "diffusion_facilitator/core/pose/posenet_detector.h"
#include "pose_test_support.h"

namespace diffusion_facilitator {
namespace {

constexpr int kW = 1920, kH = 960;

// A seated person's upper body (BODY_25, frame pixels) centred at column x, wrapped.
Body25Pose seatedPerson(double x, double y = 430.0) {
  const EquirectGeometry g(kW, kH);
  Body25Pose p{};
  auto set = [&](int k, double dx, double dy) { p[k] = {g.wrapX(x + dx), y + dy, 0.9}; };
  set(kNose, 0, 0);
  set(kREye, -6, -8);
  set(kLEye, 6, -8);
  set(kREar, -16, -4);
  set(kLEar, 16, -4);
  set(kNeck, 0, 45);
  set(kRShoulder, -45, 48);
  set(kLShoulder, 45, 48);
  set(kRElbow, -60, 110);
  set(kLElbow, 60, 110);
  set(kRWrist, -30, 150);
  set(kLWrist, 30, 150);
  set(kMidHip, 0, 170);
  set(kRHip, -28, 170);
  set(kLHip, 28, 170);
  return p;
}

// Projects the frame-space people into each view and reports the keypoints that land inside it, with a
// little per-view noise (two views never agree to the pixel).
class ScriptedDetector : public ImagePoseDetector {
 public:
  ScriptedDetector(std::vector<Body25Pose> people, cv::Size size) : people_(std::move(people)), size_(size) {}
  void setViews(const std::vector<PerspectiveViewSpec>& specs) { specs_ = specs; }
  std::vector<std::vector<DetectedPose>> detect(const std::vector<cv::Mat>& images) override {
    checkImageBatch(images, "scripted");
    EXPECT_EQ(images.size(), specs_.size());
    const EquirectGeometry g(kW, kH);
    std::vector<std::vector<DetectedPose>> out(images.size());
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.7);
    for (std::size_t v = 0; v < images.size(); ++v) {
      EXPECT_EQ(images[v].size(), size_);
      const PerspectiveView view(g, specs_[v]);
      for (const Body25Pose& person : people_) {
        DetectedPose d;
        int n = 0;
        for (int k = 0; k < 25; ++k) {
          if (!person[k].valid()) continue;
          const auto uv = view.frameToView(person[k].x, person[k].y);
          if (!uv || !view.contains(*uv)) continue;
          d.keypoints[k] = {uv->x() + noise(rng), uv->y() + noise(rng), person[k].confidence};
          ++n;
        }
        d.score = 0.8;
        if (n >= 3) {
          out[v].push_back(d);
          ++detections;
        }
      }
    }
    ++calls;
    return out;
  }
  cv::Size preferredInputSize() const override { return size_; }
  std::string name() const override { return "scripted"; }
  int calls = 0;
  int detections = 0;  // copies reported, over all views and calls

 private:
  std::vector<Body25Pose> people_;
  std::vector<PerspectiveViewSpec> specs_;
  cv::Size size_;
};

struct Rig {
  ScriptedDetector* detector = nullptr;
  std::unique_ptr<PanoramaPoseEstimator> estimator;
};

Rig makeRig(const std::vector<Body25Pose>& people, PanoramaPoseOptions options = {}) {
  auto detector = std::make_unique<ScriptedDetector>(people, cv::Size(257, 257));
  Rig rig;
  rig.detector = detector.get();
  rig.estimator = std::make_unique<PanoramaPoseEstimator>(std::move(detector), options);
  rig.detector->setViews(rig.estimator->viewSpecs());
  return rig;
}

double poseError(const Body25Pose& a, const Body25Pose& b) {
  const EquirectGeometry g(kW, kH);
  double worst = 0.0;
  for (int k = 0; k < 25; ++k) {
    EXPECT_EQ(a[k].valid(), b[k].valid()) << "keypoint " << k;
    if (a[k].valid() && b[k].valid()) worst = std::max(worst, g.seamAwareDistance({a[k].x, a[k].y}, {b[k].x, b[k].y}));
  }
  return worst;
}

const cv::Mat& greyFrame() {
  static const cv::Mat frame(kH, kW, CV_8UC3, cv::Scalar(90, 90, 90));
  return frame;
}

TEST(PanoramaPose, ViewsCoverTheCircleEvenly) {
  const Rig rig = makeRig({});
  const auto& specs = rig.estimator->viewSpecs();
  ASSERT_EQ(specs.size(), 6u);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_NEAR(std::remainder(specs[i].yaw - 2 * M_PI * i / 6, 2 * M_PI), 0.0, 1e-9);
    EXPECT_EQ(specs[i].width, 257);  // the detector's preferred size
  }
}

TEST(PanoramaPose, PersonAcrossTheSeamComesOutAsOnePerson) {
  const Body25Pose truth = seatedPerson(kW - 3.0);  // straddles x = 0
  Rig rig = makeRig({truth}, [] {
    PanoramaPoseOptions o;
    o.views.yaw_offset = M_PI - M_PI / 6;  // two views meet right at the seam (worst case)
    return o;
  }());
  const PeopleFrame frame = rig.estimator->estimate(greyFrame(), 1.5);
  EXPECT_EQ(frame.image_width, kW);
  EXPECT_EQ(frame.image_height, kH);
  EXPECT_DOUBLE_EQ(frame.stamp, 1.5);
  EXPECT_GE(rig.detector->detections, 2) << "the person should be seen by both views at the seam";
  ASSERT_EQ(frame.people.size(), 1u);
  EXPECT_LT(poseError(frame.people[0].keypoints, truth), 4.0);
  EXPECT_EQ(frame.people[0].id, -1);  // the wrapper does not track
}

TEST(PanoramaPose, PeopleAllAroundEachFoundOnce) {
  std::vector<Body25Pose> people;
  for (int i = 0; i < 6; ++i) people.push_back(seatedPerson(40.0 + i * kW / 6.0));  // 5 participants + facilitator
  Rig rig = makeRig(people);
  const PeopleFrame frame = rig.estimator->estimate(greyFrame(), 0.0);
  EXPECT_GT(rig.detector->detections, static_cast<int>(people.size()));  // some seen twice, merged
  ASSERT_EQ(frame.people.size(), people.size());
  for (const Body25Pose& truth : people) {
    double best = 1e9;
    for (const Person& p : frame.people) {
      const EquirectGeometry g(kW, kH);
      best = std::min(
          best, g.seamAwareDistance({p.keypoints[kNeck].x, p.keypoints[kNeck].y}, {truth[kNeck].x, truth[kNeck].y}));
    }
    EXPECT_LT(best, 4.0);
  }
}

TEST(PanoramaPose, NeighboursSideBySideAreNotMerged) {
  // Two people whose shoulders almost touch (about 25 degrees apart), in the overlap of two views.
  const std::vector<Body25Pose> people = {seatedPerson(1030.0), seatedPerson(1160.0)};
  Rig rig = makeRig(people);
  const PeopleFrame frame = rig.estimator->estimate(greyFrame(), 0.0);
  EXPECT_EQ(frame.people.size(), 2u);
}

TEST(PanoramaPose, FrameWithNobodyGivesNoPeople) {
  Rig rig = makeRig({});
  const PeopleFrame frame = rig.estimator->estimate(greyFrame(), 0.0);
  EXPECT_TRUE(frame.people.empty());
  EXPECT_EQ(rig.detector->calls, 1);  // all views in one batch
}

TEST(PanoramaPose, RejectsBadFrames) {
  Rig rig = makeRig({});
  EXPECT_THROW(rig.estimator->estimate(cv::Mat(), 0.0), InputError);
  EXPECT_THROW(rig.estimator->estimate(cv::Mat(960, 1920, CV_8UC1, cv::Scalar(0)), 0.0), InputError);
  EXPECT_THROW(rig.estimator->estimate(cv::Mat(960, 1920, CV_8UC4, cv::Scalar(0)), 0.0), InputError);
  EXPECT_THROW(rig.estimator->estimate(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)), 0.0), InputError);
  // Another 2:1 size is fine (the maps are rebuilt), e.g. the Theta Z1's 4K mode scaled down.
  EXPECT_NO_THROW(rig.estimator->estimate(cv::Mat(480, 960, CV_8UC3, cv::Scalar(0)), 0.0));
}

TEST(PanoramaPose, RejectsViewLayoutsWithGaps) {
  PanoramaPoseOptions o;
  o.views.count = 4;
  o.views.horizontal_fov = 80.0 * M_PI / 180.0;  // 4 x 80 < 360
  EXPECT_THROW(
      PanoramaPoseEstimator(std::make_unique<ScriptedDetector>(std::vector<Body25Pose>{}, cv::Size(64, 64)), o),
      ConfigError);
}

TEST(PanoramaPose, RealNetworkFindsNobodyInAnEmptyRoom) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  PanoramaPoseEstimator estimator(std::make_unique<PoseNetDetector>(defaultPoseNetFiles(), PoseNetDetectorOptions{}),
                                  PanoramaPoseOptions{});
  cv::Mat frame(kH, kW, CV_8UC3);
  cv::randn(frame, cv::Scalar(120, 110, 100), cv::Scalar(4, 4, 4));
  EXPECT_TRUE(estimator.estimate(frame, 0.0).people.empty());
}

}  // namespace
}  // namespace diffusion_facilitator
