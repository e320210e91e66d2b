// Turns clean projected keypoints into what a pose estimator gives: jitter that grows with motion blur,
// a slowly wandering offset, points that go missing for a few frames, occasional outlier jumps and,
// on the limb ends, rare large failures (a wrist snapped onto something else) after which the point is
// lost for a few frames. Confidences are drawn like an estimator's.
#pragma once

#include <random>
#include <vector>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/sim/sim_config.h"

namespace diffusion_facilitator {

class EstimatorNoise {
 public:
  EstimatorNoise(const EstimatorNoiseParams& params, const EquirectGeometry& geometry, double fps, std::size_t people,
                 std::uint64_t seed);

  // `person` indexes the people (seat order); `large_outlier_px` is the size of this recording's large
  // failures for that person. `clean_previous` is the previous frame's clean pose (for motion blur).
  Body25Pose apply(std::size_t person, const Body25Pose& clean, const Body25Pose& clean_previous,
                   double large_outlier_px, double t);

 private:
  struct JointState {
    double drift_x = 0, drift_y = 0;
    int dropout = 0;
    int outlier = 0;
    double off_x = 0, off_y = 0;
    double next_large = 0;
    bool large_pending = false;  // due, waiting for a frame where the point was seen just before
    bool was_valid = false;      // output of the previous frame
  };
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

  EstimatorNoiseParams params_;
  EquirectGeometry geometry_;
  double dt_;
  std::mt19937_64 rng_;
  std::vector<std::array<JointState, 25>> state_;
};

}  // namespace diffusion_facilitator
