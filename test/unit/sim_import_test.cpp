// Importing a recording (video + OpenPose JSON folder) into the session form, and its errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/recording_importer.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {
namespace {
namespace fs = std::filesystem;

struct Recording {
  fs::path root, video, json;
};

// A 12-frame 256x128 MJPG video and OpenPose files without person ids: two people, the one near the image
// centre moving its right wrist 2 px per frame.
Recording makeRecording(const std::string& tag, int json_frames = 12) {
  Recording r;
  r.root = fs::temp_directory_path() / ("df_import_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(r.root);
  fs::create_directories(r.root / "json");
  r.video = r.root / "rec.avi";
  r.json = r.root / "json";
  cv::VideoWriter w(r.video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 29.97, cv::Size(256, 128));
  EXPECT_TRUE(w.isOpened());
  for (int i = 0; i < 12; ++i) {
    cv::Mat img(128, 256, CV_8UC3, cv::Scalar(30, 60, 90));
    cv::circle(img, {128 + i, 64}, 10, cv::Scalar(200, 200, 200), cv::FILLED);
    w.write(img);
  }
  w.release();
  for (int i = 0; i < json_frames; ++i) {
    PeopleFrame f;
    f.frame_index = i;
    for (int k = 0; k < 2; ++k) {
      Person p;  // id -1: OpenPose without tracking
      const double cx = k == 0 ? 127.5 : 250.0;
      p.keypoints[kNeck] = {cx, 60, 0.9};
      p.keypoints[kRWrist] = {cx - 10 + (k == 0 ? 2.0 * i : 0.0), 80, 0.8};
      f.people.push_back(p);
    }
    if (i % 2) std::swap(f.people[0], f.people[1]);  // the order in a file says nothing
    writeOpenPoseJsonFile((r.json / openPoseJsonFileName("rec", i)).string(), f);
  }
  return r;
}

TEST(ImportRecording, VideoAndJsonBecomeASession) {
  const Recording r = makeRecording("ok");
  RecordingImportOptions o;
  o.facilitator_azimuth_deg = 0.0;
  o.style = "teacher";
  const SessionInfo info = importRecording(r.video.string(), r.json.string(), (r.root / "session").string(), o);
  EXPECT_EQ(info.frame_count, 12);
  EXPECT_EQ(info.source, "imported");
  EXPECT_EQ(info.frames_kind, "video");
  const Session s = Session::open((r.root / "session").string());
  EXPECT_EQ(s.frameCount(), 12);
  EXPECT_EQ(s.info().image_width, 256);
  EXPECT_NEAR(s.info().fps, 29.97, 0.01);
  const cv::Mat img = s.image(5);
  EXPECT_EQ(img.cols, 256);
  // Tracks are stable although the files list the people in alternating order.
  const Person* f0 = s.keypoints(0).facilitator();
  const Person* f7 = s.keypoints(7).facilitator();
  ASSERT_NE(f0, nullptr);
  ASSERT_NE(f7, nullptr);
  EXPECT_EQ(f0->id, f7->id);
  EXPECT_NEAR(f7->keypoints[kNeck].x, 127.5, 1e-6);
  const DisplacementStats st = facilitatorDisplacementStats(s);
  EXPECT_EQ(st.pairs, 11);
  EXPECT_NEAR(st.mean, 2.0, 1e-3);
  EXPECT_EQ(s.info().seats.size(), 2u);
  fs::remove_all(r.root);
}

TEST(ImportRecording, FrameCountMismatchIsAFormatError) {
  const Recording r = makeRecording("count", 10);
  RecordingImportOptions o;
  o.facilitator_azimuth_deg = 0.0;
  try {
    importRecording(r.video.string(), r.json.string(), (r.root / "session").string(), o);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("10 OpenPose JSON files"), std::string::npos) << m;
    EXPECT_NE(m.find("12 frames"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(r.root / "session" / "session.yaml"));
  fs::remove_all(r.root);
}

TEST(ImportRecording, TruncatedJsonIsAFormatErrorNamingTheFile) {
  const Recording r = makeRecording("trunc");
  const fs::path victim = r.json / openPoseJsonFileName("rec", 4);
  std::string text;
  {
    std::ifstream f(victim);
    text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  std::ofstream(victim, std::ios::trunc) << text.substr(0, text.size() / 2);
  RecordingImportOptions o;
  o.facilitator_azimuth_deg = 0.0;
  try {
    importRecording(r.video.string(), r.json.string(), (r.root / "session").string(), o);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(victim.filename().string()), std::string::npos) << e.what();
  }
  fs::remove_all(r.root);
}

TEST(ImportRecording, BadInputsAreTypedErrors) {
  const Recording r = makeRecording("bad");
  RecordingImportOptions o;
  o.facilitator_azimuth_deg = 0.0;
  const std::string out = (r.root / "session").string();
  EXPECT_THROW(importRecording((r.root / "none.mp4").string(), r.json.string(), out, o), FormatError);
  EXPECT_THROW(importRecording(r.video.string(), (r.root / "nojson").string(), out, o), FormatError);
  RecordingImportOptions style = o;
  style.style = "dancer";
  EXPECT_THROW(importRecording(r.video.string(), r.json.string(), out, style), ConfigError);
  RecordingImportOptions nobody;
  EXPECT_THROW(importRecording(r.video.string(), r.json.string(), out, nobody), ConfigError);
  fs::remove_all(r.root);
}

}  // namespace
}  // namespace diffusion_facilitator
