// Counterfactual copies of a simulated session at its invitations: the facilitator's invitation of a quiet
// participant is a four-way choice (which of the two quietest candidates, which hand), drawn by coin flips.
// For every invitation of a session, the same session is simulated four more times with that invitation
// forced to each choice (DiscussionParams::force_invite_*; the random stream otherwise unchanged), so that
// the observation before it is one and the same and each of the four futures is known. This is what the
// experiment's mode coverage is measured on (core/evaluation/mode_coverage.h): a policy that keeps the modes
// apart reaches several of them, a regression to the mean reaches none.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/sim/behaviour.h"
#include "diffusion_facilitator/core/sim/sim_config.h"

namespace diffusion_facilitator {

// Mode m: candidate m / 2 (0: the quietest), hand m % 2 (0 right, 1 left).
constexpr int kInvitationModes = 4;

struct InvitationCounterfactual {
  int index = -1;           // the invitation's number in the session
  std::int64_t frame = -1;  // the last frame before the decision: the observation's current frame
  Invitation drawn;         // what the session itself drew
  // Estimator keypoints of frames frame - lookback .. frame (oldest first): what a policy observes. The same
  // in all four copies.
  std::vector<PeopleFrame> observed;
  Body25Pose current;  // the facilitator's clean pose at `frame`
  // The drawn session's speaking timeline and its participants' seat ids: the discussion context's oracle
  // (what has happened by the observation's stamp is the same in all four copies).
  std::vector<SpeakingTurn> turns;
  std::vector<int> participants;
  // Per mode: the facilitator's clean pose at frame + 1 .. frame + horizon.
  std::array<std::vector<Body25Pose>, kInvitationModes> futures;
};

// The session of `config` (its invitations as drawn) and, for each invitation that has `lookback` frames
// before it and `horizon` after it, the four forced copies, each simulated only as far as it needs.
// Throws ConfigError for a robot-seat session (no facilitator to invite) and InputError when a copy's
// observation differs from the session's (the forcing leaked into the past: a simulator bug).
std::vector<InvitationCounterfactual> simulateInvitationCounterfactuals(const SimulatorConfig& config, int lookback,
                                                                        int horizon);

}  // namespace diffusion_facilitator
