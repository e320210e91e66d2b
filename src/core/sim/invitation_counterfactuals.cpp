#include "diffusion_facilitator/core/sim/invitation_counterfactuals.h"

#include <cmath>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {
namespace {

const Body25Pose& facilitatorPose(const PeopleFrame& frame, int facilitator_id) {
  for (const Person& p : frame.people)
    if (p.id == facilitator_id) return p.keypoints;
  throw InputError("simulateInvitationCounterfactuals: the facilitator is missing from frame " +
                   std::to_string(frame.frame_index));
}

bool samePeople(const PeopleFrame& a, const PeopleFrame& b) {
  if (a.people.size() != b.people.size()) return false;
  for (std::size_t i = 0; i < a.people.size(); ++i)
    for (std::size_t j = 0; j < a.people[i].keypoints.size(); ++j) {
      const Keypoint &ka = a.people[i].keypoints[j], &kb = b.people[i].keypoints[j];
      if (ka.x != kb.x || ka.y != kb.y || ka.confidence != kb.confidence) return false;
    }
  return true;
}

}  // namespace

std::vector<InvitationCounterfactual> simulateInvitationCounterfactuals(const SimulatorConfig& config, int lookback,
                                                                        int horizon) {
  if (config.facilitator == FacilitatorSeat::kRobot)
    throw ConfigError("invitation counterfactuals need a human facilitator (facilitator: human)");
  // The session as drawn: its frames, and the frame at which each invitation was decided.
  Simulator base(config);
  std::vector<PeopleFrame> keypoints;
  std::vector<std::int64_t> decided_at;
  while (!base.done()) {
    const SimFrame& f = base.step();
    keypoints.push_back(f.keypoints);
    while (decided_at.size() < base.invites().size()) decided_at.push_back(f.index);
  }
  const int facilitator_id = base.facilitatorId();
  const std::vector<SpeakingTurn> turns = base.timeline();
  std::vector<int> participants;
  for (const SeatInfo& seat : base.sessionInfo("counterfactual").seats)
    if (seat.role == Role::kParticipant) participants.push_back(seat.id);

  std::vector<InvitationCounterfactual> out;
  for (std::size_t k = 0; k < decided_at.size(); ++k) {
    const std::int64_t current = decided_at[k] - 1;
    if (current - lookback < 0 || current + horizon >= base.frameCount()) continue;
    InvitationCounterfactual c;
    c.index = static_cast<int>(k);
    c.frame = current;
    c.drawn = base.invites()[k];
    c.observed.assign(keypoints.begin() + (current - lookback), keypoints.begin() + current + 1);
    c.turns = turns;
    c.participants = participants;
    for (int mode = 0; mode < kInvitationModes; ++mode) {
      SimulatorConfig forced = config;
      forced.discussion.force_invite_index = static_cast<int>(k);
      forced.discussion.force_invite_candidate = mode / 2;
      forced.discussion.force_invite_hand = mode % 2;
      Simulator copy(forced);
      while (!copy.done()) {
        const SimFrame& f = copy.step();
        if (f.index == current) {
          if (!samePeople(f.keypoints, keypoints[static_cast<std::size_t>(current)]))
            throw InputError("simulateInvitationCounterfactuals: forcing invitation " + std::to_string(k) +
                             " changed frame " + std::to_string(current) + ", before it was decided");
          if (mode == 0) c.current = facilitatorPose(f.truth, facilitator_id);
        }
        if (f.index > current)
          c.futures[static_cast<std::size_t>(mode)].push_back(facilitatorPose(f.truth, facilitator_id));
        if (f.index >= current + horizon) break;
      }
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace diffusion_facilitator
