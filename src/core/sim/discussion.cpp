#include "diffusion_facilitator/core/sim/discussion.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace diffusion_facilitator {

namespace {
constexpr double kNever = -1e9;
}

Discussion::Discussion(const DiscussionParams& params, const std::vector<SeatSpec>& seats, double facilitator_share,
                       std::uint64_t seed)
    : params_(params), facilitator_share_(facilitator_share), rng_(seed) {
  for (const SeatSpec& s : seats) {
    all_ids_.push_back(s.id);
    if (s.role == Role::kFacilitator)
      facilitator_id_ = s.id;
    else
      participant_ids_.push_back(s.id);
  }
  std::uniform_real_distribution<double> talk(0.3, 1.7);
  for (std::size_t i = 0; i < participant_ids_.size(); ++i) talkativeness_.push_back(talk(rng_));
  last_spoke_.assign(all_ids_.size(), kNever);
  spoken_.assign(all_ids_.size(), 0.0);
  // The facilitator opens the discussion.
  pending_speaker_ = facilitator_id_;
  next_start_ = std::uniform_real_distribution<double>(0.5, 2.0)(rng_);
}

double Discussion::lastSpoke(int id) const {
  for (std::size_t i = 0; i < all_ids_.size(); ++i)
    if (all_ids_[i] == id) return last_spoke_[i];
  return kNever;
}

double Discussion::spokenSeconds(int id) const {
  for (std::size_t i = 0; i < all_ids_.size(); ++i)
    if (all_ids_[i] == id) return spoken_[i];
  return 0.0;
}

int Discussion::chooseSpeaker() {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (last_speaker_ != facilitator_id_ && u(rng_) < facilitator_share_) return facilitator_id_;
  std::vector<double> w;
  for (std::size_t i = 0; i < participant_ids_.size(); ++i)
    w.push_back(participant_ids_[i] == last_speaker_ ? 0.05 : talkativeness_[i]);
  std::discrete_distribution<int> pick(w.begin(), w.end());
  return participant_ids_[pick(rng_)];
}

void Discussion::startTurn(int speaker, double t, bool invited) {
  std::lognormal_distribution<double> len(std::log(params_.turn_median_s), params_.turn_sigma);
  double d = std::clamp(len(rng_), 1.0, 8.0 * params_.turn_median_s);
  state_.speaker = speaker;
  state_.turn_elapsed = 0.0;
  state_.silence_elapsed = 0.0;
  state_.invite_pending = false;
  turn_end_ = t + d;
  turns_.push_back({speaker, t, t + d, invited});
}

void Discussion::invite(int id, double start_s) {
  pending_speaker_ = id;
  pending_invited_ = true;
  next_start_ = start_s;
  state_.invite_pending = true;
}

void Discussion::step(double t, double dt) {
  if (state_.speaker >= 0) {
    state_.turn_elapsed += dt;
    if (t >= turn_end_) {
      for (std::size_t i = 0; i < all_ids_.size(); ++i)
        if (all_ids_[i] == state_.speaker) {
          last_spoke_[i] = t;
          spoken_[i] += state_.turn_elapsed;
        }
      turns_.back().end_s = t;
      last_speaker_ = state_.speaker;
      state_.speaker = -1;
      state_.silence_elapsed = 0.0;
      std::uniform_real_distribution<double> u(0.0, 1.0);
      if (u(rng_) < params_.invite_pause_prob) {
        next_start_ = std::numeric_limits<double>::infinity();  // an awkward silence: waits for an invitation
        pending_speaker_ = -1;
      } else {
        std::exponential_distribution<double> pause(1.0 / params_.pause_mean_s);
        next_start_ = t + std::min(pause(rng_) + 0.15, params_.long_pause_s * 0.9);
        pending_speaker_ = chooseSpeaker();
      }
      pending_invited_ = false;
    }
    return;
  }
  state_.silence_elapsed += dt;
  if (t >= next_start_) {
    const int who = pending_speaker_ >= 0 ? pending_speaker_ : chooseSpeaker();
    startTurn(who, t, pending_invited_);
    pending_speaker_ = -1;
    pending_invited_ = false;
  }
}

std::vector<SpeakingTurn> Discussion::timeline(double now) const {
  std::vector<SpeakingTurn> out = turns_;
  if (!out.empty() && state_.speaker >= 0) out.back().end_s = std::min(out.back().end_s, now);
  return out;
}

}  // namespace diffusion_facilitator
