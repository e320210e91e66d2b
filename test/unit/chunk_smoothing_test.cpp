// The closed loop's temporal low-pass of the executed chunk (core/policy/chunk_smoothing.h).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/policy/chunk_smoothing.h"
#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

// A chunk of `steps` rows for the right wrist (column 0) and the left (column 1), all zero.
PolicyPrediction emptyChunk(int steps) {
  PolicyPrediction p;
  p.joints = {kRWrist, kLWrist};
  p.dx = Eigen::MatrixXf::Zero(steps, 2);
  p.dy = Eigen::MatrixXf::Zero(steps, 2);
  return p;
}

// The standard deviation of a column's step-to-step displacement, counting the step from the decided pose.
double displacementSpread(const Eigen::VectorXf& track) {
  std::vector<double> d;
  double previous = 0.0;
  for (Eigen::Index i = 0; i < track.size(); ++i) {
    d.push_back(track[i] - previous);
    previous = track[i];
  }
  double mean = 0.0, m2 = 0.0;
  for (double v : d) mean += v / static_cast<double>(d.size());
  for (double v : d) m2 += (v - mean) * (v - mean);
  return std::sqrt(m2 / static_cast<double>(d.size() - 1));
}

TEST(ChunkSmoothing, ATrackAtConstantVelocityComesBackUnchanged) {
  PolicyPrediction chunk = emptyChunk(30);
  for (int s = 0; s < 30; ++s) {
    chunk.dx(s, 0) = 2.5f * static_cast<float>(s + 1);
    chunk.dy(s, 1) = -1.0f * static_cast<float>(s + 1);
  }
  for (double sigma : {0.5, 2.0, 4.0}) {
    const PolicyPrediction out = smoothChunk(chunk, sigma);
    ASSERT_EQ(out.joints, chunk.joints);
    for (int s = 0; s < 30; ++s) {
      EXPECT_NEAR(out.dx(s, 0), chunk.dx(s, 0), 1e-3) << "sigma " << sigma << " step " << s;
      EXPECT_NEAR(out.dy(s, 1), chunk.dy(s, 1), 1e-3) << "sigma " << sigma << " step " << s;
      EXPECT_NEAR(out.dx(s, 1), 0.0, 1e-6);
    }
  }
}

TEST(ChunkSmoothing, RemovesFrameToFrameNoiseAndKeepsAGesture) {
  // A reach of 60 px over steps 5-14, held, with +-0.5 px alternating on every step (the sampler's noise).
  PolicyPrediction chunk = emptyChunk(30);
  Eigen::VectorXf clean(30);
  for (int s = 0; s < 30; ++s) {
    const double phase = std::clamp((s - 5) / 10.0, 0.0, 1.0);
    clean[s] = static_cast<float>(60.0 * 0.5 * (1.0 - std::cos(M_PI * phase)));
    chunk.dx(s, 0) = clean[s] + (s % 2 == 0 ? 0.5f : -0.5f);
  }
  const PolicyPrediction out = smoothChunk(chunk, 2.0);
  PolicyPrediction clean_chunk = emptyChunk(30);
  clean_chunk.dx.col(0) = clean;
  // The smoother is linear, so what is left of the noise is the smoothed noisy track minus the smoothed clean
  // one: its step-to-step spread falls from 1 px to a drift near the ends (the last step anchors the
  // reflection there, noise and all).
  const double before = displacementSpread(chunk.dx.col(0) - clean);
  const double after = displacementSpread(out.dx.col(0) - smoothChunk(clean_chunk, 2.0).dx.col(0));
  EXPECT_GT(before, 0.9);
  EXPECT_LT(after, before / 5.0);
  // The reach keeps its amplitude, and the chunk still starts next to where the robot stands.
  EXPECT_NEAR(out.dx(29, 0), 60.0, 1.5);
  EXPECT_LT(std::abs(out.dx(0, 0)), 0.5);
}

TEST(ChunkSmoothing, ZeroIsNoneAndBadSigmasAreRefused) {
  PolicyPrediction chunk = emptyChunk(6);
  chunk.dx(2, 0) = 4.0f;
  EXPECT_EQ(smoothChunk(chunk, 0.0).dx, chunk.dx);
  EXPECT_EQ(smoothChunk(emptyChunk(1), 3.0).dx.rows(), 1);
  EXPECT_THROW(smoothChunk(chunk, -1.0), InputError);
  EXPECT_THROW(smoothChunk(chunk, std::nan("")), InputError);
  // A sigma wider than the chunk still returns a chunk of its size, finite.
  const PolicyPrediction wide = smoothChunk(chunk, 10.0);
  EXPECT_EQ(wide.dx.rows(), 6);
  EXPECT_TRUE(wide.dx.allFinite());
  // The closed loop's key: read, 0 by default, out of range refused.
  EXPECT_DOUBLE_EQ(ClosedLoopOptions{}.smoothing_sigma_frames, 0.0);
  EXPECT_DOUBLE_EQ(
      ClosedLoopOptions::fromConfig(ConfigNode::fromString("smoothing_sigma_frames: 2\n")).smoothing_sigma_frames, 2.0);
  EXPECT_THROW(ClosedLoopOptions::fromConfig(ConfigNode::fromString("smoothing_sigma_frames: -1\n")), ConfigError);
}

}  // namespace
}  // namespace diffusion_facilitator
