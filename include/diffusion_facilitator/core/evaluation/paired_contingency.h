// Does a policy follow the discussion better than a control does, at the same moments? The head at turn
// onsets (head_contingency.h) and the reach at invitations (invitation_reach.h) of one rollout have intervals
// as wide as a few dozen moments allow, so a policy and a control are hard to tell apart one rollout at a
// time. Here the rollouts of both, over several sessions and seeds, are paired moment by moment: each moment
// of a reference session (a participant's turn, an invitation, a control moment) is scored once for the
// policy (the mean over its rollouts of that session, e.g. its training seeds) and once for the control (the
// mean over its rollouts, e.g. its sampling seeds), and the interval is that of the mean paired difference,
// moments resampled one by one (they lie seconds apart, as in the per-rollout summaries).
//
// A moment counts when both sides observed it: a turn in whose window one rollout's head was not measurable
// is left out of the pair, not scored as a miss.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/evaluation/head_contingency.h"
#include "diffusion_facilitator/core/evaluation/invitation_reach.h"

namespace diffusion_facilitator {

class Session;

// What one rollout (or any session with a facilitator) did at the moments of its reference session.
struct ContingencyMoments {
  // Which reference session the moments belong to: rollouts of the same robot-seat session share it (the
  // style, the seed and the frame count; a recording without a seed is told apart by its frame count only).
  std::string reference;
  std::vector<TurnOnsetHead> turns;
  std::vector<WindowReach> invitations;
  std::vector<WindowReach> control_moments;
};

ContingencyMoments contingencyMoments(const Session& session, const SkeletonGeometry& geometry);

// One measure for both sides on the paired moments, and their difference (policy - control).
struct PairedMeasure {
  Interval policy;
  Interval control;
  Interval difference;
};

struct PairedContingency {
  PairedMeasure head_toward;     // share of turns whose head turned toward the new speaker
  PairedMeasure head_angle_deg;  // angle between the head and the new speaker (smaller is nearer)
  PairedMeasure head_turned;  // share of turns over whose first second the head turned 5 deg or more toward the speaker
  PairedMeasure head_approach_deg;
  PairedMeasure head_speaker_minus_decoy;  // the turn toward the new speaker minus that toward the others  // how far
                                           // it turned toward them, degrees
  PairedMeasure invitation_toward;         // share of invitations reached toward a candidate
  PairedMeasure control_reached;           // share of control moments reached at all
  // (policy's lift) - (control's lift), with lift = invitation_toward - control_reached; the invitations and
  // the control moments resampled independently, each paired.
  Interval lift_difference;
  int references = 0;  // reference sessions that both sides have
};

// Throws InputError when no reference session is in both lists.
PairedContingency comparePairedContingency(const std::vector<ContingencyMoments>& policy,
                                           const std::vector<ContingencyMoments>& control, int resamples = 2000,
                                           std::uint64_t seed = 0);

}  // namespace diffusion_facilitator
