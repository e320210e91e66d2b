// Oversampling of the training rows whose action chunk moves far: the rare, fast strokes (an invitation's
// reach starts about once in 500 frames of the simulated teacher) would otherwise be a few percent of the
// batches, and a policy trained on the plain rows never starts one in closed loop (docs/experiment.md,
// "Why the policy never starts a reach"). It uses the stored track only, so a real recording without
// invitation labels is oversampled the same way.
#pragma once

#include <cstdint>
#include <vector>

namespace diffusion_facilitator {

struct DatasetFrames;

// How far the facilitator moves within the chunk of frame t: the largest displacement of any valid joint
// from its position at t over the chunk's steps, in pixels (0 for a chunk with no valid entry).
double chunkTravelPx(const DatasetFrames& frames, std::int64_t t, int horizon);

// The part of that travel the recent motion does not explain: the largest distance of any valid joint from
// where constant velocity (its mean velocity over the last 10 frames; none where t - 10 or t is invalid or
// in another session) puts it, over the chunk's steps. A stroke under way scores low, its onset or its
// stop high.
double chunkUnexplainedTravelPx(const DatasetFrames& frames, std::int64_t t, int horizon);

// The farthest any of the head's joints (body_parts.h) moves within the chunk, pixels: a turn toward a new
// speaker, which chunkTravelPx ranks below every gesture of an arm. `joints` are the track's BODY_25 indices
// in column order; 0 when none of them is the head's.
double chunkHeadTravelPx(const DatasetFrames& frames, std::int64_t t, int horizon, const std::vector<int>& joints);

enum class ChunkScore { kTravel, kUnexplainedTravel, kHeadTravel };

struct MotionOversampling {
  std::vector<std::int64_t> rows;  // the input rows, then the repeated ones (each repeat `repeats - 1` times)
  std::int64_t oversampled = 0;    // distinct rows repeated
  double threshold_px = 0.0;       // the smallest score among them
};

// The rows with the largest score (chunkTravelPx, chunkUnexplainedTravelPx or chunkHeadTravelPx, which needs
// the track's `joints`), `top_fraction` of them (rounded up; ties broken by row order), each listed `repeats`
// times in all. top_fraction 0 or repeats 1 returns the rows unchanged. The result depends on its arguments
// only, so a resumed training draws the same epochs. Throws ConfigError for a fraction outside [0, 1],
// repeats below 1, or kHeadTravel with joints that are not the track's or hold no head joint.
MotionOversampling oversampleMovingRows(const DatasetFrames& frames, const std::vector<std::int64_t>& rows, int horizon,
                                        double top_fraction, int repeats, ChunkScore score = ChunkScore::kTravel,
                                        const std::vector<int>& joints = {});

}  // namespace diffusion_facilitator
