// Accuracy of the pose pipelines on real photographs: opencv-doc's photos of people are pasted into a
// 1920x960 equirectangular panorama, one of them across the seam, and the detections are compared with
// hand-labelled keypoints. Both network backends are held to the same tolerances: MoveNet (the default, the
// whole frame's horizon band in one call) and PoseNet (perspective sub-views at three yaw offsets).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "pose_test_support.h"

namespace diffusion_facilitator {
namespace {

using test::LabelledPhoto;

constexpr int kWidth = 1920, kHeight = 960;
// The stated tolerance (panorama pixels; the two people are about 220 and 370 px tall):
//  - every labelled person is found: the best-matching detection's median error is under 20 px;
//  - head and torso keypoints (nose, eyes, ears, shoulders, hips) are each within 25 px;
//  - at least 70 % of all labelled keypoints are within 30 px. (PoseNet misses the footballer's stretched
//    right arm against the crowd, in this pipeline and on the whole photo alike; see docs/pose.md.)
// MoveNet runs once: its layout has no views, so a yaw offset changes nothing.
constexpr double kFoundPx = 20.0;
constexpr double kHeadTorsoPx = 25.0;
constexpr double kLimbPx = 30.0;
constexpr double kMinFractionWithin = 0.7;

bool isHeadOrTorso(int k) {
  return k == kNose || k == kREye || k == kLEye || k == kREar || k == kLEar || k == kRShoulder || k == kLShoulder ||
         k == kRHip || k == kLHip;
}

// Pastes the photo with its top-left corner at (x0, y0); columns past the right edge wrap to the left.
void pasteWrapped(const cv::Mat& photo, cv::Mat& panorama, int x0, int y0) {
  for (int c = 0; c < photo.cols; ++c) {
    const int x = (x0 + c) % panorama.cols;
    photo.col(c).copyTo(panorama(cv::Rect(x, y0, 1, photo.rows)));
  }
}

cv::Mat composePanorama(const std::vector<LabelledPhoto>& photos) {
  cv::Mat panorama(kHeight, kWidth, CV_8UC3, cv::Scalar(96, 96, 96));
  for (const LabelledPhoto& p : photos) {
    const cv::Mat photo = cv::imread(p.file, cv::IMREAD_COLOR);
    if (photo.empty()) throw std::runtime_error("cannot read " + p.file);
    pasteWrapped(photo, panorama, p.paste_x, p.paste_y);
  }
  return panorama;
}

// The backend and, for PoseNet, the views' yaw offset: the people land in different places of the views.
struct AccuracyCase {
  std::string backend;
  double yaw_offset_deg;
};
class PoseAccuracy : public ::testing::TestWithParam<AccuracyCase> {};

ConfigNode configFor(const std::string& backend) {
  ConfigNode config = ConfigNode::loadFile(std::string(DF_SOURCE_DIR) + "/config/pose.yaml");
  config.set("backend", backend);
  return config;
}

TEST_P(PoseAccuracy, EveryLabelledPersonFoundWithinToleranceOnPanoramaAcrossTheSeam) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  DF_SKIP_WITHOUT_OPENCV_DOC();
  const std::vector<LabelledPhoto> photos = test::loadLabels();
  const cv::Mat panorama = composePanorama(photos);
  ConfigNode config = configFor(GetParam().backend);
  config.set("views.yaw_offset_deg", std::to_string(GetParam().yaw_offset_deg));
  std::unique_ptr<PoseEstimator> estimator = makePoseEstimator(config);
  const PeopleFrame frame = estimator->estimate(panorama, 0.0);
  ASSERT_EQ(frame.image_width, kWidth);
  const EquirectGeometry geometry(kWidth, kHeight);
  if (const char* dir = std::getenv("DF_POSE_DEBUG_DIR")) {
    cv::Mat shown = panorama.clone();
    for (const Person& p : frame.people)
      for (const Keypoint& k : p.keypoints)
        if (k.valid()) cv::circle(shown, cv::Point(int(k.x), int(k.y)), 4, cv::Scalar(0, 0, 255), -1);
    cv::imwrite(std::string(dir) + "/panorama_detections.png", shown);
  }

  bool straddles_seam = false;
  for (const LabelledPhoto& photo : photos) {
    for (const auto& person : photo.people) {
      // Labels in panorama pixels.
      std::vector<std::pair<int, Eigen::Vector2d>> labels;
      double min_x = 1e9, max_x = -1e9;
      for (const auto& [index, p] : person.keypoints) {
        labels.push_back({index, {geometry.wrapX(photo.paste_x + p.x), photo.paste_y + p.y}});
        min_x = std::min(min_x, labels.back().second.x());
        max_x = std::max(max_x, labels.back().second.x());
      }
      straddles_seam |= max_x - min_x > kWidth / 2;
      // The detection that fits the labels best (median distance over the labelled keypoints).
      const Person* best = nullptr;
      double best_median = 1e18;
      for (const Person& candidate : frame.people) {
        std::vector<double> d;
        for (const auto& [index, xy] : labels) {
          const Keypoint& k = candidate.keypoints[index];
          d.push_back(k.valid() ? geometry.seamAwareDistance(xy, {k.x, k.y}) : 1e9);
        }
        std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
        if (d[d.size() / 2] < best_median) {
          best_median = d[d.size() / 2];
          best = &candidate;
        }
      }
      ASSERT_NE(best, nullptr) << person.name << ": nobody detected";
      ASSERT_LT(best_median, kFoundPx) << person.name << " not found (closest detection's median error " << best_median
                                       << " px)";
      int within = 0;
      double sum = 0.0;
      for (const auto& [index, xy] : labels) {
        const Keypoint& k = best->keypoints[index];
        const double e = k.valid() ? geometry.seamAwareDistance(xy, {k.x, k.y}) : 1e9;
        const std::string& joint = formatInfo(KeypointFormat::kBody25).joint_names[index];
        std::printf("  %-10s %-10s label (%7.1f, %5.1f)  detected (%7.1f, %5.1f, c=%.2f)  error %s\n",
                    person.name.c_str(), joint.c_str(), xy.x(), xy.y(), k.x, k.y, k.confidence,
                    k.valid() ? (std::to_string(e).substr(0, 5) + " px").c_str() : "MISSING");
        if (isHeadOrTorso(index)) {
          EXPECT_LE(e, kHeadTorsoPx) << person.name << " " << joint;
        }
        if (e <= kLimbPx) ++within;
        sum += std::min(e, 1e3);
      }
      std::printf("%s (%s, views at yaw offset %.0f deg): %d/%zu keypoints within %.0f px; median error %.1f px\n",
                  person.name.c_str(), GetParam().backend.c_str(), GetParam().yaw_offset_deg, within, labels.size(),
                  kLimbPx, best_median);
      EXPECT_GE(double(within) / labels.size(), kMinFractionWithin) << person.name;
    }
  }
  EXPECT_TRUE(straddles_seam) << "the test data should put one person across the seam";
}

INSTANTIATE_TEST_SUITE_P(Backends, PoseAccuracy,
                         ::testing::Values(AccuracyCase{"movenet", 0.0}, AccuracyCase{"posenet", 0.0},
                                           AccuracyCase{"posenet", 20.0}, AccuracyCase{"posenet", 40.0}),
                         [](const ::testing::TestParamInfo<AccuracyCase>& info) {
                           return info.param.backend + "_yaw" + std::to_string(int(info.param.yaw_offset_deg));
                         });

// The real pipeline over a short clip: the panorama turning slowly (the camera rotating 3 px per frame),
// then a gap of 5 frames where the camera sees nothing, then the scene again. The footballer's seat is the
// facilitator's; ids and the role must survive the motion, the seam and the gap. With each backend.
class PoseTrackingOnRealPhotos : public ::testing::TestWithParam<std::string> {};

TEST_P(PoseTrackingOnRealPhotos, IdsAndFacilitatorSurviveMotionAndAGap) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  DF_SKIP_WITHOUT_OPENCV_DOC();
  const std::vector<LabelledPhoto> photos = test::loadLabels();
  const cv::Mat panorama = composePanorama(photos);
  ConfigNode config = configFor(GetParam());
  config.set("tracking.facilitator.seat_azimuth_deg", "9");  // the footballer, at x = 1006
  config.set("tracking.facilitator.seat_tolerance_deg", "15");
  config.set("tracking.max_gap_s", "1.0");
  std::unique_ptr<PoseEstimator> estimator = makePoseEstimator(config);
  const EquirectGeometry geometry(kWidth, kHeight);
  const cv::Mat empty(kHeight, kWidth, CV_8UC3, cv::Scalar(96, 96, 96));

  // Column of the thrower's neck and the footballer's nose after shifting the frame by `shift` px.
  auto idAt = [&](const PeopleFrame& f, double x, int joint) {
    for (const Person& p : f.people)
      if (p.keypoints[joint].valid() && std::abs(geometry.wrappedDx(p.keypoints[joint].x, x)) < 25) return p.id;
    return -100;
  };
  int thrower = -1, footballer = -1;
  for (int i = 0; i < 14; ++i) {
    const double stamp = i / 30.0;
    const bool gap = i >= 5 && i < 10;
    const int shift = 3 * i;
    cv::Mat frame;
    if (gap) {
      frame = empty;
    } else {
      cv::Mat left = panorama(cv::Rect(kWidth - shift, 0, shift, kHeight));
      cv::Mat right = panorama(cv::Rect(0, 0, kWidth - shift, kHeight));
      if (shift > 0)
        cv::hconcat(left, right, frame);
      else
        frame = panorama;
    }
    const PeopleFrame out = estimator->estimate(frame, stamp);
    if (gap) {
      EXPECT_TRUE(out.people.empty()) << "frame " << i;
      continue;
    }
    const int t = idAt(out, geometry.wrapX(1825 + 84 + shift), kNeck);
    const int f = idAt(out, geometry.wrapX(760 + 246 + shift), kNose);
    ASSERT_GE(t, 0) << "thrower lost in frame " << i;
    ASSERT_GE(f, 0) << "footballer lost in frame " << i;
    if (i == 0) {
      thrower = t;
      footballer = f;
    }
    EXPECT_EQ(t, thrower) << "frame " << i;
    EXPECT_EQ(f, footballer) << "frame " << i;
    ASSERT_NE(out.facilitator(), nullptr) << "frame " << i;
    EXPECT_EQ(out.facilitator()->id, footballer) << "frame " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, PoseTrackingOnRealPhotos, ::testing::Values("movenet", "posenet"));

}  // namespace
}  // namespace diffusion_facilitator
