#include "diffusion_facilitator/core/learning/training/batch_tensors.h"

#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/learning/model/policy_network.h"

namespace diffusion_facilitator {

BatchNormalizer::BatchNormalizer(const ActionNormalization& n, std::size_t joints) : joints_(joints) {
  if (n.dims() != 2 * joints) throw InputError("normalisation statistics do not match the joint count");
  mean_ = torch::tensor(n.mean).reshape({1, -1});
  std_ = torch::tensor(n.std).reshape({1, -1});
}

BatchTensors BatchNormalizer::toTensors(const DatasetBatch& b, int s, const torch::Device& device) const {
  const int64_t batch = static_cast<int64_t>(b.rows.size());
  const int64_t d = 2 * static_cast<int64_t>(joints_);
  BatchTensors t;
  torch::Tensor raw = torch::from_blob(const_cast<std::uint8_t*>(b.observations.data()), {batch, s, s, 3}, torch::kUInt8);
  t.images = PolicyNetworkImpl::prepareImages(raw.to(device));
  torch::Tensor actions = torch::from_blob(const_cast<float*>(b.actions.data()), {batch, d}, torch::kFloat32).clone();
  torch::Tensor valid = torch::from_blob(const_cast<std::uint8_t*>(b.action_valid.data()),
                                         {batch, static_cast<int64_t>(joints_), 1}, torch::kUInt8)
                            .expand({batch, static_cast<int64_t>(joints_), 2})
                            .reshape({batch, d})
                            .to(torch::kFloat32);
  t.actions = (((actions - mean_) / std_) * valid).to(device);
  t.mask = valid.to(device);
  return t;
}

torch::Tensor BatchNormalizer::denormalize(const torch::Tensor& normalized) const {
  return normalized.to(torch::kCPU) * std_ + mean_;
}

torch::Device resolveDevice(const std::string& name) {
  if (name == "cpu") return torch::Device(torch::kCPU);
  if (name.rfind("cuda", 0) == 0) {
    if (!torch::cuda::is_available())
      throw ConfigError("device '" + name + "': this libtorch has no CUDA support or no GPU is visible "
                        "(build against a CUDA-enabled libtorch, or use --device cpu)");
    try {
      return torch::Device(name);
    } catch (const c10::Error&) {
      throw ConfigError("device '" + name + "' is not a valid device name (cpu, cuda, cuda:N)");
    }
  }
  throw ConfigError("device '" + name + "': allowed values are cpu, cuda, cuda:N");
}

}  // namespace diffusion_facilitator
