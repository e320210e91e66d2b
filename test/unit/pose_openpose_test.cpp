// OpenPose's part-affinity-field assembly on hand-made heatmap + PAF fixtures, and the backend's handling
// of model files the user brings.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/openpose_detector.h"

namespace diffusion_facilitator {
namespace {

constexpr int kRows = 120, kCols = 160;

// Output maps for given people (BODY_25 or COCO-18 points in map pixels; missing points have
// confidence 0): Gaussian peaks in the heatmaps, background = 1 - max, and each limb's PAF channels
// holding its unit direction within 2 px of the segment between its ends.
std::vector<cv::Mat> makeMaps(const OpenPoseLayout& layout, const std::vector<std::vector<Keypoint>>& people) {
  std::vector<cv::Mat> maps(layout.channelCount());
  for (cv::Mat& m : maps) m = cv::Mat::zeros(kRows, kCols, CV_32F);
  for (const auto& person : people) {
    for (int p = 0; p < layout.parts; ++p) {
      if (!person[p].valid()) continue;
      for (int y = 0; y < kRows; ++y)
        for (int x = 0; x < kCols; ++x) {
          const double d2 = std::pow(x - person[p].x, 2) + std::pow(y - person[p].y, 2);
          float& v = maps[p].at<float>(y, x);
          v = std::max(v, float(0.9 * std::exp(-d2 / (2 * 2.0 * 2.0))));
        }
    }
    for (std::size_t l = 0; l < layout.limbs.size(); ++l) {
      const Keypoint& a = person[layout.limbs[l].first];
      const Keypoint& b = person[layout.limbs[l].second];
      if (!a.valid() || !b.valid()) continue;
      const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
      cv::Mat& px = maps[layout.parts + 1 + layout.paf_channels[l].first];
      cv::Mat& py = maps[layout.parts + 1 + layout.paf_channels[l].second];
      for (int y = 0; y < kRows; ++y)
        for (int x = 0; x < kCols; ++x) {
          const double t = ((x - a.x) * dx + (y - a.y) * dy) / (len * len);
          if (t < 0 || t > 1) continue;
          const double dist = std::abs((x - a.x) * dy - (y - a.y) * dx) / len;
          if (dist > 2.0) continue;
          px.at<float>(y, x) = float(dx / len);
          py.at<float>(y, x) = float(dy / len);
        }
    }
  }
  cv::Mat& background = maps[layout.parts];
  for (int p = 0; p < layout.parts; ++p) cv::max(background, maps[p], background);
  background = 1.0 - background;
  return maps;
}

// An upright BODY_25 person with the neck at (x, y); feet included.
std::vector<Keypoint> body25Person(double x, double y) {
  std::vector<Keypoint> p(25);
  auto set = [&](int k, double dx, double dy) { p[k] = {x + dx, y + dy, 1.0}; };
  set(kNose, 0, -10);
  set(kNeck, 0, 0);
  set(kRShoulder, -9, 1);
  set(kRElbow, -12, 16);
  set(kRWrist, -13, 30);
  set(kLShoulder, 9, 1);
  set(kLElbow, 12, 16);
  set(kLWrist, 13, 30);
  set(kMidHip, 0, 32);
  set(kRHip, -6, 32);
  set(kRKnee, -7, 52);
  set(kRAnkle, -7, 72);
  set(kLHip, 6, 32);
  set(kLKnee, 7, 52);
  set(kLAnkle, 7, 72);
  set(kREye, -3, -13);
  set(kLEye, 3, -13);
  set(kREar, -6, -11);
  set(kLEar, 6, -11);
  set(kLBigToe, 10, 76);
  set(kLSmallToe, 12, 75);
  set(kLHeel, 6, 75);
  set(kRBigToe, -10, 76);
  set(kRSmallToe, -12, 75);
  set(kRHeel, -6, 75);
  return p;
}

// Matches decoded people to the truth by the neck and checks every keypoint.
void expectPeople(const std::vector<DetectedPose>& got, const std::vector<std::vector<Keypoint>>& truth,
                  KeypointFormat format, double scale = 1.0) {
  ASSERT_EQ(got.size(), truth.size());
  for (const auto& t : truth) {
    const Body25Pose expected = toBody25(format, t);
    const DetectedPose* match = nullptr;
    for (const auto& g : got)
      if (g.keypoints[kNeck].valid() && std::hypot(g.keypoints[kNeck].x - expected[kNeck].x * scale,
                                                   g.keypoints[kNeck].y - expected[kNeck].y * scale) < 2.0 * scale)
        match = &g;
    ASSERT_NE(match, nullptr) << "nobody at the neck (" << expected[kNeck].x << ", " << expected[kNeck].y << ")";
    for (int k = 0; k < 25; ++k) {
      SCOPED_TRACE("keypoint " + formatInfo(KeypointFormat::kBody25).joint_names[k]);
      ASSERT_EQ(match->keypoints[k].valid(), expected[k].valid());
      if (!expected[k].valid()) continue;
      EXPECT_NEAR(match->keypoints[k].x, expected[k].x * scale, 0.3 * scale);
      EXPECT_NEAR(match->keypoints[k].y, expected[k].y * scale, 0.3 * scale);
    }
  }
}

TEST(OpenPoseDecoder, LayoutsMatchTheModelsChannelCounts) {
  EXPECT_EQ(openPoseLayout(KeypointFormat::kBody25).channelCount(), 78);
  EXPECT_EQ(openPoseLayout(KeypointFormat::kCoco18).channelCount(), 57);
  EXPECT_THROW(openPoseLayout(KeypointFormat::kCoco17), ConfigError);
  // Every PAF channel is used exactly once.
  for (KeypointFormat f : {KeypointFormat::kBody25, KeypointFormat::kCoco18}) {
    const OpenPoseLayout& l = openPoseLayout(f);
    std::vector<int> seen(2 * l.limbs.size(), 0);
    for (const auto& [x, y] : l.paf_channels) {
      ++seen.at(x);
      ++seen.at(y);
    }
    for (int s : seen) EXPECT_EQ(s, 1);
  }
}

TEST(OpenPoseDecoder, AssemblesTwoBody25PeopleAndScalesToTheImage) {
  const std::vector<std::vector<Keypoint>> people = {body25Person(40, 25), body25Person(110, 30)};
  const OpenPoseLayout& layout = openPoseLayout(KeypointFormat::kBody25);
  const auto maps = makeMaps(layout, people);
  expectPeople(decodeOpenPose(maps, layout, 1.0, 1.0, OpenPoseDecoderOptions{}), people, KeypointFormat::kBody25);
  // Maps at 1/8 of the image (the network's stride): coordinates come back scaled.
  expectPeople(decodeOpenPose(maps, layout, 8.0, 8.0, OpenPoseDecoderOptions{}), people, KeypointFormat::kBody25, 8.0);
}

TEST(OpenPoseDecoder, PartAffinityNotProximityDecidesWhoOwnsAWrist) {
  // A's right forearm hangs down; B (to A's right in the image) reaches across with the right arm so that
  // B's right wrist is 6 px from A's right elbow while A's own right wrist is 30 px away. Nearest-neighbour
  // assembly would give A the wrong wrist; only the PAFs tell them apart.
  std::vector<Keypoint> a = body25Person(50, 30), b = body25Person(100, 30);
  a[kRElbow] = {38, 46, 1};
  a[kRWrist] = {38, 76, 1};
  b[kRElbow] = {75, 40, 1};
  b[kRWrist] = {44, 48, 1};
  ASSERT_LT(std::hypot(b[kRWrist].x - a[kRElbow].x, b[kRWrist].y - a[kRElbow].y),
            std::hypot(a[kRWrist].x - a[kRElbow].x, a[kRWrist].y - a[kRElbow].y));
  const OpenPoseLayout& layout = openPoseLayout(KeypointFormat::kBody25);
  const auto got = decodeOpenPose(makeMaps(layout, {a, b}), layout, 1.0, 1.0, OpenPoseDecoderOptions{});
  expectPeople(got, {a, b}, KeypointFormat::kBody25);
}

TEST(OpenPoseDecoder, AssemblesCocoPeopleWithMissingParts) {
  const OpenPoseLayout& layout = openPoseLayout(KeypointFormat::kCoco18);
  std::vector<std::vector<Keypoint>> people;
  for (double x : {30.0, 80.0, 130.0}) {
    std::vector<Keypoint> p = fromBody25(KeypointFormat::kCoco18, [&] {
      Body25Pose b{};
      const auto v = body25Person(x, 25);
      std::copy(v.begin(), v.end(), b.begin());
      return b;
    }());
    people.push_back(p);
  }
  people[1][9] = people[1][10] = Keypoint{};  // right knee and ankle hidden under the table
  const auto got = decodeOpenPose(makeMaps(layout, people), layout, 1.0, 1.0, OpenPoseDecoderOptions{});
  expectPeople(got, people, KeypointFormat::kCoco18);
}

TEST(OpenPoseDecoder, NobodyAndBadInput) {
  const OpenPoseLayout& layout = openPoseLayout(KeypointFormat::kBody25);
  EXPECT_TRUE(decodeOpenPose(makeMaps(layout, {}), layout, 1, 1, OpenPoseDecoderOptions{}).empty());
  auto maps = makeMaps(layout, {});
  maps.pop_back();
  EXPECT_THROW(decodeOpenPose(maps, layout, 1, 1, OpenPoseDecoderOptions{}), InputError);
  maps = makeMaps(layout, {});
  maps[3] = cv::Mat::zeros(10, 10, CV_32F);
  EXPECT_THROW(decodeOpenPose(maps, layout, 1, 1, OpenPoseDecoderOptions{}), InputError);
  maps[3] = cv::Mat::zeros(kRows, kCols, CV_8U);
  EXPECT_THROW(decodeOpenPose(maps, layout, 1, 1, OpenPoseDecoderOptions{}), InputError);
}

TEST(OpenPoseDetectorTest, MissingOrUnreadableModelFilesAreNamed) {
  OpenPoseDetectorOptions o;
  o.model_path = "/no/such/pose_iter_584000.caffemodel";
  o.config_path = "/no/such/pose_deploy.prototxt";
  try {
    OpenPoseDetector d(o);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(o.model_path), std::string::npos) << e.what();
  }
  // A file that exists but is no model.
  o.model_path = std::string(DF_TEST_DATA_DIR) + "/pose/opencv_doc_labels.yaml";
  o.config_path.clear();
  EXPECT_THROW(OpenPoseDetector{o}, FormatError);
  o.input_width = 300;
  EXPECT_THROW(OpenPoseDetector{o}, ConfigError);
}

}  // namespace
}  // namespace diffusion_facilitator
