// A temporal low-pass of the chunk a closed loop executes. A sampled chunk is a track of offsets from the pose
// it was decided at, and the sampler leaves a little noise on every step: the generated wrist moves 0.5-1 px in
// a typical frame, where the clean human's rests (under 0.3 px) in 65-89% of the frames and gestures in between.
// A Gaussian along the steps takes out the frame-to-frame part of that noise and keeps gestures that span ten
// and more frames; slower wander stays, and fast gestures lose some amplitude. What it does for each style is
// in docs/experiment.md ("... and the wrist that never rests").
#pragma once

#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

// The chunk smoothed along its steps by a Gaussian of `sigma_steps` (0: returned unchanged), zero-lag. The
// track is extended at both ends by point reflection, about the decided pose (offset 0, the step before row 0)
// and about the last step, so a track moving at constant velocity comes back unchanged and the chunk still
// starts where the robot stands. Throws InputError for a negative or non-finite sigma.
PolicyPrediction smoothChunk(const PolicyPrediction& chunk, double sigma_steps);

}  // namespace diffusion_facilitator
