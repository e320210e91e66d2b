#include "diffusion_facilitator/learning/training/batch_tensors.h"

#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/learning/model/policy_network.h"

namespace diffusion_facilitator {

BatchNormalizer::BatchNormalizer(const ActionNormalization& n, const ObservationSpec& spec,
                                 ActionTransform transform)
    : spec_(spec), asinh_(transform == ActionTransform::kAsinh) {
  if (n.dims() != static_cast<std::size_t>(spec.actionDim()))
    throw InputError("normalisation statistics have " + std::to_string(n.dims()) + " dimensions, the action chunk " +
                     std::to_string(spec.actionDim()));
  mean_ = torch::tensor(n.mean).reshape({1, -1});
  std_ = torch::tensor(n.std).reshape({1, -1});
}

torch::Tensor BatchNormalizer::observationTensor(const std::vector<std::uint8_t>& images,
                                                 const std::vector<float>& features, int64_t batch,
                                                 const torch::Device& device) const {
  if (isImageConditioning(spec_.conditioning)) {
    const int64_t s = spec_.image_size;
    const std::size_t expected = static_cast<std::size_t>(batch * spec_.history * s * s * 3);
    if (images.size() != expected)
      throw InputError("observation images: " + std::to_string(images.size()) + " bytes, expected " +
                       std::to_string(expected));
    torch::Tensor raw =
        torch::from_blob(const_cast<std::uint8_t*>(images.data()), {batch, spec_.history, s, s, 3}, torch::kUInt8);
    return PolicyNetworkImpl::prepareImages(raw.to(device));
  }
  const int64_t f = observationFeatureDim(spec_);
  if (features.size() != static_cast<std::size_t>(batch * f))
    throw InputError("keypoint features: " + std::to_string(features.size()) + " values, expected " +
                     std::to_string(batch * f));
  return torch::from_blob(const_cast<float*>(features.data()), {batch, f}, torch::kFloat32).clone().to(device);
}

BatchTensors BatchNormalizer::toTensors(const DatasetBatch& b, const torch::Device& device) const {
  const int64_t batch = static_cast<int64_t>(b.samples.size());
  const int64_t d = spec_.actionDim();
  BatchTensors t;
  t.observation = observationTensor(b.images, b.features, batch, device);
  torch::Tensor actions = torch::from_blob(const_cast<float*>(b.actions.data()), {batch, d}, torch::kFloat32).clone();
  torch::Tensor valid =
      torch::from_blob(const_cast<std::uint8_t*>(b.action_valid.data()), {batch, d / 2, 1}, torch::kUInt8)
          .expand({batch, d / 2, 2})
          .reshape({batch, d})
          .to(torch::kFloat32);
  torch::Tensor z = (actions - mean_) / std_;
  if (asinh_) z = torch::asinh(z);
  t.actions = (z * valid).to(device);
  t.mask = valid.to(device);
  return t;
}

torch::Tensor BatchNormalizer::denormalize(const torch::Tensor& normalized) const {
  torch::Tensor z = normalized.to(torch::kCPU);
  if (asinh_) z = torch::sinh(z);
  return z * std_ + mean_;
}

torch::Device resolveDevice(const std::string& name) {
  if (name == "cpu") return torch::Device(torch::kCPU);
  if (name.rfind("cuda", 0) == 0) {
    if (!torch::cuda::is_available())
      throw ConfigError("device '" + name +
                        "': this libtorch has no CUDA support or no GPU is visible "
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
