// Turn-taking of the discussion: who has the floor, for how long, and the silences between turns.
// Some silences grow long because nobody takes the floor; those end only when the facilitator invites
// someone (FacilitatorBehaviour calls invite()).
#pragma once

#include <random>
#include <vector>

#include "diffusion_facilitator/core/session/speaking_timeline.h"
#include "diffusion_facilitator/core/sim/sim_config.h"

namespace diffusion_facilitator {

struct DiscussionState {
  int speaker = -1;           // seat id of who has the floor, -1 in a silence
  double turn_elapsed = 0.0;  // seconds into the current turn
  double silence_elapsed = 0.0;
  bool invite_pending = false;  // the facilitator has invited someone who has not started yet
};

class Discussion {
 public:
  Discussion(const DiscussionParams& params, const std::vector<SeatSpec>& seats, double facilitator_share,
             std::uint64_t seed);

  void step(double t, double dt);
  const DiscussionState& state() const { return state_; }
  // End of the last turn of seat `id`, or -1e9 if it has not spoken yet.
  double lastSpoke(int id) const;
  // Total speaking time of seat `id` so far.
  double spokenSeconds(int id) const;
  // Seat `id` takes the floor at `start_s` (the facilitator's invitation).
  void invite(int id, double start_s);
  // Completed turns and the current one (end = now).
  std::vector<SpeakingTurn> timeline(double now) const;
  int facilitatorId() const { return facilitator_id_; }
  const std::vector<int>& participantIds() const { return participant_ids_; }

 private:
  void startTurn(int speaker, double t, bool invited);
  int chooseSpeaker();

  DiscussionParams params_;
  double facilitator_share_;
  std::mt19937_64 rng_;
  int facilitator_id_ = -1;
  std::vector<int> participant_ids_;
  std::vector<double> talkativeness_;  // per participant index
  std::vector<int> all_ids_;
  std::vector<double> last_spoke_, spoken_;  // by position in all_ids_
  std::vector<SpeakingTurn> turns_;
  DiscussionState state_;
  double turn_end_ = 0.0;
  double next_start_ = 0.0;  // start of the next turn in a silence; +inf when nobody will take the floor
  int pending_speaker_ = -1;
  bool pending_invited_ = false;
  int last_speaker_ = -1;
};

}  // namespace diffusion_facilitator
