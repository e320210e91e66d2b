#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/jpeg_check.h"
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

void writeBytes(const fs::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// A real JPEG with detail in every row, so that half of it is half the picture.
std::vector<unsigned char> textureJpeg() {
  cv::Mat m(32, 64, CV_8UC3);
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(255));
  std::vector<unsigned char> jpeg;
  EXPECT_TRUE(cv::imencode(".jpg", m, jpeg));
  return jpeg;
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
  EXPECT_EQ(s.keypointReport().dropped, 0);
  EXPECT_EQ(s.keypointWarning(), "");
}

TEST(Session, ImplausibleKeypointsBecomeMissingAndAreCounted) {
  TestTempDir dir;
  writeSmallSession(dir.path(), 4, false);  // a 64x32 frame
  // Frame 2 as a broken exporter might write it; the writer of this package could not.
  // As text, so that the numbers reach the reader exactly as written here.
  const std::vector<std::string> joints = {
      "1e300,5,0.9",     // Nose: absurd x
      "10,5,-0.3",       // Neck: not a confidence
      "10,5,1.7",        // RShoulder: not a confidence either
      "10,-40,0.9",      // RElbow: above the frame
      "67,5,0.9",        // RWrist: just past the seam, wrapped to 3
      "10,5,1.0000001",  // LShoulder: 1 with rounding, kept
      "-1e300,5,0.9",    // LElbow
      "192,5,0.9",       // LWrist: two frame widths beyond the seam
  };
  std::string flat;
  for (std::size_t j = 0; j < 25; ++j) flat += (j ? "," : "") + (j < joints.size() ? joints[j] : "0,0,0");
  const fs::path victim = dir.path() / "keypoints" / openPoseJsonFileName("frame", 2);
  std::ofstream(victim, std::ios::trunc) << R"({"version":1.3,"people":[{"person_id":[1],"pose_keypoints_2d":[)" << flat
                                         << "]}]}";
  const Session s = Session::open(dir.str());
  EXPECT_EQ(s.keypointReport().dropped, 6);
  EXPECT_EQ(s.keypointReport().wrapped, 1);
  EXPECT_EQ(s.keypointReport().first_dropped_file, victim.string());
  const Person& p = s.keypoints(2).people.at(0);
  for (int j : {kNose, kNeck, kRShoulder, kRElbow, kLElbow, kLWrist}) EXPECT_FALSE(p.keypoints[j].valid()) << j;
  ASSERT_TRUE(p.keypoints[kRWrist].valid());
  EXPECT_DOUBLE_EQ(p.keypoints[kRWrist].x, 3.0);
  EXPECT_TRUE(p.keypoints[kLShoulder].valid());
  EXPECT_DOUBLE_EQ(s.keypoints(1).people[1].keypoints[kRWrist].x, 11.0);  // the other frames are untouched
  const std::string warning = s.keypointWarning();
  EXPECT_NE(warning.find(dir.str()), std::string::npos) << warning;
  EXPECT_NE(warning.find("6 implausible keypoints"), std::string::npos) << warning;
  EXPECT_NE(warning.find("frame_000000000002_keypoints.json"), std::string::npos) << warning;
}

TEST(Session, KeypointFilesThatAreNoOpenPoseJsonStayFormatErrors) {
  TestTempDir dir;
  writeSmallSession(dir.path(), 3, false);
  const fs::path victim = dir.path() / "keypoints" / openPoseJsonFileName("frame", 1);
  for (const std::string& text : {std::string(R"({"people":[{"pose_keypoints_2d":[1,2,0.5,3]}]})"),
                                  std::string(R"({"people":[{"pose_keypoints_2d":[1,2,NaN]}]})"),
                                  std::string(R"({"people":[{"pose_keypoints_2d":[1,2,)")}) {
    std::ofstream(victim, std::ios::trunc) << text;
    try {
      Session::open(dir.str());
      ADD_FAILURE() << "accepted " << text;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("frame_000000000001_keypoints.json"), std::string::npos) << e.what();
    }
  }
}

TEST(Session, MetadataMustGiveFpsAndImageSize) {
  for (const std::string key : {"fps", "image_width", "image_height"}) {
    TestTempDir dir;
    writeSmallSession(dir.path(), 2, false);
    const fs::path yaml = dir.path() / "session.yaml";
    YAML::Node root = YAML::LoadFile(yaml.string());
    root.remove(key);
    std::ofstream(yaml, std::ios::trunc) << root << "\n";
    try {
      Session::open(dir.str());
      ADD_FAILURE() << "a session.yaml without " << key << " was accepted";
    } catch (const FormatError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("session.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find("'" + key + "'"), std::string::npos) << what;
    }
  }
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

TEST(Session, TruncatedJpegFrameIsAFormatErrorNamingTheFile) {
  TestTempDir dir;
  writeSmallSession(dir.path(), 3, true);
  const std::vector<unsigned char> jpeg = textureJpeg();
  // OpenCV would decode this half (the missing rows grey, a warning on stderr only).
  writeBytes(dir.path() / "frames" / sessionFrameFileName(1),
             std::vector<unsigned char>(jpeg.begin(), jpeg.begin() + jpeg.size() / 2));
  std::vector<unsigned char> padded = jpeg;
  padded.insert(padded.end(), 16, 0);  // zero padding after the end-of-image marker is harmless
  writeBytes(dir.path() / "frames" / sessionFrameFileName(2), padded);
  const Session s = Session::open(dir.str());
  try {
    s.image(1);
    ADD_FAILURE() << "a truncated JPEG was decoded";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(sessionFrameFileName(1)), std::string::npos) << what;
    EXPECT_NE(what.find("truncated"), std::string::npos) << what;
  }
  const cv::Mat img = s.image(2);
  EXPECT_EQ(img.cols, 64);
  EXPECT_EQ(img.rows, 32);
  EXPECT_NO_THROW(s.image(0));
}

TEST(JpegCheck, EndOfImageMarkerAfterAnyZeroPadding) {
  const std::vector<unsigned char> jpeg = textureJpeg();
  EXPECT_TRUE(isJpegData(jpeg.data(), jpeg.size()));
  EXPECT_TRUE(jpegIsComplete(jpeg.data(), jpeg.size()));
  EXPECT_FALSE(jpegIsComplete(jpeg.data(), jpeg.size() / 2));
  EXPECT_FALSE(jpegIsComplete(jpeg.data(), jpeg.size() - 1));  // the last byte of EOI gone
  std::vector<unsigned char> padded = jpeg;
  padded.insert(padded.end(), 100, 0);
  EXPECT_TRUE(jpegIsComplete(padded.data(), padded.size()));
  padded.back() = 0x42;  // something else after the end: not a stream that ends where it should
  EXPECT_FALSE(jpegIsComplete(padded.data(), padded.size()));
  const std::vector<unsigned char> soi_only = {0xFF, 0xD8, 0xFF};
  EXPECT_FALSE(jpegIsComplete(soi_only.data(), soi_only.size()));
  const std::string text = "not a jpeg";
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  EXPECT_FALSE(isJpegData(bytes, text.size()));
  EXPECT_FALSE(jpegIsComplete(bytes, text.size()));
  EXPECT_FALSE(isJpegData(nullptr, 0));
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
