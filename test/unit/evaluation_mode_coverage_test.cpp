// Mode coverage: samples on the modes reach them all with balanced hands; the mean of the modes reaches none;
// wrist tracks from predictions and from known futures.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/mode_coverage.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

// Four reaches of 30 steps: the right or the left wrist moving 40 px toward the left or the right.
std::array<WristTrack, kCoverageModes> fourReaches() {
  std::array<WristTrack, kCoverageModes> modes;
  for (int m = 0; m < kCoverageModes; ++m) {
    WristTrack t = WristTrack::Zero(30, 4);
    const double direction = m / 2 == 0 ? -1.0 : 1.0;
    const int wrist = m % 2;  // 0 right, 1 left
    for (int s = 0; s < 30; ++s) {
      t(s, 2 * wrist) = direction * 40.0 * (s + 1) / 30.0;
      t(s, 2 * wrist + 1) = -20.0 * (s + 1) / 30.0;
    }
    modes[static_cast<std::size_t>(m)] = t;
  }
  return modes;
}

TEST(ModeCoverage, SamplesNearEachModeReachAllFourWithBalancedHands) {
  const auto modes = fourReaches();
  std::vector<WristTrack> samples;
  for (const WristTrack& m : modes) {
    samples.push_back(m);
    samples.push_back(m.array() + 2.0);  // a little off: still inside the mode's half
  }
  const ModeCoverage c = modeCoverage(samples, modes);
  EXPECT_DOUBLE_EQ(c.coverage, 1.0);
  EXPECT_DOUBLE_EQ(c.between_share, 0.0);
  EXPECT_DOUBLE_EQ(c.right_hand_share, 0.5);
  for (int n : c.reached) EXPECT_EQ(n, 2);
  EXPECT_GT(c.separation, 10.0);
}

TEST(ModeCoverage, TheMeanOfTheModesAndNoMotionReachNone) {
  const auto modes = fourReaches();
  WristTrack mean = WristTrack::Zero(30, 4);
  for (const WristTrack& m : modes) mean += m / kCoverageModes;
  const ModeCoverage averaged = modeCoverage({mean, mean}, modes);
  EXPECT_DOUBLE_EQ(averaged.coverage, 0.0);
  EXPECT_DOUBLE_EQ(averaged.between_share, 1.0);
  EXPECT_TRUE(std::isnan(averaged.right_hand_share));
  const ModeCoverage still = modeCoverage({WristTrack::Zero(30, 4)}, modes);
  EXPECT_DOUBLE_EQ(still.between_share, 1.0);
}

TEST(ModeCoverage, OneModeOnlyIsAQuarterAndAllRightHanded) {
  const auto modes = fourReaches();
  const ModeCoverage c = modeCoverage({modes[0], modes[0], modes[0]}, modes);
  EXPECT_DOUBLE_EQ(c.coverage, 0.25);
  EXPECT_DOUBLE_EQ(c.right_hand_share, 1.0);
}

TEST(WristTrack, FromAPredictionAndFromAFutureAcrossTheSeam) {
  PolicyPrediction p;
  p.joints = {kNeck, kLWrist, kRWrist};
  p.dx = Eigen::MatrixXf::Zero(2, 3);
  p.dy = Eigen::MatrixXf::Zero(2, 3);
  p.dx(1, 1) = 5.0f;   // left wrist
  p.dy(1, 2) = -3.0f;  // right wrist
  const WristTrack t = wristTrack(p);
  EXPECT_DOUBLE_EQ(t(1, 1), -3.0);
  EXPECT_DOUBLE_EQ(t(1, 2), 5.0);
  PolicyPrediction no_wrist;
  no_wrist.joints = {kNeck};
  no_wrist.dx = no_wrist.dy = Eigen::MatrixXf::Zero(2, 1);
  EXPECT_THROW(wristTrack(no_wrist), InputError);

  Body25Pose current{}, later{};
  current[kRWrist] = {1915.0, 500.0, 1.0};
  current[kLWrist] = {10.0, 500.0, 1.0};
  later[kRWrist] = {5.0, 498.0, 1.0};     // 10 px to the right, across the seam
  later[kLWrist] = {1910.0, 500.0, 1.0};  // 20 px to the left, across the seam
  const WristTrack f = wristTrack(current, {later}, 1920);
  EXPECT_DOUBLE_EQ(f(0, 0), 10.0);
  EXPECT_DOUBLE_EQ(f(0, 1), -2.0);
  EXPECT_DOUBLE_EQ(f(0, 2), -20.0);
  later[kLWrist].confidence = 0.0;
  EXPECT_THROW(wristTrack(current, {later}, 1920), InputError);
  EXPECT_THROW(trackDistance(f, WristTrack::Zero(3, 4)), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
