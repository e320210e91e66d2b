// Train/eval split by contiguous time blocks: adjacent frames are near-copies, so a random frame split
// would put near-duplicates of the evaluation frames into training.
#pragma once

#include <cstdint>
#include <vector>

namespace diffusion_facilitator {

struct TimeBlockSplitOptions {
  std::int64_t block_frames = 300;  // 10 s at 29.97 fps
  double eval_fraction = 0.2;
  std::uint64_t seed = 0;
};

// One entry per item: 1 = evaluation, 0 = training. Item i lies in block i / block_frames; round(blocks *
// eval_fraction) blocks (at least one when there are two or more blocks and the fraction is positive, and
// never all of them) are chosen for evaluation by a seeded shuffle that is the same on every platform.
// Throws ConfigError for block_frames < 1 or a fraction outside [0, 1).
std::vector<std::uint8_t> timeBlockSplit(std::int64_t count, const TimeBlockSplitOptions& options);

}  // namespace diffusion_facilitator
