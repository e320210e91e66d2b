// Tracking: stable ids by azimuth and skeleton distance, the facilitator role from configuration, kept
// through short gaps; also the recorded backend, the check of recorded People messages and the factory.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"
#include "diffusion_facilitator/core/estimation/recorded_pose_estimator.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"
#include "diffusion_facilitator/core/pose/recorded_people_filter.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "pose_test_support.h"

namespace diffusion_facilitator {
namespace {

namespace fs = std::filesystem;
constexpr int kW = 1920, kH = 960;

Person personAt(double x, double y = 430.0) {
  const EquirectGeometry g(kW, kH);
  Person p;
  const double dx[] = {0, 0, -45, -60, -30, 45, 60, 30, 0};
  const double dy[] = {0, 45, 48, 110, 150, 48, 110, 150, 170};
  for (int k = 0; k < 9; ++k) p.keypoints[k] = {g.wrapX(x + dx[k]), y + dy[k], 0.9};
  return p;
}

PeopleFrame frameOf(double stamp, const std::vector<double>& xs) {
  PeopleFrame f;
  f.stamp = stamp;
  f.image_width = kW;
  f.image_height = kH;
  for (double x : xs) f.people.push_back(personAt(x));
  return f;
}

// Seat azimuth of column x (radians).
double azimuthOf(double x) { return EquirectGeometry(kW, kH).pixelToSpherical(x, 480).azimuth; }

int idNear(const PeopleFrame& f, double x) {
  const EquirectGeometry g(kW, kH);
  for (const Person& p : f.people)
    if (std::abs(g.wrappedDx(p.keypoints[kNeck].x, x)) < 30) return p.id;
  return -100;
}

TEST(PoseTracker, IdsStayWithPeopleAsTheyMoveAndListOrderChanges) {
  PoseTracker tracker(PoseTrackerOptions{});
  const PeopleFrame first = tracker.update(frameOf(0.0, {100, 420, 740, 1060, 1380, 1700}));
  std::set<int> ids;
  for (const Person& p : first.people) ids.insert(p.id);
  EXPECT_EQ(ids.size(), 6u);
  // 30 frames of small motion, with the detection order reversed every other frame.
  std::vector<double> xs = {100, 420, 740, 1060, 1380, 1700};
  for (int i = 1; i <= 30; ++i) {
    for (double& x : xs) x += 1.5;
    std::vector<double> order = xs;
    if (i % 2) std::reverse(order.begin(), order.end());
    const PeopleFrame f = tracker.update(frameOf(i / 30.0, order));
    for (std::size_t j = 0; j < xs.size(); ++j) EXPECT_EQ(idNear(f, xs[j]), first.people[j].id) << "frame " << i;
  }
}

TEST(PoseTracker, PersonWalkingAcrossTheSeamKeepsTheId) {
  PoseTracker tracker(PoseTrackerOptions{});
  const int id = tracker.update(frameOf(0.0, {1900})).people[0].id;
  for (int i = 1; i <= 10; ++i) {
    const PeopleFrame f = tracker.update(frameOf(i * 0.033, {std::fmod(1900 + 5.0 * i, kW)}));
    ASSERT_EQ(f.people.size(), 1u);
    EXPECT_EQ(f.people[0].id, id) << "frame " << i;
  }
}

TEST(PoseTracker, FacilitatorBySeatKeepsRoleAndIdThroughAShortGap) {
  PoseTrackerOptions o;
  o.facilitator_azimuth = azimuthOf(960);  // sits straight ahead
  o.max_gap = 1.0;
  PoseTracker tracker(o);
  PeopleFrame f = tracker.update(frameOf(0.0, {300, 960, 1500}));
  const int facilitator = idNear(f, 960);
  for (const Person& p : f.people) EXPECT_EQ(p.role, p.id == facilitator ? Role::kFacilitator : Role::kParticipant);
  ASSERT_NE(f.facilitator(), nullptr);
  // Missed for 0.6 s (detector lost them), then back a little to the side.
  for (double t = 0.1; t < 0.7; t += 0.1) {
    f = tracker.update(frameOf(t, {300, 1500}));
    EXPECT_EQ(f.facilitator(), nullptr);
  }
  f = tracker.update(frameOf(0.7, {300, 985, 1500}));
  EXPECT_EQ(idNear(f, 985), facilitator);
  ASSERT_NE(f.facilitator(), nullptr);
  EXPECT_EQ(f.facilitator()->id, facilitator);
  EXPECT_EQ(tracker.facilitatorId(), facilitator);
}

TEST(PoseTracker, LongGapStartsANewTrack) {
  PoseTrackerOptions o;
  o.max_gap = 0.5;
  PoseTracker tracker(o);
  const int first = tracker.update(frameOf(0.0, {960})).people[0].id;
  tracker.update(frameOf(0.4, {}));
  tracker.update(frameOf(1.0, {}));
  const int second = tracker.update(frameOf(1.1, {960})).people[0].id;
  EXPECT_NE(first, second);
}

TEST(PoseTracker, FacilitatorById) {
  PoseTrackerOptions o;
  o.facilitator_id = 1;  // the second person that appears
  PoseTracker tracker(o);
  const PeopleFrame f = tracker.update(frameOf(0.0, {300, 960}));
  ASSERT_NE(f.facilitator(), nullptr);
  EXPECT_EQ(f.facilitator()->id, 1);
}

TEST(PoseTracker, NoFacilitatorConfiguredLeavesRolesUnknown) {
  PoseTracker tracker(PoseTrackerOptions{});
  for (const Person& p : tracker.update(frameOf(0.0, {300, 960})).people) EXPECT_EQ(p.role, Role::kUnknown);
}

TEST(PoseTracker, NobodyInTheSeatMeansNoFacilitatorYet) {
  PoseTrackerOptions o;
  o.facilitator_azimuth = azimuthOf(960);
  o.facilitator_azimuth_tolerance = 0.2;
  PoseTracker tracker(o);
  const PeopleFrame f = tracker.update(frameOf(0.0, {300, 1500}));
  EXPECT_EQ(f.facilitator(), nullptr);
  EXPECT_EQ(f.people[0].role, Role::kParticipant);
}

TEST(PoseTracker, BadInput) {
  PoseTrackerOptions both;
  both.facilitator_azimuth = 0.0;
  both.facilitator_id = 2;
  EXPECT_THROW(PoseTracker{both}, ConfigError);
  PoseTracker tracker(PoseTrackerOptions{});
  tracker.update(frameOf(1.0, {300}));
  EXPECT_THROW(tracker.update(frameOf(0.5, {300})), InputError);
  PeopleFrame no_size = frameOf(2.0, {300});
  no_size.image_width = 0;
  EXPECT_THROW(tracker.update(no_size), InputError);
}

// ---- recorded keypoints ------------------------------------------------------------------------------

class PoseRecordedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("df_pose_tracking_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PoseRecordedTest, RecordedBackendReplaysAFolderInOrder) {
  std::vector<PeopleFrame> frames = {frameOf(0, {300}), frameOf(0, {300, 900}), frameOf(0, {})};
  writeOpenPoseJsonFolder((dir_ / "kp").string(), frames);
  RecordedPoseOptions options;
  options.source = (dir_ / "kp").string();
  options.match = "order";
  RecordedPoseEstimator recorded(options);
  EXPECT_EQ(recorded.frameCount(), 3u);
  const cv::Mat frame(kH, kW, CV_8UC3, cv::Scalar(0));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const PeopleFrame f = recorded.estimate(frame, 0.1 * i);
    EXPECT_EQ(f.people.size(), frames[i].people.size());
    EXPECT_EQ(f.frame_index, static_cast<std::int64_t>(i));
    EXPECT_DOUBLE_EQ(f.stamp, 0.1 * i);
    EXPECT_EQ(f.image_width, kW);
    if (!f.people.empty()) {
      EXPECT_NEAR(f.people[0].keypoints[kNeck].x, 300, 1e-3);
    }
  }
  EXPECT_TRUE(recorded.estimate(frame, 1.0).people.empty());  // more video frames than keypoint files
  EXPECT_THROW(recorded.estimate(cv::Mat(10, 10, CV_8UC1), 0.0), InputError);
}

TEST_F(PoseRecordedTest, RecordedBackendReportsMissingAndCorruptFiles) {
  RecordedPoseOptions options;
  options.source = (dir_ / "nowhere").string();
  EXPECT_THROW(RecordedPoseEstimator{options}, FormatError);
  fs::create_directories(dir_ / "bad");
  std::ofstream(dir_ / "bad" / "f_000000000000_keypoints.json") << "{\"people\": [ {\"pose_keypoints_2d\": [1, 2";
  options.source = (dir_ / "bad").string();
  try {
    RecordedPoseEstimator recorded(options);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("f_000000000000_keypoints.json"), std::string::npos) << e.what();
  }
}

// ---- factory -------------------------------------------------------------------------------------------

TEST_F(PoseRecordedTest, FactoryBuildsTheRecordedBackendWithTracking) {
  writeOpenPoseJsonFolder((dir_ / "kp").string(), {frameOf(0, {960, 300}), frameOf(0, {300, 962})});
  ConfigNode config = ConfigNode::fromString(
      "backend: recorded\nrecorded: {source: kp, match: order}\ntracking: {enabled: true, facilitator: "
      "{seat_azimuth_deg: 0}}\n");
  auto estimator = makePoseEstimator(config, dir_.string());
  const PeopleFrame a = estimator->estimate(cv::Mat(), 0.0);
  const PeopleFrame b = estimator->estimate(cv::Mat(), 0.033);
  ASSERT_NE(a.facilitator(), nullptr);
  ASSERT_NE(b.facilitator(), nullptr);
  EXPECT_EQ(a.facilitator()->id, b.facilitator()->id);
  EXPECT_NEAR(b.facilitator()->keypoints[kNeck].x, 962, 1e-3);
}

TEST(PoseFactory, ConfigErrorsNameTheKey) {
  auto expectError = [](const std::string& yaml, const std::string& needle) {
    try {
      makePoseEstimator(ConfigNode::fromString(yaml));
      ADD_FAILURE() << "expected an error for: " << yaml;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("backend: magic\n", "backend");
  expectError("bakend: posenet\n", "bakend");
  expectError("backend: recorded\nrecorded: {}\n", "source");
  expectError("backend: openpose\nopenpose: {model: /no/such/pose.caffemodel, config: /no/such/pose.prototxt}\n",
              "/no/such/pose.caffemodel");
  expectError("backend: openpose\nopenpose: {model: x.onnx, format: COCO-17}\n", "format");
  expectError("backend: recorded\nrecorded: {source: /tmp}\ntracking: {facilitator: {seat_azimuth_deg: 0, id: 1}}\n",
              "facilitator");
  expectError("model_dir: /no/such/models\n", "/no/such/models/movenet-multipose.json");
  expectError("backend: posenet\nmodel_dir: /no/such/models\n", "/no/such/models/posenet.json");
  expectError("movenet: {layout: panorama}\n", "layout");
}

TEST(PoseFactory, ShippedConfigBuildsTheDefaultBackend) {
  DF_SKIP_WITHOUT_POSE_MODELS();
  auto estimator = makePoseEstimator(ConfigNode::loadFile(std::string(DF_SOURCE_DIR) + "/config/pose.yaml"));
  ASSERT_NE(estimator, nullptr);
  EXPECT_THROW(
      makePoseEstimator(ConfigNode::fromString("backend: posenet\nviews: {count: 3, horizontal_fov_deg: 90}\n")),
      ConfigError);
  EXPECT_THROW(makePoseEstimator(ConfigNode::fromString("backend: posenet\nposenet: {input_width: 300}\n")),
               ConfigError);
  EXPECT_THROW(makePoseEstimator(ConfigNode::fromString("movenet: {input_width: 300}\n")), ConfigError);
  EXPECT_THROW(makePoseEstimator(ConfigNode::fromString("movenet: {input_width: 96, wrap_pad: 40}\n")), ConfigError);
}

TEST(RecordedPeopleFilter, PassesGoodFramesThroughUnchanged) {
  RecordedPeopleFilter filter(RecordedPeopleOptions{});
  PeopleFrame in = frameOf(5.0, {100, 740, 1380});
  in.people[0].id = 7;
  in.people[0].role = Role::kFacilitator;
  in.people[1].id = 3;
  in.people[1].role = Role::kParticipant;
  const PeopleFrame out = filter.filter(in);
  ASSERT_EQ(out.people.size(), 3u);
  EXPECT_EQ(out.people[0].id, 7);
  EXPECT_EQ(out.people[0].role, Role::kFacilitator);
  EXPECT_EQ(out.people[1].id, 3);
  EXPECT_EQ(out.people[2].role, Role::kUnknown);
  for (std::size_t i = 0; i < 3; ++i)
    for (int k = 0; k < 25; ++k) {
      EXPECT_EQ(out.people[i].keypoints[k].x, in.people[i].keypoints[k].x);
      EXPECT_EQ(out.people[i].keypoints[k].confidence, in.people[i].keypoints[k].confidence);
    }
  const RecordedPeopleReport& r = filter.lastReport();
  EXPECT_EQ(r.dropped_keypoints + r.wrapped_keypoints + r.dropped_people + r.demoted_facilitators, 0);
  EXPECT_FALSE(r.default_size);
}

TEST(RecordedPeopleFilter, BadKeypointsBecomeMissingAndEmptyPeopleGo) {
  RecordedPeopleFilter filter(RecordedPeopleOptions{});
  PeopleFrame in = frameOf(1.0, {300, 900});
  in.people[0].keypoints[kNeck].x = std::numeric_limits<double>::quiet_NaN();
  in.people[0].keypoints[2].y = kH + 40.0;                  // below the frame
  in.people[0].keypoints[3].confidence = -0.2;              // not a confidence
  in.people[0].keypoints[4].x = kW + 10.0;                  // just past the seam: wrapped, kept
  for (Keypoint& k : in.people[1].keypoints) k.y = -100.0;  // nobody left
  const PeopleFrame out = filter.filter(in);
  ASSERT_EQ(out.people.size(), 1u);
  EXPECT_FALSE(out.people[0].keypoints[kNeck].valid());
  EXPECT_FALSE(out.people[0].keypoints[2].valid());
  EXPECT_FALSE(out.people[0].keypoints[3].valid());
  ASSERT_TRUE(out.people[0].keypoints[4].valid());
  EXPECT_DOUBLE_EQ(out.people[0].keypoints[4].x, 10.0);
  EXPECT_EQ(out.people[0].validCount(), in.people[0].validCount() - 2);  // NaN x still had confidence
  const RecordedPeopleReport& r = filter.lastReport();
  EXPECT_EQ(r.dropped_keypoints, 3 + 9);
  EXPECT_EQ(r.wrapped_keypoints, 1);
  EXPECT_EQ(r.dropped_people, 1);
}

TEST(RecordedPeopleFilter, FrameSizeDefaultsAndNonEquirectFramesAreRefused) {
  RecordedPeopleFilter filter(RecordedPeopleOptions{});
  PeopleFrame unsized = frameOf(1.0, {300});
  unsized.image_width = unsized.image_height = 0;
  const PeopleFrame out = filter.filter(unsized);
  EXPECT_EQ(out.image_width, 1920);
  EXPECT_EQ(out.image_height, 960);
  EXPECT_TRUE(filter.lastReport().default_size);

  PeopleFrame square = frameOf(2.0, {300});
  square.image_width = square.image_height = 640;
  try {
    filter.filter(square);
    ADD_FAILURE() << "a 640x640 frame was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("640x640"), std::string::npos) << e.what();
  }
  PeopleFrame no_stamp = frameOf(std::numeric_limits<double>::infinity(), {300});
  EXPECT_THROW(filter.filter(no_stamp), InputError);
  RecordedPeopleOptions bad;
  bad.default_height = 0;
  EXPECT_THROW(RecordedPeopleFilter{bad}, ConfigError);
}

TEST(RecordedPeopleFilter, OneFacilitatorAtMost) {
  RecordedPeopleFilter filter(RecordedPeopleOptions{});
  PeopleFrame in = frameOf(1.0, {300, 900});
  in.people[0].role = in.people[1].role = Role::kFacilitator;
  const PeopleFrame out = filter.filter(in);
  EXPECT_EQ(out.people[0].role, Role::kFacilitator);
  EXPECT_EQ(out.people[1].role, Role::kParticipant);
  EXPECT_EQ(filter.lastReport().demoted_facilitators, 1);
}

TEST(RecordedPeopleFilter, RetracksWhenAskedAndRestartsWhenTheBagLoops) {
  const auto options = RecordedPeopleOptions::fromPoseConfig(ConfigNode::fromString(
      "tracking: {enabled: true, facilitator: {seat_azimuth_deg: " + std::to_string(azimuthOf(740) * 180.0 / M_PI) +
      "}}\n"));
  ASSERT_TRUE(options.tracking.has_value());
  EXPECT_FALSE(RecordedPeopleOptions::fromPoseConfig(ConfigNode::fromString("backend: posenet\n")).tracking);
  RecordedPeopleFilter filter(options);
  // No roles recorded: the tracker gives them by seat.
  for (double t : {10.0, 10.1, 10.2, 0.0, 0.1}) {  // the bag starts again at 0.0
    const PeopleFrame out = filter.filter(frameOf(t, {100, 740, 1380}));
    ASSERT_EQ(out.people.size(), 3u);
    EXPECT_EQ(out.people[1].role, Role::kFacilitator) << "at " << t;
    EXPECT_NE(out.people[0].role, Role::kFacilitator);
  }
}

}  // namespace
}  // namespace diffusion_facilitator
