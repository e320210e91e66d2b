// A session in which the facilitator's next half second follows from what is visible: at random times one
// of the five participants raises the right hand for a second, and the facilitator's head turns toward
// that participant (by an amount that depends on the participant's seat) a quarter second after the hand
// starts to rise, and back after it comes down. From one frame and the one before it (history) a policy can tell
// which hand is rising and so where the head will go; with no observation it cannot. Small estimator
// jitter on every keypoint. 480x240 frame; the facilitator at the image centre.
#pragma once

#include <filesystem>
#include <random>
#include <string>

#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session.h"
#include "learning_test_session.h"

namespace diffusion_facilitator {
namespace learnable_session {

constexpr int kEpisodeFrames = 45;
constexpr double kRaisePx = 30.0;
// Head turn (pixels of nose, eyes and ears) toward participant k = 1..5.
inline double headTurn(int participant) {
  static const double turn[6] = {0.0, -16.0, -8.0, 8.0, 16.0, 24.0};
  return turn[participant];
}
// 0..1 ramp of `length` frames starting at `start`.
inline double ramp(long long t, long long start, long long length) {
  return std::clamp(static_cast<double>(t - start) / static_cast<double>(length), 0.0, 1.0);
}

inline std::string writeSession(const std::string& folder, long long frames, std::uint64_t seed) {
  namespace fs = std::filesystem;
  using test_session::kHeight;
  using test_session::kWidth;
  SessionInfo info = test_session::startSession(folder, frames, false, 0, seed);
  const double seat_x[6] = {240.0, 80.0, 160.0, 320.0, 400.0, 0.0};
  for (int i = 0; i < 6; ++i)
    info.seats.push_back(
        {i, i == 0 ? Role::kFacilitator : Role::kParticipant, ((seat_x[i] + 0.5) / kWidth - 0.5) * 2 * M_PI});
  writeSessionInfo((fs::path(folder) / "session.yaml").string(), info);

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, 0.1);
  std::vector<int> raiser;  // per episode
  for (long long e = 0; e * kEpisodeFrames < frames; ++e) raiser.push_back(1 + static_cast<int>(rng() % 5));
  for (long long t = 0; t < frames; ++t) {
    const long long e = t / kEpisodeFrames, start = e * kEpisodeFrames + 5;
    const int k = raiser[static_cast<std::size_t>(e)];
    // The hand rises over 10 frames, stays up until start + 25, comes down over 10 frames.
    const double hand = ramp(t, start, 10) - ramp(t, start + 25, 10);
    // The head turns 8 frames after the hand starts (over 12 frames) and back 8 frames after it drops, so
    // by the time the head moves, the hand that decides where it goes has been visible for a quarter second.
    const double head = ramp(t, start + 8, 12) - ramp(t, start + 33, 12);
    PeopleFrame frame;
    frame.frame_index = t;
    frame.stamp = t / 29.97;
    frame.image_width = kWidth;
    frame.image_height = kHeight;
    for (int i = 0; i < 6; ++i) {
      Person p = test_session::makePerson(i, i == 0 ? Role::kFacilitator : Role::kParticipant, seat_x[i], 120.0);
      if (i == k) {
        p.keypoints[kRWrist].y -= kRaisePx * hand;
        p.keypoints[kRElbow].y -= 0.5 * kRaisePx * hand;
      }
      if (i == 0)
        for (int j : {kNose, kREye, kLEye, kREar, kLEar})
          p.keypoints[static_cast<std::size_t>(j)].x += headTurn(k) * head;
      for (Keypoint& kp : p.keypoints)
        if (kp.valid()) {
          kp.x = std::fmod(kp.x + jitter(rng) + kWidth, static_cast<double>(kWidth));
          kp.y += jitter(rng);
        }
      frame.people.push_back(p);
    }
    writeOpenPoseJsonFile((fs::path(folder) / "keypoints" / openPoseJsonFileName("frame", t)).string(), frame);
  }
  return folder;
}

}  // namespace learnable_session
}  // namespace diffusion_facilitator
