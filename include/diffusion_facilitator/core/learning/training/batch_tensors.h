// Turning dataset rows into the tensors the network trains on, and choosing the device.
#pragma once

#include <string>

#include <torch/types.h>

#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"

namespace diffusion_facilitator {

struct BatchTensors {
  torch::Tensor images;   // float [B, 3, S, S] in [-1, 1]
  torch::Tensor actions;  // float [B, 2J] normalised; 0 where invalid
  torch::Tensor mask;     // float [B, 2J], 1 = valid
};

class BatchNormalizer {
 public:
  BatchNormalizer(const ActionNormalization& normalization, std::size_t joints);
  BatchTensors toTensors(const DatasetBatch& batch, int observation_size, const torch::Device& device) const;
  // Normalised [B, 2J] -> pixels.
  torch::Tensor denormalize(const torch::Tensor& normalized) const;

 private:
  std::size_t joints_;
  torch::Tensor mean_, std_;
};

// "cpu", "cuda", "cuda:N". Throws ConfigError for CUDA when this libtorch has none or no GPU is visible.
torch::Device resolveDevice(const std::string& name);

}  // namespace diffusion_facilitator
