// PoseNet: building the network from the TFJS files (and refusing bad ones), the multi-person decoder on
// hand-made output maps, and detection on a real photograph.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/posenet_detector.h"
#include "diffusion_facilitator/core/pose/sha256.h"
#include "pose_test_support.h"

namespace diffusion_facilitator {
namespace {

namespace fs = std::filesystem;

// ---- checksums and model files ----------------------------------------------------------------------

TEST(PoseNetSha256, MatchesKnownDigests) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Longer than one block, with the length spilling into a second padding block.
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

class PoseNetFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("df_posenet_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PoseNetFilesTest, MissingFileErrorNamesFileAndExpectedChecksum) {
  const ModelFiles files = defaultPoseNetFiles(dir_.string());
  try {
    PoseNetModel model(files);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(files.topology_path), std::string::npos) << what;
    EXPECT_NE(what.find(files.topology_sha256), std::string::npos) << what;
    EXPECT_NE(what.find("install-models.sh"), std::string::npos) << what;
  }
}

TEST_F(PoseNetFilesTest, CorruptFileErrorNamesFileAndExpectedChecksum) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  const ModelFiles installed = defaultPoseNetFiles();
  fs::copy_file(installed.topology_path, dir_ / "posenet.json");
  fs::copy_file(installed.weights_path, dir_ / "posenet.bin");
  {  // flip one byte in the middle of the weights
    std::fstream f(dir_ / "posenet.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(1000000);
    f.put('\x7f');
  }
  const ModelFiles files = defaultPoseNetFiles(dir_.string());
  try {
    PoseNetModel model(files);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(files.weights_path), std::string::npos) << what;
    EXPECT_NE(what.find(files.weights_sha256), std::string::npos) << what;
  }
}

TEST_F(PoseNetFilesTest, TruncatedWeightsWithoutChecksumAreRefused) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  const ModelFiles installed = defaultPoseNetFiles();
  fs::copy_file(installed.topology_path, dir_ / "posenet.json");
  fs::copy_file(installed.weights_path, dir_ / "posenet.bin");
  fs::resize_file(dir_ / "posenet.bin", 4000000);
  ModelFiles files = defaultPoseNetFiles(dir_.string());
  files.weights_sha256.clear();  // a user's own conversion: no pinned checksum, the size check still holds
  EXPECT_THROW(PoseNetModel model(files), FormatError);
}

TEST(PoseNetModelTest, BuildsAndRunsABatch) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  PoseNetModel model(defaultPoseNetFiles());
  EXPECT_EQ(model.outputStride(), 16);
  EXPECT_GT(model.layerCount(), 50);
  const cv::Mat blob(std::vector<int>{2, 3, 257, 321}, CV_32F, cv::Scalar(0.0f));
  const PoseNetModel::Outputs out = model.forward(blob);
  ASSERT_EQ(out.heatmaps.dims, 4);
  EXPECT_EQ(out.heatmaps.size[0], 2);
  EXPECT_EQ(out.heatmaps.size[1], 17);
  EXPECT_EQ(out.heatmaps.size[2], 17);  // (257 - 1) / 16 + 1
  EXPECT_EQ(out.heatmaps.size[3], 21);
  EXPECT_EQ(out.offsets.size[1], 34);
  EXPECT_EQ(out.displacement_fwd.size[1], 32);
  EXPECT_EQ(out.displacement_bwd.size[1], 32);
  // An input side the padding cannot express is an error, not a silently shifted result.
  const cv::Mat bad(std::vector<int>{1, 3, 256, 256}, CV_32F, cv::Scalar(0.0f));
  EXPECT_THROW(model.forward(bad), InputError);
}

TEST(PoseNetDetectorTest, RejectsInputSizeTheNetworkCannotTake) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  PoseNetDetectorOptions o;
  o.input_width = 256;
  EXPECT_THROW(PoseNetDetector(defaultPoseNetFiles(), o), ConfigError);
}

// ---- decoder on hand-made maps ----------------------------------------------------------------------

// Output maps of a 10 x 10 grid (stride 16) holding given COCO-17 poses: each part's heatmap is high at
// its cell, offsets point from the cell to the exact position and the displacement fields of every edge
// point from each part to its neighbour in the tree.
struct FixtureMaps {
  static constexpr int kSize = 10, kStride = 16;
  std::vector<float> heat, offsets, fwd, bwd;
  FixtureMaps()
      : heat(17 * kSize * kSize, -8.0f),
        offsets(34 * kSize * kSize, 0.0f),
        fwd(32 * kSize * kSize, 0.0f),
        bwd(32 * kSize * kSize, 0.0f) {}
  static int at(int c, int y, int x) { return (c * kSize + y) * kSize + x; }
  void addPose(const std::array<cv::Point2d, 17>& parts, float logit) {
    auto cell = [](const cv::Point2d& p) {
      return cv::Point(int(std::lround(p.x / kStride)), int(std::lround(p.y / kStride)));
    };
    for (int k = 0; k < 17; ++k) {
      const cv::Point c = cell(parts[k]);
      heat[at(k, c.y, c.x)] = logit;
      offsets[at(k, c.y, c.x)] = float(parts[k].y - c.y * kStride);
      offsets[at(k + 17, c.y, c.x)] = float(parts[k].x - c.x * kStride);
    }
    const auto& tree = poseNetPartTree();
    for (int e = 0; e < 16; ++e) {
      const auto [parent, child] = tree[e];
      const cv::Point pc = cell(parts[parent]), cc = cell(parts[child]);
      fwd[at(e, pc.y, pc.x)] = float(parts[child].y - parts[parent].y);
      fwd[at(e + 16, pc.y, pc.x)] = float(parts[child].x - parts[parent].x);
      bwd[at(e, cc.y, cc.x)] = float(parts[parent].y - parts[child].y);
      bwd[at(e + 16, cc.y, cc.x)] = float(parts[parent].x - parts[child].x);
    }
  }
  PoseNetMaps maps() const { return {kSize, kSize, heat.data(), offsets.data(), fwd.data(), bwd.data()}; }
};

// A small upright COCO-17 figure with its nose at (x, y); parts spread over separate cells.
std::array<cv::Point2d, 17> figure(double x, double y) {
  const double dx[17] = {0, 5, -5, 12, -12, 16, -16, 22, -22, 26, -26, 12, -12, 13, -13, 14, -14};
  const double dy[17] = {0, -4, -4, -1, -1, 18, 18, 40, 40, 62, 62, 70, 70, 100, 100, 130, 130};
  std::array<cv::Point2d, 17> p;
  for (int k = 0; k < 17; ++k) p[k] = {x + dx[k], y + dy[k]};
  return p;
}

TEST(PoseNetDecoder, DecodesTwoPeopleFromHandMadeMaps) {
  FixtureMaps f;
  const auto a = figure(35.3, 10.7), b = figure(110.2, 12.4);
  f.addPose(a, 4.0f);
  f.addPose(b, 3.0f);
  PoseNetDecoderOptions o;
  o.nms_radius = 10.0;
  const std::vector<PoseNetPose> poses = decodePoseNetPoses(f.maps(), o);
  ASSERT_EQ(poses.size(), 2u);
  // Strongest first; every part back at its exact position (offsets refine the cells).
  for (int i = 0; i < 2; ++i) {
    const auto& truth = i == 0 ? a : b;
    for (int k = 0; k < 17; ++k) {
      SCOPED_TRACE("pose " + std::to_string(i) + " part " + std::to_string(k));
      EXPECT_NEAR(poses[i].keypoints[k].x, truth[k].x, 1e-4);
      EXPECT_NEAR(poses[i].keypoints[k].y, truth[k].y, 1e-4);
      EXPECT_NEAR(poses[i].keypoints[k].confidence, 1.0 / (1.0 + std::exp(i == 0 ? -4.0 : -3.0)), 1e-6);
    }
  }
  EXPECT_GT(poses[0].score, poses[1].score);
}

TEST(PoseNetDecoder, SuppressesSeedsOfAPersonAlreadyDecoded) {
  // Every part of one person is a seed; all but the strongest fall inside the NMS radius of the pose it
  // starts, so exactly one pose comes out.
  FixtureMaps f;
  f.addPose(figure(60.0, 10.0), 4.0f);
  const std::vector<PoseNetPose> poses = decodePoseNetPoses(f.maps(), PoseNetDecoderOptions{});
  EXPECT_EQ(poses.size(), 1u);
}

TEST(PoseNetDecoder, NobodyInEmptyMapsAndBadMapsAreRefused) {
  FixtureMaps f;
  EXPECT_TRUE(decodePoseNetPoses(f.maps(), PoseNetDecoderOptions{}).empty());
  PoseNetMaps bad = f.maps();
  bad.offsets = nullptr;
  EXPECT_THROW(decodePoseNetPoses(bad, PoseNetDecoderOptions{}), InputError);
  bad = f.maps();
  bad.width = 0;
  EXPECT_THROW(decodePoseNetPoses(bad, PoseNetDecoderOptions{}), InputError);
}

// ---- a real photograph ------------------------------------------------------------------------------

TEST(PoseNetDetectorTest, FindsThePersonInARealPhotoWithinTolerance) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  DF_SKIP_WITHOUT_OPENCV_DOC();
  // The thrower of basketball1.png (hand labels in test/data/pose), in a single 513x385 run.
  const auto photos = test::loadLabels();
  const test::LabelledPhoto& photo = photos.at(1);
  const cv::Mat image = cv::imread(photo.file, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  PoseNetDetectorOptions o;
  o.input_width = 513;
  o.input_height = 385;
  PoseNetDetector detector(defaultPoseNetFiles(), o);
  const auto result = detector.detect({image});
  ASSERT_EQ(result.size(), 1u);
  ASSERT_FALSE(result[0].empty());
  const DetectedPose& best = result[0].front();
  int within = 0;
  for (const auto& [index, xy] : photo.people.at(0).keypoints) {
    const Keypoint& k = best.keypoints[index];
    const double e = k.valid() ? std::hypot(k.x - xy.x, k.y - xy.y) : 1e9;
    std::printf("  %-10s error %.1f px\n", formatInfo(KeypointFormat::kBody25).joint_names[index].c_str(), e);
    if (e <= 20.0) ++within;
  }
  EXPECT_GE(within, 13) << "of " << photo.people.at(0).keypoints.size() << " labelled keypoints within 20 px";
  // BODY_25 from COCO-17: Neck and MidHip synthesised, feet absent.
  EXPECT_TRUE(best.keypoints[kNeck].valid());
  EXPECT_TRUE(best.keypoints[kMidHip].valid());
  EXPECT_FALSE(best.keypoints[kLBigToe].valid());
}

TEST(PoseNetDetectorTest, NobodyInAnEmptyScene) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  PoseNetDetector detector(defaultPoseNetFiles(), PoseNetDetectorOptions{});
  cv::Mat wall(300, 400, CV_8UC3, cv::Scalar(180, 170, 160));
  cv::randn(wall, cv::Scalar(180, 170, 160), cv::Scalar(3, 3, 3));
  const auto result = detector.detect({wall});
  ASSERT_EQ(result.size(), 1u);
  EXPECT_TRUE(result[0].empty());
}

TEST(PoseNetDetectorTest, RejectsWrongImageTypes) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  PoseNetDetector detector(defaultPoseNetFiles(), PoseNetDetectorOptions{});
  EXPECT_THROW(detector.detect({cv::Mat()}), InputError);
  EXPECT_THROW(detector.detect({cv::Mat(100, 100, CV_8UC1, cv::Scalar(0))}), InputError);
  EXPECT_THROW(detector.detect({cv::Mat(100, 100, CV_32FC3, cv::Scalar(0))}), InputError);
  EXPECT_THROW(detector.detect({cv::Mat(100, 100, CV_8UC3), cv::Mat(90, 100, CV_8UC3)}), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
