// A temporal low-pass of the chunk a closed loop executes. A sampled chunk is a track of offsets from the pose
// it was decided at, and the sampler leaves a little noise on every step: the generated wrist then moves about
// 0.5 px in every frame, where the clean human's rests (under 0.3 px) in 65-89% of the frames and gestures in
// between (docs/experiment.md, "The wrist that never rests"). A Gaussian along the steps removes that
// frame-to-frame noise and keeps the gestures, which span ten and more frames.
#pragma once

#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

// The chunk smoothed along its steps by a Gaussian of `sigma_steps` (0: returned unchanged), zero-lag. The
// track is extended at both ends by point reflection, about the decided pose (offset 0, the step before row 0)
// and about the last step, so a track moving at constant velocity comes back unchanged and the chunk still
// starts where the robot stands. Throws InputError for a negative or non-finite sigma.
PolicyPrediction smoothChunk(const PolicyPrediction& chunk, double sigma_steps);

}  // namespace diffusion_facilitator
