// Mode coverage at invitations: does a policy's set of K samples reach the different things a facilitator
// may do next, or average them into none? At an invitation the facilitator reaches toward one of the two
// quietest participants with either hand: four modes, each with a known future from the simulator's
// counterfactual copies (core/sim/invitation_counterfactuals.h). Each sample and each mode is compared as a
// wrist track, the cumulative displacement of both wrists over the chunk.
//
// A sample reaches mode m when m is its nearest mode and it lies nearer to m than half the distance from m
// to the mode nearest to m: inside m's half of the way to any other mode. A sample that reaches none lies
// between the modes (the mean of two reaches, or no reach at all), which is where a regression to the mean
// is expected to land.
#pragma once

#include <array>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

constexpr int kCoverageModes = 4;  // mode m: candidate m / 2, hand m % 2 (0 right, 1 left)

// steps x 4: the right wrist's dx, dy and the left wrist's dx, dy (pixels, cumulative from the current pose).
using WristTrack = Eigen::MatrixXd;

// A chunk's wrist track. Throws InputError if the prediction does not predict both wrists.
WristTrack wristTrack(const PolicyPrediction& prediction);
// The track of a known future: `future[s]` minus `current`, horizontal differences across the seam of an
// image `image_width` wide. Throws InputError when a wrist is missing (confidence 0) in `current` or `future`.
WristTrack wristTrack(const Body25Pose& current, const std::vector<Body25Pose>& future, int image_width);
// Mean over the steps and the two wrists of the Euclidean distance (pixels). Throws InputError for tracks of
// different lengths.
double trackDistance(const WristTrack& a, const WristTrack& b);

struct ModeCoverage {
  double coverage = 0.0;  // share of the modes reached by at least one sample
  // Of the samples that reached a mode, the share that reached a right-hand mode (NaN: none reached one).
  double right_hand_share = std::numeric_limits<double>::quiet_NaN();
  double between_share = 0.0;                 // share of the samples that reached no mode
  std::array<int, kCoverageModes> reached{};  // samples per mode
  double separation = 0.0;                    // the smallest distance between two modes (pixels)
};

// Throws InputError for no samples or tracks of different lengths.
ModeCoverage modeCoverage(const std::vector<WristTrack>& samples, const std::array<WristTrack, kCoverageModes>& modes);

}  // namespace diffusion_facilitator
