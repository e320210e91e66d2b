// A training augmentation for the keypoints conditioning: some rows are shown with the facilitator still.
// The human facilitator of the training data turns toward a new speaker within 0.3 s of the onset, so from
// then on its own head motion in the history tells where the chunk goes, and a network can learn to carry
// that turn on instead of reading the participants (measured: held at the onset, the plans of every
// regressed head stopped following the speaker; docs/experiment.md). The robot must start the turn itself.
// With its own motion hidden in a share of the rows, those rows can be predicted only from the
// participants (and the current pose).
#pragma once

#include <torch/types.h>

namespace diffusion_facilitator {

// For each row of `observation` (keypoint features [B, history * frame_dim], newest frame first, each frame's
// facilitator slot first: keypoint_features.h) with probability `share` (drawn from torch's generator), the
// facilitator's slot of every older frame is replaced by the newest frame's, so its motion is zero; the
// participants' slots are unchanged. share 0 or history 1 returns the input. Throws InputError for a shape
// that is not whole frames of whole person slots, or a share outside 0..1.
torch::Tensor dropOwnMotion(const torch::Tensor& observation, int64_t history, double share);

}  // namespace diffusion_facilitator
