// Accuracy and diversity metrics of a predicted chunk of the facilitator's future joint positions.
//
// A policy predicts, for steps k = 1..H and joints j, the displacement (dx, dy) in pixels from the current
// pose to the pose k frames ahead: cumulative from the current pose, not per step, so row k-1 of a chunk
// is directly comparable with the truth k frames ahead and errors need no integration. The truth has the
// same shape plus a validity mask: a joint missing in a frame, or a frame the pose estimator failed on, is
// masked out and never counts as zero error; a mean over no valid entry is NaN, not 0, so that callers
// (and blockBootstrapMean, which skips non-finite values) drop such a row instead of rewarding it.
//
// All sums are taken in double. Shapes are checked: predicted, truth and mask must all be steps x joints
// (dx and dy alike) and a step count must lie in 1..rows, otherwise InputError. A valid truth entry must be
// finite (mask it out instead), otherwise InputError. A non-finite prediction is not an input error (a
// diverged policy is a result): it makes the metric non-finite.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace diffusion_facilitator {

// steps x joints; row k-1 = cumulative displacement (pixels) from the current pose to the pose k frames ahead.
struct Chunk {
  Eigen::MatrixXf dx, dy;
};

// steps x joints, 1 = valid (any non-zero value counts as valid), 0 = missing / not to be scored.
using ChunkMask = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>;

// ADE: mean over rows 0..steps-1 (steps 1..steps) and joints of the Euclidean error
// sqrt((dx_p - dx_t)^2 + (dy_p - dy_t)^2), valid entries only; NaN if none is valid.
double averageDisplacementError(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask, int steps);

// FDE: mean Euclidean error over the valid joints of row step-1 (the pose `step` frames ahead); NaN if none.
double finalDisplacementError(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask, int step);

// Next-frame error = finalDisplacementError at step 1 (the paper's next-frame MPJPE, in pixels).
double nextFrameError(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask);

// Best of K: the minimum ADE / FDE over the samples of a stochastic policy against the same truth, the
// usual multi-modal score (it rewards covering the true future with at least one sample). NaN if no entry
// is valid; non-finite if a sample's prediction is (a diverged sample is not silently skipped). Throws
// InputError for an empty sample set.
double bestOfKAde(const std::vector<Chunk>& samples, const Chunk& truth, const ChunkMask& mask, int steps);
double bestOfKFde(const std::vector<Chunk>& samples, const Chunk& truth, const ChunkMask& mask, int step);

// APD (diversity): mean over unordered sample pairs of the mean Euclidean distance between the two
// samples over rows 0..steps-1 and all joints. It uses every entry, with no mask: it compares predictions
// with each other, and the truth's validity says nothing about them. 0 for a single sample. Throws
// InputError for an empty set, samples of different shapes or steps outside 1..rows.
double averagePairwiseDistance(const std::vector<Chunk>& samples, int steps);

// Element-wise mean of the samples (a point prediction from a stochastic policy). Throws InputError for an
// empty set or samples of different shapes.
Chunk meanChunk(const std::vector<Chunk>& samples);

}  // namespace diffusion_facilitator
