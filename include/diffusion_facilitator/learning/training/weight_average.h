// An exponential moving average of a network's weights during training (Polyak averaging), the weights a
// diffusion policy is sampled with in Ho et al.'s DDPM and Chi et al.'s Diffusion Policy: the noise the last
// optimiser steps leave in the weights is averaged out. The trainer keeps it when training.ema_decay > 0 and
// saves it as the checkpoint's weights (docs/learning.md, section 3).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "diffusion_facilitator/learning/model/policy_network.h"

namespace diffusion_facilitator {

// The decay of the update after `steps_done` optimiser steps: 1 - (1 + steps_done)^-0.75, at most
// `max_decay`. It warms up (0 at the first step: the average starts as the network), so an average over a
// short run is not held near the random initialisation.
double averageDecay(std::int64_t steps_done, double max_decay);

// average <- decay * average + (1 - decay) * network, for every parameter. Buffers are copied: BatchNorm's
// running statistics are averages already, and the keypoint input statistics are constants.
void updateAverage(PolicyNetwork& average, const PolicyNetwork& network, double decay);

// Every parameter and buffer of `from` copied into `to` (networks of the same settings).
void copyWeights(PolicyNetwork& to, const PolicyNetwork& from);
// The parameters and buffers of `from` whose names (as named_parameters gives them, e.g. "mean_head.0.weight")
// `take` accepts, copied into `to`; the rest of `to` is left as it was.
void copyWeightsWhere(PolicyNetwork& to, const PolicyNetwork& from,
                      const std::function<bool(const std::string&)>& take);

}  // namespace diffusion_facilitator
