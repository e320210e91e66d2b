#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {
namespace fs = std::filesystem;

using TempDir = TestTempDir;

std::string flat25(double base) {
  std::string s;
  for (int j = 0; j < 25; ++j)
    s += (j ? "," : "") + std::to_string(base + j) + "," + std::to_string(2 * base + j) + ",0.8";
  return s;
}

TEST(OpenPoseJson, ParsesOpenPoseOutput) {
  // What OpenPose 1.7 writes with --write_json (hands and face absent here on purpose for the 2nd person).
  const std::string text = R"({"version":1.3,"people":[{"person_id":[-1],"pose_keypoints_2d":[)" + flat25(10) +
                           R"(],"face_keypoints_2d":[],"hand_left_keypoints_2d":[],"hand_right_keypoints_2d":[],
      "pose_keypoints_3d":[],"face_keypoints_3d":[],"hand_left_keypoints_3d":[],"hand_right_keypoints_3d":[]},
      {"person_id":[7],"pose_keypoints_2d":[)" +
                           flat25(500) + "]}]}";
  const PeopleFrame f = parseOpenPoseJson(text, "x.json");
  ASSERT_EQ(f.people.size(), 2u);
  EXPECT_EQ(f.people[0].id, -1);
  EXPECT_EQ(f.people[1].id, 7);
  EXPECT_DOUBLE_EQ(f.people[1].keypoints[kRWrist].x, 504);
  EXPECT_DOUBLE_EQ(f.people[1].keypoints[kRWrist].y, 1004);
  EXPECT_DOUBLE_EQ(f.people[0].keypoints[kNose].confidence, 0.8);
}

TEST(OpenPoseJson, EmptyPeopleAndMissingPoints) {
  EXPECT_TRUE(parseOpenPoseJson(R"({"version":1.3,"people":[]})", "e.json").people.empty());
  std::string zeros;
  for (int j = 0; j < 75; ++j) zeros += j ? ",0" : "0";
  const PeopleFrame f = parseOpenPoseJson(R"({"version":1.3,"people":[{"pose_keypoints_2d":[)" + zeros + "]}]}", "z");
  ASSERT_EQ(f.people.size(), 1u);
  EXPECT_EQ(f.people[0].validCount(), 0);
}

TEST(OpenPoseJson, ReadsCoco18AsBody25) {
  std::string s;
  for (int j = 0; j < 18; ++j) s += (j ? "," : "") + std::to_string(j) + ",1,0.9";
  const PeopleFrame f =
      parseOpenPoseJson(R"({"people":[{"pose_keypoints_2d":[)" + s + "]}]}", "c", KeypointFormat::kCoco18);
  EXPECT_DOUBLE_EQ(f.people[0].keypoints[kRHip].x, 8);
  EXPECT_DOUBLE_EQ(f.people[0].keypoints[kMidHip].x, (8 + 11) / 2.0);
}

TEST(OpenPoseJson, MalformedInputNamesFileAndProblem) {
  auto expectError = [](const std::string& text, const std::string& fragment) {
    try {
      parseOpenPoseJson(text, "/data/frame_000000000003_keypoints.json");
      FAIL() << "expected FormatError for " << text;
    } catch (const FormatError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("frame_000000000003_keypoints.json"), std::string::npos) << what;
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  };
  expectError(R"({"version":1.3,"people":[{"pose_keypoints_2d":[1,2,)", "not valid JSON");  // truncated
  expectError(R"({"version":1.3})", "no \"people\"");
  expectError(R"({"people":{}})", "not an array");
  expectError(R"({"people":[{"pose_keypoints_2d":[1,2]}]})", "multiple of 3");
  expectError(R"({"people":[{"pose_keypoints_2d":[1,2,3]}]})", "has 1 keypoints");
  expectError(R"({"people":[{"pose_keypoints_2d":[1,"a",3]}]})", "not a number");
  expectError(R"({"people":[{"face_keypoints_2d":[]}]})", "no pose_keypoints_2d");
  expectError(R"([1,2])", "not a JSON object");
  // JSON has no NaN or infinity; what writers put there instead is no JSON either.
  expectError(R"({"people":[{"pose_keypoints_2d":[1,2,NaN]}]})", "not valid JSON");
  expectError(R"({"people":[{"pose_keypoints_2d":[1e400,2,0.5]}]})", "not valid JSON");  // overflows a double
}

TEST(OpenPoseJson, ImplausibleNumbersAreLeftToTheSessionReader) {
  // The frame decides what is plausible, so the parser keeps the numbers (Session::open checks and counts).
  std::string s = "1e300,5,0.9,10,5,-0.3,10,5,1.7";
  for (int j = 3; j < 25; ++j) s += ",0,0,0";
  const PeopleFrame f = parseOpenPoseJson(R"({"people":[{"pose_keypoints_2d":[)" + s + "]}]}", "p.json");
  ASSERT_EQ(f.people.size(), 1u);
  EXPECT_DOUBLE_EQ(f.people[0].keypoints[kNose].x, 1e300);
  EXPECT_DOUBLE_EQ(f.people[0].keypoints[kNeck].confidence, -0.3);
  EXPECT_FALSE(f.people[0].keypoints[kNeck].valid());
  EXPECT_DOUBLE_EQ(f.people[0].keypoints[kRShoulder].confidence, 1.7);
  EXPECT_EQ(f.people[0].validCount(), 2);
}

TEST(OpenPoseJson, FolderRoundTripKeepsIdsRolesAndOrder) {
  TempDir dir;
  std::vector<PeopleFrame> frames(12);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].image_width = 1920;
    frames[i].image_height = 960;
    Person p;
    p.id = static_cast<int>(i % 3);
    p.role = i % 2 ? Role::kFacilitator : Role::kParticipant;
    p.keypoints[kRWrist] = {100.25 + i, 200.5, 0.75};
    p.keypoints[kNose] = {1919.75, 0.125, 1.0};
    frames[i].people.push_back(p);
  }
  writeOpenPoseJsonFolder(dir.path().string(), frames);
  EXPECT_TRUE(fs::exists(dir.path() / "frame_000000000011_keypoints.json"));
  const auto back = readOpenPoseJsonFolder(dir.path().string());
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].frame_index, static_cast<std::int64_t>(i));
    EXPECT_EQ(back[i].image_width, 1920);
    ASSERT_EQ(back[i].people.size(), 1u);
    EXPECT_EQ(back[i].people[0].id, frames[i].people[0].id);
    EXPECT_EQ(back[i].people[0].role, frames[i].people[0].role);
    EXPECT_DOUBLE_EQ(back[i].people[0].keypoints[kRWrist].x, 100.25 + i);
    EXPECT_DOUBLE_EQ(back[i].people[0].keypoints[kNose].y, 0.125);
    EXPECT_FALSE(back[i].people[0].keypoints[kLWrist].valid());
  }
}

TEST(OpenPoseJson, MissingFolderIsAnError) {
  EXPECT_THROW(readOpenPoseJsonFolder("/nonexistent/folder"), FormatError);
  EXPECT_THROW(readOpenPoseJsonFile("/nonexistent/x_keypoints.json"), FormatError);
}

}  // namespace
}  // namespace diffusion_facilitator
