// Wrist motion of one arm: minimum-jerk moves between keyframes (the bell-shaped speed profile of human
// reaching), holds, and a slow drift when the hand rests.
#pragma once

#include <deque>
#include <random>

#include <Eigen/Core>

namespace diffusion_facilitator {

struct ArmKeyframe {
  Eigen::Vector3d target;  // seat frame (forward, right, up), metres
  double move_s = 0.4;
  double hold_s = 0.0;
};

class ArmController {
 public:
  ArmController() = default;
  ArmController(const Eigen::Vector3d& rest, double drift_m);

  // Appends a keyframe after those already queued.
  void push(const ArmKeyframe& keyframe) { queue_.push_back(keyframe); }
  // Moves (from wherever the hand is) back to rest after the queue.
  void pushReturn(double move_s, double hold_s = 0.0) { push({rest_, move_s, hold_s}); }
  bool busy() const { return active_ || !queue_.empty(); }
  const Eigen::Vector3d& rest() const { return rest_; }

  // Advances to time t (seconds) and returns the wrist position, seat frame.
  Eigen::Vector3d update(double t, double dt, std::mt19937_64& rng);

 private:
  Eigen::Vector3d rest_{0, 0, 0};
  double drift_m_ = 0.0;
  std::deque<ArmKeyframe> queue_;
  bool active_ = false;
  Eigen::Vector3d base_{0, 0, 0}, from_{0, 0, 0}, to_{0, 0, 0};
  double start_ = 0, move_ = 0, hold_ = 0;
  Eigen::Vector3d drift_a_{0, 0, 0}, drift_{0, 0, 0};
};

}  // namespace diffusion_facilitator
