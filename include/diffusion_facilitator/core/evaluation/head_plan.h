// Does the policy plan to turn its head toward a new speaker when it sees what its training facilitator saw?
// The closed loop (head_contingency.h) scores the head a policy drives, and there the policy sees its own
// generated pose, which may look anywhere; a policy that never learned to turn toward the speaker and one
// that learned it only from the poses its human facilitator held (whose head was always on the speaker, so
// it never had to correct) both fail there. Open loop they differ: at each counted turn onset of a session
// with its human facilitator, the policy is given the observation of that moment (the human in the
// facilitator's slot, as in training) and plans chunks; each plan moves the human's pose at the onset, and its
// approach is how far the planned head turns toward the new speaker by the chunk's last step (headApproachDeg,
// degrees). The human's own approach over the same steps is the truth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/evaluation/head_contingency.h"

namespace diffusion_facilitator {

class FacilitatorPolicy;
class Session;

struct TurnHeadPlan {
  TurnOnsetHead turn;                 // the turn as headAtTurnOnsets counts it (the human's head)
  double planned_approach_deg = 0.0;  // the mean over the plans whose head could be measured (NaN: none)
  double truth_approach_deg = 0.0;    // the human's, from the onset to the same step (NaN: not measured)
  // The same plans' turn toward the other participants (the mean over every seat but the speaker's and
  // the facilitator's that lies off straight across): a head that only swings back to the middle, or moves
  // the most from where the previous speaker held it, turns toward them as much as toward the new speaker.
  double planned_decoy_deg = 0.0;
  double truth_decoy_deg = 0.0;
};

// Whose motion the planning history shows in the facilitator's slot.
enum class PlanHistory {
  // The human's own, as in training. By `delay_s` into a turn the human's head has begun to turn toward the
  // speaker and the history shows it, so a plan can follow the speaker by carrying that turn on without
  // reading anyone else.
  kLive,
  // The human's pose at the turn's onset, in every frame of the history and as the plan's start: only the
  // participants show who speaks (their heads turn toward the speaker from the onset on). This is the closed
  // loop's situation when the robot has not reacted yet. The truth is then the human's approach from the
  // onset, over the delay and the chunk.
  kHeldAtOnset,
};
std::string planHistoryName(PlanHistory history);
// "live", "held_at_onset"; throws ConfigError otherwise (`what` names the setting).
PlanHistory parsePlanHistory(const std::string& name, const std::string& what);

// The plan is made `delay_s` after the onset (from that frame's observation and pose): a new speaker's
// listeners turn to them from the onset on, so the cue grows over the first few frames, while the simulated
// human looks within 0.3 s (docs/simulator.md).
//
// One entry per counted turn of `session` whose planning frame has a measurable facilitator head and a full
// history before it (the first frames of a session have none; the policy's observation would be padded).
// `samples` plans per turn (predictSamples). Throws InputError for samples < 1 or a negative delay; what
// the policy throws passes through.
std::vector<TurnHeadPlan> planHeadAtTurnOnsets(const Session& session, FacilitatorPolicy& policy,
                                               const SkeletonGeometry& geometry, int samples, double delay_s = 0.0,
                                               PlanHistory own_history = PlanHistory::kLive,
                                               const HeadContingencyOptions& options = {});

// Means over the turns with 95% bootstrap intervals (turns resampled one by one).
struct HeadPlanSummary {
  Interval planned_approach_deg;
  Interval truth_approach_deg;
  Interval planned_minus_truth;
  // Toward the new speaker minus toward the others, paired per turn: what follows the speaker.
  Interval planned_speaker_minus_decoy;
  Interval truth_speaker_minus_decoy;
};
HeadPlanSummary summarizeHeadPlans(const std::vector<TurnHeadPlan>& plans, int resamples = 2000,
                                   std::uint64_t seed = 0);
// Two policies' plans on the same turns, in the same order (planHeadAtTurnOnsets of the same sessions with
// the same history), paired per turn: the difference a - b of the planned approach, and of the planned turn
// toward the new speaker minus that toward the others (what follows the speaker: a policy that turns
// further toward everyone at a new speaker gains on the first and not on the second).
struct PairedPlanDifference {
  Interval approach_deg;
  Interval speaker_minus_decoy;
};
// Throws InputError when the turns differ.
PairedPlanDifference pairedPlanDifference(const std::vector<TurnHeadPlan>& a, const std::vector<TurnHeadPlan>& b,
                                          int resamples = 2000, std::uint64_t seed = 0);

}  // namespace diffusion_facilitator
