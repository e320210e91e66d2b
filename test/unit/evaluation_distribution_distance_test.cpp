// The Wasserstein-1 distance between two samples' empirical distributions and its block-bootstrap interval.
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/distribution_distance.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"

namespace diffusion_facilitator {
namespace {

TEST(Wasserstein1, KnownDistances) {
  const std::vector<double> a = {0.0, 1.0, 2.0, 5.0};
  EXPECT_NEAR(wasserstein1(a, a), 0.0, 1e-12);
  std::vector<double> shifted = a;
  for (double& v : shifted) v += 0.75;
  EXPECT_NEAR(wasserstein1(a, shifted), 0.75, 1e-12);  // a shift moves all mass by its length
  EXPECT_NEAR(wasserstein1(shifted, a), 0.75, 1e-12);  // symmetric
  // Against a point mass at 0 (no motion): the mean of the non-negative sample.
  EXPECT_NEAR(wasserstein1(a, std::vector<double>(7, 0.0)), 2.0, 1e-12);
  // Samples of different sizes: {0, 1} against {0, 0, 1, 1, 1, 1}: the CDFs differ by 1/2 - 1/3 on [0, 1).
  EXPECT_NEAR(wasserstein1({0.0, 1.0}, {0.0, 0.0, 1.0, 1.0, 1.0, 1.0}), 1.0 / 6.0, 1e-12);
  // Non-finite values are skipped; a sample without a finite one is an error.
  EXPECT_NEAR(wasserstein1({1.0, std::numeric_limits<double>::quiet_NaN()}, {3.0}), 2.0, 1e-12);
  EXPECT_THROW(wasserstein1({}, {1.0}), InputError);
  EXPECT_THROW(wasserstein1({1.0}, {std::numeric_limits<double>::infinity()}), InputError);
}

TEST(Wasserstein1, IntervalCoversTheDistanceAndSeparatesUnequalSamples) {
  // Two recordings of 20 one-second blocks: displacements around 2 px/frame, and the same scaled by 0.5.
  std::vector<double> human, half;
  std::vector<std::int64_t> blocks;
  for (int i = 0; i < 600; ++i) {
    human.push_back(2.0 + std::sin(0.37 * i) + 0.5 * std::sin(0.05 * i));
    half.push_back(0.5 * human.back());
    blocks.push_back(i / 30);
  }
  const Interval same = wasserstein1Interval(human, blocks, human, blocks, 500, 1);
  EXPECT_NEAR(same.mean, 0.0, 1e-12);
  EXPECT_GE(same.low, 0.0);
  const Interval apart = wasserstein1Interval(half, blocks, human, blocks, 500, 1);
  EXPECT_NEAR(apart.mean, wasserstein1(half, human), 1e-12);
  EXPECT_LE(apart.low, apart.mean);
  EXPECT_GE(apart.high, apart.mean);
  EXPECT_GT(apart.low, same.high);  // halving the motion is measurably far from the human
  const Interval again = wasserstein1Interval(half, blocks, human, blocks, 500, 1);
  EXPECT_EQ(again.low, apart.low);  // deterministic for a seed
  EXPECT_THROW(wasserstein1Interval(half, {0, 1}, human, blocks), InputError);
  EXPECT_THROW(wasserstein1Interval(half, blocks, human, blocks, 0), ConfigError);
}

TEST(DisplacementAccumulator, KeepsTheSampleBehindItsStatistics) {
  DisplacementAccumulator acc(1920, kRWrist);
  for (int i = 0; i < 4; ++i) {
    PeopleFrame f;
    f.image_width = 1920;
    f.image_height = 960;
    Person p;
    p.id = 1;
    p.role = Role::kFacilitator;
    p.keypoints[kRWrist] = {1919.0 + 3.0 * i, 500.0, 0.9};  // crosses the seam: 3 px a frame
    if (p.keypoints[kRWrist].x >= 1920) p.keypoints[kRWrist].x -= 1920;
    if (i == 2) p.keypoints[kRWrist] = Keypoint{};  // missing: no pair ends at frames 2 and 3
    f.people.push_back(p);
    acc.add(f);
  }
  EXPECT_EQ(acc.displacements(), (std::vector<double>{3.0}));
  EXPECT_EQ(acc.displacementFrames(), (std::vector<std::int64_t>{1}));
  EXPECT_EQ(acc.stats().pairs, 1);
}

}  // namespace
}  // namespace diffusion_facilitator
