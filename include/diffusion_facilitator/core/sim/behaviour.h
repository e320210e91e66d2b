// What each person does frame to frame: where they look, when they nod and how their hands move.
// Both kinds react to what is visible in the scene: who has the floor (the discussion state) and where the
// others' heads are.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>

#include "diffusion_facilitator/core/sim/arm_motion.h"
#include "diffusion_facilitator/core/sim/body_model.h"
#include "diffusion_facilitator/core/sim/discussion.h"
#include "diffusion_facilitator/core/sim/sim_config.h"

namespace diffusion_facilitator {

// What everyone can see at a frame: the discussion and the people's head positions (camera frame).
struct SceneView {
  const Discussion* discussion = nullptr;
  std::vector<int> ids;                // seat ids, in seat order
  std::vector<Eigen::Vector3d> heads;  // head centres, same order
  std::vector<Eigen::Vector3d> seat_origins;
  Eigen::Vector3d headOf(int id) const;
  Eigen::Vector3d seatOf(int id) const;
};

// Shared machinery: two arms, a head that turns toward a gaze target, nods.
class PersonBehaviour {
 public:
  PersonBehaviour(int id, const SeatFrame& seat, const BodyShape& shape, const SceneParams& scene, double drift_m,
                  std::uint64_t seed);
  virtual ~PersonBehaviour() = default;
  // Advances to time t and returns the body state for this frame.
  virtual BodyState update(double t, double dt, const SceneView& view) = 0;
  int id() const { return id_; }

 protected:
  // Queues a gesture of `strokes` strokes of `amplitude` metres with one hand, then the return to rest.
  void queueStrokes(int side, double amplitude, int strokes, double stroke_min_s, double stroke_max_s);
  // A short self-adjusting movement (touching the chin, shifting the hand on the table).
  void queueSmallMove(int side, double amplitude);
  // Beating time: `beats` up-down moves of `amplitude` at `hz` near the resting hand.
  void queueRhythm(int side, double amplitude, double hz, int beats);
  void startNod(double t, double amplitude, int cycles);
  BodyState finish(double t, double dt, const Eigen::Vector3d& gaze_target);
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  // Poisson event of `per_minute` in this frame.
  bool event(double per_minute, double dt) { return chance(1.0 - std::exp(-per_minute / 60.0 * dt)); }

  int id_;
  SeatFrame seat_;
  BodyShape shape_;
  SceneParams scene_;
  std::mt19937_64 rng_;
  ArmController arms_[2];
  double heading_ = 0.0;  // head yaw relative to the seat's forward, radians (+ toward the sitter's right)
  double nod_start_ = -1e9, nod_amplitude_ = 0.0;
  int nod_cycles_ = 0;
  double lean_ = 0.05, sway_amplitude_ = 0.0, sway_phase_ = 0.0, sway_hz_ = 0.6;
};

class ParticipantBehaviour : public PersonBehaviour {
 public:
  using PersonBehaviour::PersonBehaviour;
  BodyState update(double t, double dt, const SceneView& view) override;

 private:
  int look_at_ = -1;
  double next_look_change_ = 0.0;
};

class FacilitatorBehaviour : public PersonBehaviour {
 public:
  FacilitatorBehaviour(int id, const SeatFrame& seat, const BodyShape& shape, const SceneParams& scene,
                       const StyleParams& style, const DiscussionParams& discussion, std::uint64_t seed);
  // Non-const view: the facilitator's invitations change the discussion.
  BodyState update(double t, double dt, const SceneView& view) override;
  void act(double t, Discussion& discussion, const SceneView& view);
  const std::vector<Invitation>& invites() const { return invites_; }

 private:
  StyleParams style_;
  DiscussionParams discussion_;
  std::vector<Invitation> invites_;  // a multimodal choice each (which of the two quietest, which hand)
  int gaze_id_ = -1;
  double gaze_until_ = 0.0;
  double next_nod_ = 0.0;
  int last_turn_speaker_ = -2;                   // the speaker at the previous frame (-1: silence)
  static constexpr double kGazeReactionS = 0.3;  // from a new speaker's first frame to the facilitator's look
};

}  // namespace diffusion_facilitator
