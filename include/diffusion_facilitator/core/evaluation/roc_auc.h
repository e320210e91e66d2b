// The area under the ROC curve of a score for a binary label (the probability that a random positive row
// scores above a random negative one, ties counting half), with a block-bootstrap interval: rows are frames,
// resampled in whole time blocks as block_bootstrap.h explains. For telling how well a learned score (the
// auxiliary head's, docs/learning.md) separates a label on held-out frames; 0.5 is chance.
#pragma once

#include <cstdint>
#include <vector>

#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"

namespace diffusion_facilitator {

// mean: the AUC over all rows with a finite score; count: those rows. NaN (count as used) when no positive
// or no negative row has a finite score. A resample without a positive or a negative is drawn again (at most
// 100 times each, then the interval is NaN). Throws InputError if the three differ in length, ConfigError as
// blockBootstrapMean does.
Interval blockBootstrapAuc(const std::vector<double>& scores, const std::vector<bool>& labels,
                           const std::vector<std::int64_t>& blocks, int resamples = 2000, std::uint64_t seed = 0,
                           double level = 0.95);

}  // namespace diffusion_facilitator
