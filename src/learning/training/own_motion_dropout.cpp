#include "diffusion_facilitator/learning/training/own_motion_dropout.h"

#include <string>

#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"

namespace diffusion_facilitator {

torch::Tensor dropOwnMotion(const torch::Tensor& observation, int64_t history, double share) {
  if (!(share >= 0.0 && share <= 1.0))
    throw InputError("the own-motion dropout share must lie in 0..1, got " + std::to_string(share));
  if (observation.dim() != 2 || history < 1 || observation.size(1) % history != 0 ||
      (observation.size(1) / history) % kKeypointFeaturesPerPerson != 0)
    throw InputError("own-motion dropout needs keypoint features [batch, history * person slots * " +
                     std::to_string(kKeypointFeaturesPerPerson) + "], got " + std::to_string(observation.dim()) +
                     " dimensions of " + std::to_string(observation.size(-1)) + " for a history of " +
                     std::to_string(history));
  if (share == 0.0 || history == 1) return observation;
  const int64_t batch = observation.size(0);
  torch::Tensor frames = observation.reshape({batch, history, -1}).clone();
  const torch::Tensor hold = (torch::rand({batch, 1, 1}, observation.options()) < share).to(observation.dtype());
  using torch::indexing::Slice;
  const torch::Tensor newest = frames.index({Slice(), Slice(0, 1), Slice(0, kKeypointFeaturesPerPerson)});
  torch::Tensor older = frames.index({Slice(), Slice(1, torch::indexing::None), Slice(0, kKeypointFeaturesPerPerson)});
  frames.index_put_({Slice(), Slice(1, torch::indexing::None), Slice(0, kKeypointFeaturesPerPerson)},
                    hold * newest + (1.0 - hold) * older);
  return frames.reshape({batch, -1});
}

}  // namespace diffusion_facilitator
