#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {
namespace fs = std::filesystem;

void writeSmallSession(const fs::path& dir, int frames, bool with_images) {
  SessionInfo info;
  info.name = "small";
  info.style = "teacher";
  info.fps = 10;
  info.image_width = 64;
  info.image_height = 32;
  info.seed = 7;
  info.frame_count = frames;
  info.facilitator_id = 1;
  info.seats = {{0, Role::kParticipant, 0.5}, {1, Role::kFacilitator, -1.0}};
  info.frames_kind = with_images ? "images" : "none";
  info.extra = YAML::Node(YAML::NodeType::Map);
  info.extra["simulator"]["turns"] = 3;
  fs::create_directories(dir / "keypoints");
  fs::create_directories(dir / "frames");
  writeSessionInfo((dir / "session.yaml").string(), info);
  for (int i = 0; i < frames; ++i) {
    PeopleFrame f;
    for (int id : {0, 1}) {
      Person p;
      p.id = id;
      p.keypoints[kRWrist] = {10.0 + i, 5.0 * id, 0.9};
      f.people.push_back(p);
    }
    writeOpenPoseJsonFile((dir / "keypoints" / openPoseJsonFileName("frame", i)).string(), f);
    if (with_images)
      cv::imwrite((dir / "frames" / sessionFrameFileName(i)).string(), cv::Mat(32, 64, CV_8UC3, cv::Scalar(i, 0, 0)));
  }
}

TEST(Session, OpensAndAssignsRolesFromMetadata) {
  TestTempDir dir;
  writeSmallSession(dir.path(), 5, true);
  const Session s = Session::open(dir.str());
  EXPECT_EQ(s.frameCount(), 5);
  EXPECT_EQ(s.info().style, "teacher");
  EXPECT_EQ(s.info().seed, 7u);
  ASSERT_EQ(s.info().seats.size(), 2u);
  EXPECT_EQ(s.info().seats[1].role, Role::kFacilitator);
  EXPECT_DOUBLE_EQ(s.info().seats[1].azimuth, -1.0);
  EXPECT_EQ(s.info().extra["simulator"]["turns"].as<int>(), 3);
  const PeopleFrame& f = s.keypoints(3);
  EXPECT_EQ(f.image_width, 64);
  EXPECT_DOUBLE_EQ(f.stamp, 0.3);
  ASSERT_NE(f.facilitator(), nullptr);
  EXPECT_EQ(f.facilitator()->id, 1);
  EXPECT_DOUBLE_EQ(f.facilitator()->keypoints[kRWrist].x, 13.0);
  EXPECT_EQ(s.image(2).cols, 64);
  EXPECT_THROW(s.keypoints(5), InputError);
  EXPECT_FALSE(s.hasGroundTruth());
}

TEST(Session, FrameCountMismatchIsAnError) {
  TestTempDir dir;
  writeSmallSession(dir.path(), 4, false);
  fs::remove(dir.path() / "keypoints" / openPoseJsonFileName("frame", 3));
  try {
    Session::open(dir.str());
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("frame_count 4"), std::string::npos) << e.what();
  }
}

TEST(Session, CorruptFrameIsAnErrorNotACrash) {
  TestTempDir dir;
  writeSmallSession(dir.path(), 3, true);
  std::ofstream(dir.path() / "frames" / sessionFrameFileName(1), std::ios::trunc) << "not a jpeg";
  const Session s = Session::open(dir.str());
  EXPECT_NO_THROW(s.image(0));
  EXPECT_THROW(s.image(1), FormatError);
}

TEST(Session, MissingFolderOrMetadata) {
  EXPECT_THROW(Session::open("/nonexistent/session"), FormatError);
  TestTempDir dir;
  EXPECT_THROW(Session::open(dir.str()), FormatError);
  std::ofstream(dir.path() / "session.yaml") << "fps: -1\n";
  EXPECT_THROW(Session::open(dir.str()), FormatError);
}

}  // namespace
}  // namespace diffusion_facilitator
