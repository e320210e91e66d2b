// How a closed loop turns one decision's K sampled chunks into the one chunk the robot executes.
//   mean      their mean. Smooth, but distinct modes blend, and a gesture that only some of the samples make
//             shrinks: the executed motion is smaller than any one sample's (in the main job's rollouts the
//             generated wrist moved 22-40% of the human's mean, docs/experiment.md).
//   coherent  one of the samples, whole, so the robot moves with the amplitude the policy learned: the sample
//             nearest to the steps the previous chunk still planned (their overlap; the backward coherence of
//             bidirectional decoding, Liu et al. 2024), which keeps successive chunks from switching mode at
//             every decision. With no previous plan (the first decision) it is the sample nearest to the
//             samples' mean (their medoid), the one least likely to be an outlier.
#pragma once

#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

enum class ChunkCombination { kMean, kCoherent };

// Their names in configuration files: mean, coherent.
const EnumNames<ChunkCombination>& chunkCombinationNames();

// The chunk to execute. `previous_plan`, when not null, is what the previous chunk planned from the frame the
// samples were decided at (row 0: that frame's step, cumulative like a chunk); only the rows both have are
// compared. Throws InputError for no samples, samples whose joints or sizes differ, or a plan of other joints.
PolicyPrediction combineChunks(const std::vector<PolicyPrediction>& samples, ChunkCombination combination,
                               const PolicyPrediction* previous_plan);

// The sum of squared differences of two chunks' dx and dy over their first `rows` rows.
double chunkDistance(const PolicyPrediction& a, const PolicyPrediction& b, Eigen::Index rows);

}  // namespace diffusion_facilitator
