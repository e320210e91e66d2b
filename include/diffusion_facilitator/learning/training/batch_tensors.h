// Turning dataset samples (and live observations) into the tensors the network takes, and choosing the device.
#pragma once

#include <string>

#include <torch/types.h>

#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/learning/model/action_transform.h"

namespace diffusion_facilitator {

struct BatchTensors {
  torch::Tensor observation;  // float [B, 3 * history, S, S] in [-1, 1], or keypoint features [B, F]
  torch::Tensor actions;      // float [B, D] normalised (and transformed); 0 where invalid
  torch::Tensor mask;         // float [B, D], 1 = valid
};

class BatchNormalizer {
 public:
  // Throws InputError if the statistics do not have spec.actionDim() entries.
  BatchNormalizer(const ActionNormalization& normalization, const ObservationSpec& spec,
                  ActionTransform transform = ActionTransform::kNone);
  BatchTensors toTensors(const DatasetBatch& batch, const torch::Device& device) const;
  // The network input for B observations given as stored: images B x history x S x S x 3 uint8 or
  // features B x F float (whichever the conditioning uses).
  torch::Tensor observationTensor(const std::vector<std::uint8_t>& images, const std::vector<float>& features,
                                  int64_t batch, const torch::Device& device) const;
  // Normalised (and transformed) [B, D] -> pixels (on the CPU).
  torch::Tensor denormalize(const torch::Tensor& normalized) const;

 private:
  ObservationSpec spec_;
  torch::Tensor mean_, std_;
  bool asinh_ = false;
};

// "cpu", "cuda", "cuda:N". Throws ConfigError for CUDA when this libtorch has none or no GPU is visible.
torch::Device resolveDevice(const std::string& name);

}  // namespace diffusion_facilitator
