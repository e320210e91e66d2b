// A facilitator skeleton facing the camera, for the retarget tests: shoulders 100 px apart, the nose at
// the neutral height, arms hanging with the upper arm seen at full length (0.75 shoulder widths).
#pragma once

#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace test {

inline Body25Pose restingSkeleton(double cx = 960.0, double cy = 480.0) {
  Body25Pose p{};
  auto set = [&](int k, double x, double y) { p[k] = Keypoint{x, y, 0.9}; };
  set(kNeck, cx, cy);
  set(kNose, cx, cy - 45.0);
  set(kRShoulder, cx - 50.0, cy);  // the person's right appears on the image's left
  set(kLShoulder, cx + 50.0, cy);
  set(kRElbow, cx - 50.0, cy + 75.0);
  set(kLElbow, cx + 50.0, cy + 75.0);
  set(kRWrist, cx - 50.0, cy + 145.0);
  set(kLWrist, cx + 50.0, cy + 145.0);
  return p;
}

}  // namespace test
}  // namespace diffusion_facilitator
