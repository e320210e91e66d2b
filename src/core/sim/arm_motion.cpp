#include "diffusion_facilitator/core/sim/arm_motion.h"

#include <algorithm>
#include <cmath>

namespace diffusion_facilitator {

ArmController::ArmController(const Eigen::Vector3d& rest, double drift_m)
    : rest_(rest), drift_m_(drift_m), base_(rest), from_(rest), to_(rest) {}

Eigen::Vector3d ArmController::update(double t, double dt, std::mt19937_64& rng) {
  if (!active_ && !queue_.empty()) {
    const ArmKeyframe k = queue_.front();
    queue_.pop_front();
    active_ = true;
    from_ = base_;
    to_ = k.target;
    start_ = t;
    move_ = std::max(k.move_s, 1e-3);
    hold_ = std::max(k.hold_s, 0.0);
  }
  if (active_) {
    const double s = std::clamp((t - start_) / move_, 0.0, 1.0);
    // Minimum-jerk profile: 10 s^3 - 15 s^4 + 6 s^5.
    const double m = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
    base_ = from_ + (to_ - from_) * m;
    if (t - start_ >= move_ + hold_) active_ = false;
  }
  // Drift: white noise through two first-order low-passes, so the hand wanders smoothly.
  std::normal_distribution<double> n(0.0, 1.0);
  const double a1 = std::exp(-dt / 1.2), a2 = std::exp(-dt / 0.35);
  const double g = drift_m_ * std::sqrt(1.0 - a1 * a1);
  for (int i = 0; i < 3; ++i) drift_a_[i] = a1 * drift_a_[i] + g * n(rng);
  drift_ = a2 * drift_ + (1.0 - a2) * drift_a_;
  return base_ + drift_;
}

}  // namespace diffusion_facilitator
