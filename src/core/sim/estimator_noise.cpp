#include "diffusion_facilitator/core/sim/estimator_noise.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

namespace {
constexpr double kPi = 3.14159265358979323846;
bool isLimbEnd(int j) { return j == kRWrist || j == kLWrist || j == kRElbow || j == kLElbow; }
}  // namespace

EstimatorNoise::EstimatorNoise(const EstimatorNoiseParams& params, const EquirectGeometry& geometry, double fps,
                               std::size_t people, std::uint64_t seed)
    : params_(params), geometry_(geometry), dt_(1.0 / fps), rng_(seed), state_(people) {
  // The first large failure of each limb end falls anywhere in the first interval, so every session at
  // least large_interval_max_s long has one.
  for (auto& person : state_)
    for (auto& j : person) j.next_large = uniform(0.0, params_.large_interval_max_s);
}

Body25Pose EstimatorNoise::apply(std::size_t person, const Body25Pose& clean, const Body25Pose& clean_previous,
                                 double large_outlier_px, double t) {
  Body25Pose out{};
  std::normal_distribution<double> n(0.0, 1.0);
  const double rho = std::exp(-dt_ / 0.8);
  const double drift_gain = params_.drift_px * std::sqrt(1.0 - rho * rho);
  const int h = geometry_.height();
  for (int j = 0; j < 25; ++j) {
    JointState& s = state_[person][j];
    // Random draws happen for every joint in every frame, so the stream does not depend on visibility.
    const double nx = n(rng_), ny = n(rng_), dx = n(rng_), dy = n(rng_);
    const double u_drop = uniform(0, 1), u_small = uniform(0, 1), u_conf = uniform(0, 1);
    s.drift_x = rho * s.drift_x + drift_gain * dx;
    s.drift_y = rho * s.drift_y + drift_gain * dy;
    if (isLimbEnd(j) && t >= s.next_large) {
      s.large_pending = true;
      s.next_large = t + uniform(params_.large_interval_min_s, params_.large_interval_max_s);
    }
    const bool was_valid = s.was_valid;
    s.was_valid = false;
    const Keypoint& c = clean[j];
    if (!c.valid()) {
      s.outlier = 0;
      continue;
    }
    if (s.dropout > 0) {
      --s.dropout;
      continue;
    }
    // A failure waits for a frame that follows a seen one, so that it shows as a jump.
    const bool large_due = s.large_pending && was_valid;
    const double rate = isLimbEnd(j) ? params_.dropout_rate * 2.0 : params_.dropout_rate;
    if (!large_due && u_drop < rate) {
      s.dropout = 1 + static_cast<int>(uniform(0, 6));
      continue;
    }
    s.was_valid = true;
    double speed = 0.0;
    if (clean_previous[j].valid())
      speed = geometry_.seamAwareDistance({clean_previous[j].x, clean_previous[j].y}, {c.x, c.y});
    const double sigma = params_.jitter_px + params_.jitter_motion_gain * speed;
    double x = c.x + s.drift_x + sigma * nx;
    double y = c.y + s.drift_y + sigma * ny;
    double conf = params_.min_confidence + (params_.max_confidence - params_.min_confidence) * std::sqrt(u_conf);
    if (large_due && large_outlier_px > 0) {
      // A large failure: for one frame the point lands far off, then the estimator loses it.
      const double a = uniform(0, 2 * kPi), m = large_outlier_px * uniform(0.8, 1.0);
      double ox = m * std::cos(a), oy = m * std::sin(a);
      if (y + oy < 0 || y + oy > h - 1) oy = -oy;
      x += ox;
      y += oy;
      conf = params_.min_confidence * uniform(0.6, 1.0);
      s.dropout = 2 + static_cast<int>(uniform(0, 4));
      s.outlier = 0;
      s.large_pending = false;
    } else {
      if (s.outlier == 0 && u_small < params_.small_outlier_rate + params_.outlier_motion_gain * speed) {
        const double a = uniform(0, 2 * kPi), m = uniform(params_.small_outlier_min_px, params_.small_outlier_max_px);
        s.off_x = m * std::cos(a);
        s.off_y = m * std::sin(a);
        s.outlier = 1 + static_cast<int>(uniform(0, 2));
      }
      if (s.outlier > 0) {
        x += s.off_x;
        y += s.off_y;
        conf *= 0.6;
        --s.outlier;
      }
    }
    out[j] = {geometry_.wrapX(x), std::clamp(y, 0.0, static_cast<double>(h - 1)), conf};
  }
  return out;
}

}  // namespace diffusion_facilitator
