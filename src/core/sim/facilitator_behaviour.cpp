#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/sim/behaviour.h"

namespace diffusion_facilitator {

FacilitatorBehaviour::FacilitatorBehaviour(int id, const SeatFrame& seat, const BodyShape& shape,
                                           const SceneParams& scene, const StyleParams& style,
                                           const DiscussionParams& discussion, std::uint64_t seed)
    : PersonBehaviour(id, seat, shape, scene, style.idle_drift_m, seed), style_(style), discussion_(discussion) {
  sway_amplitude_ = style.sway_m;
  sway_hz_ = 0.5 + uniform(0.0, 0.3);
}

void FacilitatorBehaviour::act(double t, Discussion& discussion, const SceneView& view) {
  const DiscussionState& d = discussion.state();
  // A silence that nobody breaks: invite one of the two quietest participants, with either hand. Both
  // choices are coin flips, so the same observation can be followed by four different actions.
  if (d.speaker < 0 && !d.invite_pending && d.silence_elapsed > discussion_.long_pause_s && !arms_[0].busy() &&
      !arms_[1].busy()) {
    std::vector<int> ids = discussion.participantIds();
    std::sort(ids.begin(), ids.end(), [&](int a, int b) {
      const double sa = discussion.spokenSeconds(a), sb = discussion.spokenSeconds(b);
      return sa != sb ? sa < sb : a < b;
    });
    Invitation e;
    e.time_s = t;
    e.candidates = {ids[0], ids.size() > 1 ? ids[1] : ids[0]};
    e.target = chance(0.5) ? e.candidates[0] : e.candidates[1];
    int hand = chance(0.5) ? 0 : 1;  // the arm's index: 0 right, 1 left
    if (static_cast<int>(invites_.size()) == discussion_.force_invite_index) {
      e.target = e.candidates[static_cast<std::size_t>(discussion_.force_invite_candidate)];
      hand = discussion_.force_invite_hand;
    }
    e.right_hand = hand == 0;
    // Reach from the shoulder toward the invited person's seat, palm up at chest height.
    const Eigen::Vector3d to = view.seatOf(e.target) - seat_.origin;
    Eigen::Vector3d dir(to.dot(seat_.forward), to.dot(seat_.right), 0.0);
    dir.normalize();
    const Eigen::Vector3d shoulder = shoulderLocal(hand, shape_);
    const double reach = style_.invite_reach_m * uniform(0.85, 1.1);
    Eigen::Vector3d target = shoulder + dir * reach;
    target.x() = std::max(target.x(), 0.22);
    target.z() = shape_.torso_length - uniform(0.12, 0.22);
    const double move = uniform(0.45, 0.7);
    arms_[hand].push({target, move, uniform(0.8, 1.4)});
    arms_[hand].pushReturn(uniform(0.6, 0.9));
    discussion.invite(e.target, t + move + uniform(0.2, 0.6));
    invites_.push_back(e);
    gaze_id_ = e.target;
    gaze_until_ = t + 2.5;
  }
}

BodyState FacilitatorBehaviour::update(double t, double dt, const SceneView& view) {
  const DiscussionState& d = view.discussion->state();
  const bool speaking = d.speaker == id_;
  // Gaze follows the speaker; while speaking, the facilitator looks around the group. A participant who
  // takes the floor draws the eyes within a reaction time, whatever the facilitator was looking at (without
  // this a look-around hold kept them looking elsewhere for up to 3.5 s into the turn).
  if (d.speaker >= 0 && !speaking && d.speaker != last_turn_speaker_)
    gaze_until_ = std::min(gaze_until_, t + kGazeReactionS);
  last_turn_speaker_ = d.speaker;
  if (t >= gaze_until_) {
    if (d.speaker >= 0 && !speaking) {
      gaze_id_ = d.speaker;
    } else {
      const auto& ps = view.discussion->participantIds();
      std::uniform_int_distribution<std::size_t> pick(0, ps.size() - 1);
      gaze_id_ = ps[pick(rng_)];
      gaze_until_ = t + uniform(1.5, 3.5);
    }
  }
  // Nods in long turns of a participant, every few seconds.
  if (d.speaker >= 0 && !speaking && d.turn_elapsed > discussion_.long_turn_s && t >= next_nod_) {
    startNod(t, style_.nod_amplitude_rad * uniform(0.7, 1.2), 1 + static_cast<int>(uniform(0, 2)));
    next_nod_ = t + uniform(2.0, 4.5);
  }
  const bool free = !arms_[0].busy() && !arms_[1].busy();
  if (free) {
    const double mid = 0.5 * (style_.gesture_min_m + style_.gesture_max_m);
    if (event(style_.rhythm_rate, dt)) {
      // Musicians beat time with the right hand, as a conductor does.
      queueRhythm(0, style_.rhythm_amplitude_m, style_.rhythm_hz * uniform(0.85, 1.15),
                  6 + static_cast<int>(uniform(0, 10)));
    } else if (speaking && event(style_.speak_gesture_rate, dt)) {
      const int side = chance(0.5) ? 0 : 1;
      const int strokes =
          style_.strokes_min + static_cast<int>(uniform(0, style_.strokes_max - style_.strokes_min + 1 - 1e-9));
      queueStrokes(side, uniform(style_.gesture_min_m, style_.gesture_max_m), strokes, style_.stroke_min_s,
                   style_.stroke_max_s);
    } else if (!speaking && event(style_.listen_gesture_rate, dt)) {
      // Listening: backchannel gestures, smaller and with fewer strokes.
      const int side = chance(0.5) ? 0 : 1;
      if (chance(0.7))
        queueStrokes(side, uniform(style_.gesture_min_m, mid), 1 + static_cast<int>(uniform(0, style_.strokes_min)),
                     style_.stroke_min_s, style_.stroke_max_s);
      else
        queueSmallMove(side, uniform(style_.gesture_min_m, mid) * 0.6);
    }
  }
  Eigen::Vector3d target = view.headOf(gaze_id_);
  if (gaze_id_ < 0) target = seat_.origin + seat_.forward * 3.0;
  return finish(t, dt, target);
}

}  // namespace diffusion_facilitator
