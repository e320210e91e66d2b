#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/sim/behaviour.h"

namespace diffusion_facilitator {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Eigen::Vector3d SceneView::headOf(int id) const {
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (ids[i] == id) return heads[i];
  return Eigen::Vector3d::Zero();
}

Eigen::Vector3d SceneView::seatOf(int id) const {
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (ids[i] == id) return seat_origins[i];
  return Eigen::Vector3d::Zero();
}

PersonBehaviour::PersonBehaviour(int id, const SeatFrame& seat, const BodyShape& shape, const SceneParams& scene,
                                 double drift_m, std::uint64_t seed)
    : id_(id), seat_(seat), shape_(shape), scene_(scene), rng_(seed) {
  for (int side = 0; side < 2; ++side) arms_[side] = ArmController(restingWrist(side, shape, scene), drift_m);
  lean_ = uniform(0.0, 0.12);
  sway_phase_ = uniform(0.0, 2 * kPi);
}

void PersonBehaviour::queueStrokes(int side, double amplitude, int strokes, double stroke_min_s, double stroke_max_s) {
  const double sign = side == 0 ? 1.0 : -1.0;
  // Gesture space in front of the chest, on the gesturing hand's side.
  const Eigen::Vector3d centre(uniform(0.25, 0.42), sign * uniform(0.02, 0.22),
                               shape_.torso_length - uniform(0.12, 0.3));
  // Strokes go back and forth along one direction, mostly up-down and sideways.
  Eigen::Vector3d dir(uniform(-0.4, 0.4), uniform(-1.0, 1.0), uniform(-1.0, 1.0));
  if (dir.norm() < 1e-3) dir = Eigen::Vector3d::UnitZ();
  dir.normalize();
  arms_[side].push({centre - dir * amplitude * 0.5, uniform(stroke_min_s, stroke_max_s) * 1.3, uniform(0.0, 0.15)});
  for (int k = 0; k < strokes; ++k) {
    const double s = (k % 2 == 0) ? 0.5 : -0.5;
    const double a = amplitude * uniform(0.7, 1.0);
    arms_[side].push({centre + dir * a * s, uniform(stroke_min_s, stroke_max_s), uniform(0.0, 0.2)});
  }
  arms_[side].pushReturn(uniform(stroke_min_s, stroke_max_s) * 1.5, uniform(0.0, 0.3));
}

void PersonBehaviour::queueSmallMove(int side, double amplitude) {
  const Eigen::Vector3d rest = arms_[side].rest();
  Eigen::Vector3d d(uniform(-1, 0.3), uniform(-1, 1), uniform(-0.2, 1));
  d.normalize();
  arms_[side].push({rest + d * amplitude, uniform(0.5, 0.9), uniform(0.4, 2.5)});
  arms_[side].pushReturn(uniform(0.6, 1.0), 0.0);
}

void PersonBehaviour::queueRhythm(int side, double amplitude, double hz, int beats) {
  const Eigen::Vector3d base = arms_[side].rest() + Eigen::Vector3d(-0.08, 0.0, 0.06 + amplitude * 0.5);
  const double half = 0.5 / hz;
  arms_[side].push({base, 0.5, 0.0});
  for (int k = 0; k < beats; ++k) {
    const double a = amplitude * uniform(0.8, 1.1);
    arms_[side].push({base + Eigen::Vector3d(uniform(-0.01, 0.01), uniform(-0.01, 0.01), -a * 0.5), half, 0.0});
    arms_[side].push({base + Eigen::Vector3d(0.0, 0.0, a * 0.5), half, 0.0});
  }
  arms_[side].pushReturn(0.5);
}

void PersonBehaviour::startNod(double t, double amplitude, int cycles) {
  nod_start_ = t;
  nod_amplitude_ = amplitude;
  nod_cycles_ = cycles;
}

BodyState PersonBehaviour::finish(double t, double dt, const Eigen::Vector3d& gaze_target) {
  BodyState s;
  const Eigen::Vector3d own_head = seat_.origin + seat_.up * (shape_.torso_length + 0.2);
  const Eigen::Vector3d v = gaze_target - own_head;
  double target_yaw = std::atan2(v.dot(seat_.right), v.dot(seat_.forward));
  target_yaw = std::clamp(target_yaw, -1.3, 1.3);
  // Heads turn quickly and settle: a first-order approach with a 0.2 s time constant.
  heading_ += (target_yaw - heading_) * (1.0 - std::exp(-dt / 0.2));
  s.head_forward = seat_.forward * std::cos(heading_) + seat_.right * std::sin(heading_);
  // Nods: down-and-up cycles of 0.55 s.
  const double nod_phase = (t - nod_start_) / 0.55;
  s.head_pitch = 0.05;
  if (nod_phase >= 0 && nod_phase < nod_cycles_)
    s.head_pitch += nod_amplitude_ * 0.5 * (1.0 - std::cos(2 * kPi * nod_phase));
  s.lean_forward = lean_;
  s.sway = sway_amplitude_ * std::sin(2 * kPi * sway_hz_ * t + sway_phase_);
  s.breathing = 0.004 * std::sin(2 * kPi * 0.25 * t + sway_phase_);
  for (int side = 0; side < 2; ++side) s.wrist_local[side] = arms_[side].update(t, dt, rng_);
  return s;
}

BodyState ParticipantBehaviour::update(double t, double dt, const SceneView& view) {
  const DiscussionState& d = view.discussion->state();
  const bool speaking = d.speaker == id_;
  // Listeners look at whoever has the floor; a speaker looks around at the listeners.
  if (d.speaker >= 0 && !speaking) {
    look_at_ = d.speaker;
  } else if (t >= next_look_change_ || look_at_ == id_ || look_at_ < 0) {
    std::uniform_int_distribution<std::size_t> pick(0, view.ids.size() - 1);
    int who = view.ids[pick(rng_)];
    if (who == id_) who = view.discussion->facilitatorId();
    look_at_ = who;
    next_look_change_ = t + uniform(1.5, 4.0);
  }
  if (speaking) {
    if (!arms_[0].busy() && !arms_[1].busy() && event(9.0, dt)) {
      const int side = chance(0.6) ? 0 : 1;
      queueStrokes(side, uniform(0.05, 0.25), 1 + static_cast<int>(uniform(0, 3)), 0.3, 0.6);
    }
  } else {
    if (d.speaker >= 0 && d.turn_elapsed > 4.0 && t - nod_start_ > 3.0 && event(6.0, dt))
      startNod(t, uniform(0.05, 0.12), 1 + static_cast<int>(uniform(0, 2)));
    for (int side = 0; side < 2; ++side)
      if (!arms_[side].busy() && event(0.6, dt)) queueSmallMove(side, uniform(0.03, 0.12));
  }
  return finish(t, dt, view.headOf(look_at_));
}

}  // namespace diffusion_facilitator
