// A deadband on the chunk a closed loop executes, so the generated facilitator rests between gestures. The
// clean human's wrist rests (moves under 0.3 px) in 61-89% of the frames and gestures in between; every
// sampled policy's wanders 0.5-1 px in a typical frame, because a diffusion sample is never exactly still. The
// deadband holds a body part still through the steps executed before the next decision when its planned
// motion over them stays small, and passes larger motion (a gesture, a head turn) unchanged. Why and what it
// does for each style: docs/experiment.md ("A deadband that lets the wrist rest").
#pragma once

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/pose/body_parts.h"

namespace diffusion_facilitator {

// A deadband holds a whole body part (body_parts.h), so a held head is not deformed by a nose that moves alone.

// How far a body part must be planned to move over the window for it to move: the head's, and the rest of the
// body's (trunk, arms, lower body), in the chunk's pixels. 0: never held. The head has its own because a head
// turn toward a new speaker is small in pixels and slow to start, where a gesture of the arm is large.
struct RestDeadbands {
  double head_px = 0.0;
  double body_px = 0.0;
  double of(BodyPart part) const { return part == BodyPart::kHead ? head_px : body_px; }
};

// `chunk` with every body part whose joints all stay within its deadband of where they stand over the first
// `window_steps` steps held there for those steps; its later steps keep their planned motion, from the held
// pose (so the track has no jump, and a late next decision still finds the plan). A part with any joint beyond
// its deadband is unchanged. Throws InputError for a negative or non-finite deadband or a window below 1.
PolicyPrediction holdSmallMotion(const PolicyPrediction& chunk, const RestDeadbands& deadbands, int window_steps);

}  // namespace diffusion_facilitator
