// The ROS layer's plain parts, without a master: image codecs, action conversions, the recorded pose
// backend and the two factories the nodes get their engines from.
#include <gtest/gtest.h>

#include <filesystem>

#include <sensor_msgs/image_encodings.h>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"
#include "diffusion_facilitator/core/estimation/recorded_pose_estimator.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/ros/action_conversions.h"
#include "diffusion_facilitator/ros/image_codec.h"
#include "diffusion_facilitator/ros/latency_stats.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

cv::Mat testFrame(int w = 64, int h = 32) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::circle(m, {w / 2, h / 2}, h / 4, cv::Scalar(200, 100, 50), cv::FILLED);
  return m;
}

fs::path recordedFolder() {
  const fs::path dir = fs::temp_directory_path() / ("df_recorded_" + std::to_string(::getpid()));
  std::vector<PeopleFrame> frames(3);
  for (int i = 0; i < 3; ++i) {
    Person p;
    p.id = 7;
    p.role = Role::kFacilitator;
    p.keypoints[kNeck] = {100.0 + i, 50.0, 0.9};
    frames[i].people.push_back(p);
  }
  writeOpenPoseJsonFolder(dir.string(), frames);
  return dir;
}

}  // namespace

TEST(RosImageCodec, RawRoundTripAndBadSizes) {
  const cv::Mat frame = testFrame();
  sensor_msgs::Image msg = *toImageMsg(frame, std_msgs::Header());
  EXPECT_EQ(cv::norm(decodeImage(msg), frame, cv::NORM_INF), 0.0);
  sensor_msgs::Image short_data = msg;
  short_data.data.resize(short_data.data.size() / 2);
  EXPECT_THROW(decodeImage(short_data), InputError);
  sensor_msgs::Image bad_step = msg;
  bad_step.step = 10;
  EXPECT_THROW(decodeImage(bad_step), InputError);
  sensor_msgs::Image bad_encoding = msg;
  bad_encoding.encoding = "nonsense";
  EXPECT_THROW(decodeImage(bad_encoding), InputError);
  sensor_msgs::Image empty;
  EXPECT_THROW(decodeImage(empty), InputError);
  // rgb8 and mono8 become BGR.
  cv::Mat gray(8, 16, CV_8UC1, cv::Scalar(77));
  sensor_msgs::Image mono;
  mono.width = 16;
  mono.height = 8;
  mono.step = 16;
  mono.encoding = sensor_msgs::image_encodings::MONO8;
  mono.data.assign(gray.data, gray.data + gray.total());
  const cv::Mat bgr = decodeImage(mono);
  EXPECT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(3, 3), cv::Vec3b(77, 77, 77));
}

TEST(RosImageCodec, JpegRoundTripAndCorruptData) {
  const cv::Mat frame = testFrame();
  const sensor_msgs::CompressedImage msg = toCompressedMsg(frame, std_msgs::Header(), 95);
  EXPECT_EQ(msg.format, "bgr8; jpeg compressed bgr8");
  const cv::Mat back = decodeCompressedImage(msg);
  ASSERT_EQ(back.size(), frame.size());
  EXPECT_LT(cv::norm(back, frame, cv::NORM_L1) / frame.total(), 10.0);
  sensor_msgs::CompressedImage corrupt = msg;
  for (std::size_t i = 0; i < corrupt.data.size(); ++i) corrupt.data[i] = static_cast<unsigned char>(i * 31);
  EXPECT_THROW(decodeCompressedImage(corrupt), InputError);
  EXPECT_THROW(decodeCompressedImage(sensor_msgs::CompressedImage()), InputError);
  // A JPEG cut in half decodes in OpenCV (grey rows, a warning on stderr only); pose_node must skip it.
  sensor_msgs::CompressedImage truncated = msg;
  truncated.data.resize(truncated.data.size() / 2);
  try {
    decodeCompressedImage(truncated);
    ADD_FAILURE() << "a truncated JPEG was decoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  sensor_msgs::CompressedImage padded = msg;  // zero padding after the end-of-image marker is harmless
  padded.data.insert(padded.data.end(), 16, 0);
  EXPECT_EQ(decodeCompressedImage(padded).size(), frame.size());
  EXPECT_THROW(toCompressedMsg(cv::Mat(), std_msgs::Header()), InputError);
}

TEST(RosImageCodec, ReducedJpegDecodeIsTheAreaAverageAtAQuarterOfTheCost) {
  EXPECT_EQ(jpegReductionFor(1920, 960, 128), 4);  // 480x240: the raw observation's 128 fits
  EXPECT_EQ(jpegReductionFor(1920, 960, 64), 8);
  EXPECT_EQ(jpegReductionFor(1920, 960, 600), 1);
  EXPECT_EQ(jpegReductionFor(0, 0, 128), 1);  // size unknown: decode whole
  cv::Mat frame(960, 1920, CV_8UC3);
  cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(frame, frame, cv::Size(0, 0), 3.0);
  const sensor_msgs::CompressedImage msg = toCompressedMsg(frame, std_msgs::Header(), 90);
  const cv::Mat quarter = decodeCompressedImage(msg, 4);
  ASSERT_EQ(quarter.size(), cv::Size(480, 240));
  // What the raw observation makes of either: the same 128x128 image within a grey level or two.
  cv::Mat from_full, from_quarter;
  cv::resize(decodeCompressedImage(msg), from_full, cv::Size(128, 128), 0, 0, cv::INTER_AREA);
  cv::resize(quarter, from_quarter, cv::Size(128, 128), 0, 0, cv::INTER_AREA);
  EXPECT_LT(cv::norm(from_full, from_quarter, cv::NORM_L1) / (128.0 * 128 * 3), 2.0);
  EXPECT_THROW(decodeCompressedImage(msg, 3), InputError);
}

TEST(RosActionConversions, RoundTripKeepsStepsJointsAndCurrentPose) {
  PolicyPrediction p;
  p.joints = {kNeck, kRWrist};
  p.dx.resize(2, 2);
  p.dy.resize(2, 2);
  p.dx << 1, 2, 3, 4;
  p.dy << -1, -2, -3, -4;
  PeopleFrame people;
  people.image_width = 1920;
  people.image_height = 960;
  Person f;
  f.role = Role::kFacilitator;
  f.keypoints[kNeck] = {500.0, 400.0, 0.8};
  people.people.push_back(f);
  std_msgs::Header header;
  header.stamp = ros::Time(12.5);
  const FacilitatorAction msg = toActionMsg(p, people, header, 1.0 / 30);
  ASSERT_EQ(msg.joint_names, (std::vector<std::string>{"Neck", "RWrist"}));
  EXPECT_EQ(msg.steps, 2u);
  // The prediction is cumulative, the message per step (row-major: step 1, joint 0 moved 3 - 1).
  EXPECT_FLOAT_EQ(msg.dx[1 * 2 + 0], 2.0f);
  EXPECT_FLOAT_EQ(msg.dx[0 * 2 + 1], 2.0f);
  EXPECT_FLOAT_EQ(msg.current[0].x, 500.0f);
  EXPECT_FLOAT_EQ(msg.current[1].confidence, 0.0f);  // RWrist unknown
  const RetargetInput in = fromActionMsg(msg);
  EXPECT_DOUBLE_EQ(in.stamp, 12.5);
  EXPECT_EQ(in.joints, p.joints);
  // Summed over the steps, the message gives back the cumulative chunk.
  Eigen::MatrixXf cum_dx = in.dx, cum_dy = in.dy;
  for (Eigen::Index s = 1; s < cum_dx.rows(); ++s) {
    cum_dx.row(s) += cum_dx.row(s - 1);
    cum_dy.row(s) += cum_dy.row(s - 1);
  }
  EXPECT_TRUE(cum_dx.isApprox(p.dx));
  EXPECT_TRUE(cum_dy.isApprox(p.dy));
  // No facilitator: every current keypoint unknown.
  people.people.clear();
  const FacilitatorAction lost = toActionMsg(p, people, header, 1.0 / 30);
  for (const auto& k : lost.current) EXPECT_EQ(k.confidence, 0.0f);
}

TEST(RosActionConversions, InconsistentMessagesAreInputErrors) {
  FacilitatorAction msg;
  msg.joint_names = {"Neck"};
  msg.current.resize(1);
  msg.steps = 2;
  msg.dx = {0.0f};
  msg.dy = {0.0f};
  EXPECT_THROW(fromActionMsg(msg), InputError);
  msg.steps = 1;
  msg.joint_names = {"Tail"};
  EXPECT_THROW(fromActionMsg(msg), InputError);
  PolicyPrediction bad;
  bad.joints = {kNeck};
  bad.dx = Eigen::MatrixXf::Zero(1, 2);
  bad.dy = Eigen::MatrixXf::Zero(1, 2);
  EXPECT_THROW(toActionMsg(bad, PeopleFrame(), std_msgs::Header(), 0.03), InputError);
}

TEST(RosRecordedPose, MatchesFramesByStampAndScalesToTheFrame) {
  const fs::path dir = recordedFolder();
  RecordedPoseOptions o;
  o.source = dir.string();
  o.fps = 10.0;
  o.start_stamp = 100.0;
  RecordedPoseEstimator est(o);
  EXPECT_EQ(est.frameCount(), 3u);
  const cv::Mat half = testFrame(960, 480);  // recording in 1920x960 pixels
  PeopleFrame f = est.estimate(half, 100.2);
  ASSERT_EQ(f.people.size(), 1u);
  EXPECT_EQ(f.frame_index, 2);
  EXPECT_DOUBLE_EQ(f.people[0].keypoints[kNeck].x, 51.0);  // (100 + 2) * 0.5
  EXPECT_EQ(f.image_width, 960);
  EXPECT_TRUE(est.estimate(half, 100.5).people.empty());  // past the end, no loop
  EXPECT_THROW(est.estimate(cv::Mat(10, 10, CV_8UC1), 100.0), InputError);
  fs::remove_all(dir);
}

TEST(RosRecordedPose, OrderMatchingAndLooping) {
  const fs::path dir = recordedFolder();
  RecordedPoseOptions o;
  o.source = dir.string();
  o.match = "order";
  o.loop = true;
  RecordedPoseEstimator est(o);
  const cv::Mat frame = testFrame(1920, 960);
  std::vector<long long> indices;
  for (int i = 0; i < 5; ++i) indices.push_back(est.estimate(frame, 0.0).frame_index);
  EXPECT_EQ(indices, (std::vector<long long>{0, 1, 2, 0, 1}));
  fs::remove_all(dir);
}

TEST(RosFactories, PoseBackendsAndErrors) {
  const fs::path dir = recordedFolder();
  ConfigNode config = ConfigNode::fromString("pose: {backend: recorded, recorded: {source: " + dir.string() + "}}");
  EXPECT_NE(makePoseEstimator(config.child("pose")), nullptr);
  EXPECT_THROW(makePoseEstimator(ConfigNode::fromString("pose: {backend: magic}").child("pose")), ConfigError);
  EXPECT_THROW(
      makePoseEstimator(ConfigNode::fromString("pose: {backend: recorded, recorded: {source: ''}}").child("pose")),
      ConfigError);
  EXPECT_THROW(makePoseEstimator(
                   ConfigNode::fromString("pose: {backend: recorded, recorded: {source: /nonexistent}}").child("pose")),
               FormatError);
  EXPECT_THROW(makePoseEstimator(ConfigNode::fromString("pose: {backend: recorded, recorded: {source: " + dir.string() +
                                                        ", match: nearest}}")),
               ConfigError);
  fs::remove_all(dir);
}

TEST(RosLatencyStats, MedianAndPercentile) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  const LatencySummary s = summarizeLatencies(v);
  EXPECT_EQ(s.count, 100u);
  EXPECT_DOUBLE_EQ(s.median, 50.5);
  EXPECT_NEAR(s.p95, 95.05, 1e-9);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_EQ(summarizeLatencies({}).count, 0u);
}
