// How far apart two distributions of a scalar are: the Wasserstein-1 (earth mover's) distance between the
// empirical distributions of two samples, with a block-bootstrap interval. Used for the closed loop's
// motion against a human facilitator's (Table II's per-frame displacement of a joint): a policy that moves
// too little, too much, or in the wrong mix of still and fast frames is far from the human, whatever its
// mean.
#pragma once

#include <cstdint>
#include <vector>

#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"

namespace diffusion_facilitator {

// W1 between the empirical distributions of a and b (any sizes): the area between their CDFs, in the
// values' unit. Non-finite values are skipped. Throws InputError if either has no finite value.
double wasserstein1(const std::vector<double>& a, const std::vector<double>& b);

// W1(a, b) with a `level` percentile interval: each resample redraws a's blocks and b's blocks, with
// replacement, independently (two recordings, not paired rows). blocks_a[i] is the time block of a[i].
// Throws InputError for lengths that differ from their blocks' or a sample with no finite value,
// ConfigError for resamples < 1 or a level outside (0, 1).
Interval wasserstein1Interval(const std::vector<double>& a, const std::vector<std::int64_t>& blocks_a,
                              const std::vector<double>& b, const std::vector<std::int64_t>& blocks_b,
                              int resamples = 1000, std::uint64_t seed = 0, double level = 0.95);

}  // namespace diffusion_facilitator
