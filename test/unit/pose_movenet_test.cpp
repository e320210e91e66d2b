// MoveNet MultiPose: the TFJS graph built from its float16 files (and refused when they are bad), the C++
// decoding of its heads on hand-made maps, detection on a real photograph, and the whole-frame layout's
// handling of the seam.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_pose_estimator.h"
#include "diffusion_facilitator/core/pose/movenet_detector.h"
#include "pose_test_support.h"

namespace diffusion_facilitator {
namespace {

namespace fs = std::filesystem;

// ---- the model files and the graph -------------------------------------------------------------------

TEST(MoveNetModel, MissingFileIsNamedWithItsChecksum) {
  const fs::path dir = fs::temp_directory_path() / ("df_movenet_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const ModelFiles files = defaultMoveNetFiles(dir.string());
  try {
    MoveNetDetector detector(files, MoveNetDetectorOptions{});
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("MoveNet"), std::string::npos) << what;
    EXPECT_NE(what.find(files.topology_path), std::string::npos) << what;
    EXPECT_NE(what.find(files.topology_sha256), std::string::npos) << what;
    EXPECT_NE(what.find("install-models.sh"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

TEST(MoveNetModel, TruncatedWeightsWithoutChecksumAreRefused) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  const fs::path dir = fs::temp_directory_path() / ("df_movenet_trunc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const ModelFiles installed = defaultMoveNetFiles();
  fs::copy_file(installed.topology_path, dir / "movenet-multipose.json");
  fs::copy_file(installed.weights_path, dir / "movenet-multipose.bin");
  fs::resize_file(dir / "movenet-multipose.bin", 5000000);
  ModelFiles files = defaultMoveNetFiles(dir.string());
  files.weights_sha256.clear();  // a user's own copy: no pinned checksum, the manifest's size still holds
  EXPECT_THROW(MoveNetDetector(files, MoveNetDetectorOptions{}), FormatError);
  fs::remove_all(dir);
}

TEST(MoveNetModel, BuildsTheTrunkAndHeadsAtAnyMultipleOf32) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  TfjsGraphModel model(defaultMoveNetFiles(), {"MoveNet",
                                               "StatefulPartitionedCall/sub_1",
                                               {"center_0/", "kpt_regress_0/", "kpt_heatmap_0/", "kpt_offset_0/",
                                                "box_scale_0/", "box_offset_0/"}});
  EXPECT_EQ(model.outputStride(), 4);
  EXPECT_GT(model.layerCount(), 100);
  for (const cv::Size& input : {cv::Size(256, 256), cv::Size(512, 128)}) {
    const cv::Mat blob(std::vector<int>{1, 3, input.height, input.width}, CV_32F, cv::Scalar(0.0f));
    const std::vector<cv::Mat> heads = model.forward(blob);
    ASSERT_EQ(heads.size(), 6u);
    const int channels[] = {1, 34, 17, 34, 2, 2};
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(heads[i].size[1], channels[i]) << "head " << i;
      EXPECT_EQ(heads[i].size[2], input.height / 4) << "head " << i;
      EXPECT_EQ(heads[i].size[3], input.width / 4) << "head " << i;
    }
  }
}

TEST(MoveNetModel, AnInputSizeTheFpnCannotTakeIsAConfigError) {
  MoveNetDetectorOptions o;
  o.input_width = 300;  // checked before the files are read
  EXPECT_THROW(MoveNetDetector(defaultMoveNetFiles("/no/such/dir"), o), ConfigError);
}

// ---- the decoder on hand-made maps --------------------------------------------------------------------

// Heads of a 16 x 24 grid (stride 4) holding people whose centre cell, regressed keypoints and heatmap peaks
// are given; the offsets put every keypoint a quarter cell down and right of its peak cell.
struct FixtureHeads {
  static constexpr int kH = 16, kW = 24;
  std::vector<float> centers, regress, heat, offsets, box_scale, box_offset;
  FixtureHeads()
      : centers(kH * kW, -8.0f),
        regress(34 * kH * kW, 0.0f),
        heat(17 * kH * kW, -8.0f),
        offsets(34 * kH * kW, 0.25f),
        box_scale(2 * kH * kW, 0.0f),
        box_offset(2 * kH * kW, 0.0f) {}
  float& at(std::vector<float>& v, int c, int y, int x) { return v[(c * kH + y) * kW + x]; }
  // A person centred at (cy, cx) whose keypoint j sits at (cy + dy[j], cx + dx[j]) cells, in a box of 12
  // cells around the centre.
  void addPerson(int cy, int cx, float center_logit, const std::vector<int>& dy, const std::vector<int>& dx) {
    at(centers, 0, cy, cx) = center_logit;
    at(box_scale, 0, cy, cx) = 12.0f;
    at(box_scale, 1, cy, cx) = 12.0f;
    for (int j = 0; j < 17; ++j) {
      at(regress, 2 * j, cy, cx) = static_cast<float>(dy[j]);
      at(regress, 2 * j + 1, cy, cx) = static_cast<float>(dx[j]);
      at(heat, j, cy + dy[j], cx + dx[j]) = 4.0f;
    }
  }
  MoveNetMaps maps() {
    return {
        kH, kW, 4, centers.data(), regress.data(), heat.data(), offsets.data(), box_scale.data(), box_offset.data()};
  }
};

std::vector<int> spread(int base) {
  std::vector<int> v(17);
  for (int j = 0; j < 17; ++j) v[j] = base + (j % 5) - 2;
  return v;
}

TEST(MoveNetDecoder, SnapsEachRegressedKeypointToItsHeatmapPeakAndOffset) {
  FixtureHeads f;
  f.addPerson(8, 6, 3.0f, spread(0), spread(1));
  f.addPerson(8, 18, 2.0f, spread(1), spread(0));
  const std::vector<MoveNetPose> poses = decodeMoveNetPoses(f.maps(), MoveNetDecoderOptions{});
  // The two centres, strongest first; like the graph, the decoder also reports the flat background's cells
  // (each its window's maximum) up to max_poses, with scores the detector's min_pose_score drops.
  ASSERT_EQ(poses.size(), 6u);
  for (std::size_t p = 2; p < poses.size(); ++p) EXPECT_LT(poses[p].score, 1e-3);
  const std::vector<int> dy0 = spread(0), dx0 = spread(1);
  for (int j = 0; j < 17; ++j) {
    EXPECT_NEAR(poses[0].keypoints[j].y, (8 + dy0[j] + 0.25) * 4, 1e-4) << j;
    EXPECT_NEAR(poses[0].keypoints[j].x, (6 + dx0[j] + 0.25) * 4, 1e-4) << j;
    // The peak's sigmoid (0.982) at the regressed position: the Gaussian's weight is 1.
    EXPECT_NEAR(poses[0].keypoints[j].confidence, 1.0 / (1.0 + std::exp(-4.0)), 1e-4) << j;
  }
  EXPECT_NEAR(poses[0].score, 1.0 / (1.0 + std::exp(-3.0)) / (1.0 + std::exp(-4.0)), 1e-4);
  EXPECT_NEAR(poses[1].keypoints[0].x, (18 + spread(0)[0] + 0.25) * 4, 1e-4);
}

TEST(MoveNetDecoder, AKeypointFarFromItsRegressionScoresLowAndMaxPosesCaps) {
  FixtureHeads f;
  f.addPerson(8, 12, 3.0f, spread(0), spread(0));
  // The nose's peak moved 5 cells away from where the centre regresses it: the Gaussian weight
  // exp(-25 / (16 * 0.3)) = 0.005 leaves it below the graph's floor, so it does not count.
  f.at(f.heat, 0, 8 + spread(0)[0], 12 + spread(0)[0]) = -8.0f;
  f.at(f.heat, 0, 8 + spread(0)[0], 12 + spread(0)[0] + 5) = 4.0f;
  const std::vector<MoveNetPose> poses = decodeMoveNetPoses(f.maps(), MoveNetDecoderOptions{});
  ASSERT_FALSE(poses.empty());
  EXPECT_EQ(poses[0].keypoints[0].confidence, 0.0);
  EXPECT_GT(poses[0].keypoints[1].confidence, 0.9);

  FixtureHeads two;
  two.addPerson(8, 6, 3.0f, spread(0), spread(0));
  two.addPerson(8, 18, 2.0f, spread(0), spread(0));
  MoveNetDecoderOptions one;
  one.max_poses = 1;
  const std::vector<MoveNetPose> capped = decodeMoveNetPoses(two.maps(), one);
  ASSERT_EQ(capped.size(), 1u);
  EXPECT_NEAR(capped[0].keypoints[0].x, (6 + spread(0)[0] + 0.25) * 4, 1e-4);  // the stronger one
}

TEST(MoveNetDecoder, BadMapsAreRefused) {
  FixtureHeads f;
  MoveNetMaps bad = f.maps();
  bad.offsets = nullptr;
  EXPECT_THROW(decodeMoveNetPoses(bad, MoveNetDecoderOptions{}), InputError);
  bad = f.maps();
  bad.width = 0;
  EXPECT_THROW(decodeMoveNetPoses(bad, MoveNetDecoderOptions{}), InputError);
}

// ---- a real photograph ------------------------------------------------------------------------------

TEST(MoveNetDetectorTest, FindsThePeopleInRealPhotosWithinTolerance) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  DF_SKIP_WITHOUT_OPENCV_DOC();
  // Each labelled photo alone, fitted into a 256x256 input (hand labels in test/data/pose).
  MoveNetDetector detector(defaultMoveNetFiles(), MoveNetDetectorOptions{});
  for (const test::LabelledPhoto& photo : test::loadLabels()) {
    const cv::Mat image = cv::imread(photo.file, cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty());
    const auto result = detector.detect({image});
    ASSERT_EQ(result.size(), 1u);
    for (const auto& person : photo.people) {
      int best_within = 0;
      for (const DetectedPose& pose : result[0]) {
        int within = 0;
        for (const auto& [index, xy] : person.keypoints) {
          const Keypoint& k = pose.keypoints[index];
          if (k.valid() && std::hypot(k.x - xy.x, k.y - xy.y) <= 20.0) ++within;
        }
        best_within = std::max(best_within, within);
      }
      std::printf("%s: %d of %zu labelled keypoints within 20 px\n", person.name.c_str(), best_within,
                  person.keypoints.size());
      EXPECT_GE(best_within, 13) << person.name;
    }
  }
}

TEST(MoveNetDetectorTest, NobodyInAnEmptyScene) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  MoveNetDetector detector(defaultMoveNetFiles(), MoveNetDetectorOptions{});
  cv::Mat wall(300, 400, CV_8UC3);
  cv::randn(wall, cv::Scalar(180, 170, 160), cv::Scalar(3, 3, 3));
  const auto result = detector.detect({wall});
  ASSERT_EQ(result.size(), 1u);
  EXPECT_TRUE(result[0].empty());
}

// ---- the whole-frame layout ---------------------------------------------------------------------------

// Reports, for any input, the poses it was given (in network pixels) and remembers the input.
class ScriptedDetector : public ImagePoseDetector {
 public:
  ScriptedDetector(cv::Size input, std::vector<DetectedPose> poses) : input_(input), poses_(std::move(poses)) {}
  std::vector<std::vector<DetectedPose>> detect(const std::vector<cv::Mat>& images) override {
    last_ = images.front().clone();
    return {poses_};
  }
  cv::Size preferredInputSize() const override { return input_; }
  std::string name() const override { return "scripted"; }
  cv::Mat last_;

 private:
  cv::Size input_;
  std::vector<DetectedPose> poses_;
};

DetectedPose poseAt(double x, double y, double score) {
  DetectedPose p;
  p.score = score;
  for (int j : {kNose, kNeck, kRShoulder, kLShoulder, kMidHip}) p.keypoints[j] = {x + j % 3, y + j, 0.8};
  return p;
}

TEST(EquirectPoseEstimator, KeepsOneCopyOfAPersonAtTheSeamAndMapsToFramePixels) {
  // 512x128 network: 448 frame columns (scale 448/1920) between two 32-column wrap paddings.
  const double scale = 448.0 / 1920.0;
  std::vector<DetectedPose> poses = {
      poseAt(28.0, 60.0, 0.50),   // a person at the seam, seen in the left padding ...
      poseAt(476.4, 60.0, 0.45),  // ... and again at the right edge (not exactly 448 px further)
      poseAt(200.0, 50.0, 0.40),  // someone else
  };
  auto scripted = std::make_unique<ScriptedDetector>(cv::Size(512, 128), poses);
  ScriptedDetector* detector = scripted.get();
  EquirectPoseEstimator estimator(std::move(scripted), EquirectPoseOptions{});
  cv::Mat frame(960, 1920, CV_8UC3, cv::Scalar(10, 20, 30));
  frame.colRange(0, 10).setTo(cv::Scalar(255, 255, 255));  // the seam's first columns, found in the padding
  const PeopleFrame out = estimator.estimate(frame, 1.5);
  ASSERT_EQ(detector->last_.size(), cv::Size(512, 128));
  // The padding holds the columns from across the seam: the frame's first column lands at column 32.
  EXPECT_GT(detector->last_.at<cv::Vec3b>(64, 32)[0], 100);
  EXPECT_LT(detector->last_.at<cv::Vec3b>(64, 31)[0], 100);
  EXPECT_EQ(out.image_width, 1920);
  EXPECT_EQ(out.stamp, 1.5);
  ASSERT_EQ(out.people.size(), 2u);
  // The stronger copy, wrapped to the frame's far side; the band is centred on the horizon.
  const double band_rows = 128 / scale, top = std::round(480 - band_rows / 2);
  const Keypoint& nose = out.people[0].keypoints[kNose];
  EXPECT_NEAR(nose.x, 1920 + (28.0 - 32 + 0.5) / scale - 0.5, 1e-6);
  EXPECT_NEAR(nose.y, top + (60.0 + 0.5) * (band_rows / 128.0) - 0.5, 0.5);
  EXPECT_NEAR(out.people[1].keypoints[kNose].x, (200.0 - 32 + 0.5) / scale - 0.5, 1e-6);
  EXPECT_THROW(estimator.estimate(cv::Mat(480, 640, CV_8UC3), 0.0), InputError);
}

TEST(EquirectPoseEstimator, RefusesPaddingThatLeavesNoRoom) {
  EXPECT_THROW(EquirectPoseEstimator(std::make_unique<ScriptedDetector>(cv::Size(96, 64), std::vector<DetectedPose>{}),
                                     EquirectPoseOptions{40, 0.0, 0.0, 3}),
               ConfigError);
}

}  // namespace
}  // namespace diffusion_facilitator
