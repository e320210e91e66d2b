// A small synthetic session for the dataset and learning tests (the simulator is another module): six
// people seated around a 480x240 equirectangular frame; participant 1 raises and lowers the right wrist
// along a sine, and the facilitator's right wrist moves vertically at a speed set by that height, so the
// next movement can be read from one frame. The facilitator sits across the seam (x near 0 / 479).
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {
namespace test_session {

constexpr int kWidth = 480;
constexpr int kHeight = 240;
constexpr int kFacilitatorId = 0;

// Participant 1's wrist height offset at frame t (pixels, up is negative y).
inline double cueHeight(long long t) { return 20.0 * std::sin(0.21 * static_cast<double>(t)); }
inline double facilitatorSway(long long t) { return 2.0 + 4.0 * std::sin(0.3 * static_cast<double>(t)); }
// The facilitator's right wrist vertical speed (pixels per frame) given the cue.
inline double facilitatorSpeed(double cue) { return 0.15 * cue; }

inline Person makePerson(int id, Role role, double cx, double cy) {
  Person p;
  p.id = id;
  p.role = role;
  auto set = [&](int j, double dx, double dy) {
    double x = cx + dx;
    x = std::fmod(x + kWidth, static_cast<double>(kWidth));
    p.keypoints[static_cast<std::size_t>(j)] = {x, cy + dy, 0.9};
  };
  set(kNose, 0, -20);
  set(kNeck, 0, 0);
  set(kRShoulder, -8, 0);
  set(kLShoulder, 8, 0);
  set(kRElbow, -12, 12);
  set(kLElbow, 12, 12);
  set(kRWrist, -14, 24);
  set(kLWrist, 14, 24);
  set(kREye, -3, -23);
  set(kLEye, 3, -23);
  set(kREar, -6, -21);
  set(kLEar, 6, -21);
  set(kMidHip, 0, 30);
  return p;
}

struct Options {
  long long frames = 60;
  bool images = true;
  // Frame whose facilitator left wrist is missing (-1: none).
  long long missing_left_wrist_frame = -1;
  bool facilitator_present = true;  // false: everyone is a participant
};

// A fresh session folder with keypoints/ (and frames/) and the metadata of a 480x240 test session.
inline SessionInfo startSession(const std::string& folder, long long frames, bool images, int facilitator_id,
                                std::uint64_t seed) {
  namespace fs = std::filesystem;
  fs::remove_all(folder);
  fs::create_directories(fs::path(folder) / "keypoints");
  if (images) fs::create_directories(fs::path(folder) / "frames");
  SessionInfo info;
  info.name = fs::path(folder).filename().string();
  info.source = "simulated";
  info.style = "teacher";
  info.image_width = kWidth;
  info.image_height = kHeight;
  info.seed = seed;
  info.software_version = "test";
  info.frame_count = frames;
  info.facilitator_id = facilitator_id;
  info.frames_kind = images ? "images" : "none";
  return info;
}

// Writes the session into `folder` (created) and returns the folder.
inline std::string writeSession(const std::string& folder, const Options& options = {}) {
  namespace fs = std::filesystem;
  SessionInfo info =
      startSession(folder, options.frames, options.images, options.facilitator_present ? kFacilitatorId : -1, 1);
  for (int i = 0; i < 6; ++i)
    info.seats.push_back({i, i == kFacilitatorId ? Role::kFacilitator : Role::kParticipant, -M_PI + i * M_PI / 3.0});
  writeSessionInfo((fs::path(folder) / "session.yaml").string(), info);

  double wrist_offset = 0.0;  // the facilitator's accumulated right wrist movement
  for (long long t = 0; t < options.frames; ++t) {
    PeopleFrame frame;
    frame.frame_index = t;
    frame.stamp = t / 29.97;
    frame.image_width = kWidth;
    frame.image_height = kHeight;
    for (int i = 0; i < 6; ++i) {
      // The facilitator sways across the seam (x = 2 +- 4), so its joints wrap between 0 and 479.
      const double cx = (i == kFacilitatorId ? facilitatorSway(t) : 2.0) + i * kWidth / 6.0;
      const bool facilitator = options.facilitator_present && i == kFacilitatorId;
      Person p = makePerson(i, facilitator ? Role::kFacilitator : Role::kParticipant, cx, 120.0);
      if (i == 1) p.keypoints[kRWrist].y += cueHeight(t);
      if (i == kFacilitatorId) {
        p.keypoints[kRWrist].y += wrist_offset;
        if (t == options.missing_left_wrist_frame) p.keypoints[kLWrist] = Keypoint{};
      }
      frame.people.push_back(p);
    }
    wrist_offset += facilitatorSpeed(cueHeight(t));
    writeOpenPoseJsonFile((fs::path(folder) / "keypoints" / openPoseJsonFileName("frame", t)).string(), frame);
    if (options.images) {
      cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(90, 110, 130));
      for (const Person& p : frame.people)
        for (int j : {kNose, kRWrist, kLWrist})
          cv::circle(image, cv::Point(static_cast<int>(p.keypoints[j].x), static_cast<int>(p.keypoints[j].y)), 6,
                     cv::Scalar(j * 10, 255 - j * 10, 40 * p.id), cv::FILLED);
      cv::imwrite((fs::path(folder) / "frames" / sessionFrameFileName(t)).string(), image);
    }
  }
  return folder;
}

}  // namespace test_session
}  // namespace diffusion_facilitator
