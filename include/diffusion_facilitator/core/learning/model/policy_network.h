// The whole trainable model: image encoder + transformer backbone, as a diffusion policy (the backbone
// predicts noise) or as the MSE-regression baseline (the same backbone fed a zero action and t = 0,
// regressing the action itself). Actions here are normalised (see ActionNormalization).
#pragma once

#include <string>

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include "diffusion_facilitator/core/learning/diffusion/noise_schedule.h"
#include "diffusion_facilitator/core/learning/diffusion/sampler.h"
#include "diffusion_facilitator/core/learning/model/image_encoder.h"
#include "diffusion_facilitator/core/learning/model/transformer_denoiser.h"

namespace diffusion_facilitator {

class ConfigNode;

enum class PolicyKind { kDiffusion, kMse };
std::string policyKindName(PolicyKind kind);  // "diffusion", "mse"
PolicyKind parsePolicyKind(const std::string& name);

struct PolicyNetworkConfig {
  PolicyKind kind = PolicyKind::kDiffusion;
  int64_t action_dim = 24;
  ImageEncoderOptions encoder;
  int64_t embed_dim = 128, token_dim = 64, blocks = 4, heads = 16, attention_dim = 1024, feedforward_dim = 256;
  int diffusion_steps = 50;
  double beta_first = 1e-4, beta_last = 0.02;
  int extra_steps = 8;  // Diffusion-X M

  // Reads the `model:` section (sizes, kind, schedule); unknown keys are errors.
  static PolicyNetworkConfig fromConfig(const ConfigNode& model, int64_t action_dim);
  std::string toYaml() const;
};

class PolicyNetworkImpl : public torch::nn::Module {
 public:
  explicit PolicyNetworkImpl(const PolicyNetworkConfig& config);

  // uint8 [B, S, S, 3] BGR (as stored) -> float [B, 3, S, S] in [-1, 1].
  static torch::Tensor prepareImages(const torch::Tensor& images_uint8);
  torch::Tensor encode(const torch::Tensor& images_float);

  // Training loss on a batch: images float [B,3,S,S], actions [B, D] normalised, mask [B, D] (1 = valid).
  // Diffusion: masked MSE between drawn and predicted noise with t uniform in 1..T; MSE: masked MSE of the
  // action. Rows with no valid entry contribute nothing.
  torch::Tensor loss(const torch::Tensor& images, const torch::Tensor& actions, const torch::Tensor& mask);

  // Normalised actions [B, D]. Diffusion: Diffusion-X from `initial` noise [B, D] with `step_noise` (both
  // may come from a seeded generator); MSE: the regression output (noise unused).
  torch::Tensor predict(const torch::Tensor& images, const torch::Tensor& initial, const StepNoise& step_noise);

  const PolicyNetworkConfig& config() const { return config_; }
  const NoiseSchedule& schedule() const { return schedule_; }
  TransformerDenoiser denoiser() { return denoiser_; }
  ImageEncoder imageEncoder() { return encoder_; }

 private:
  PolicyNetworkConfig config_;
  NoiseSchedule schedule_;
  ImageEncoder encoder_{nullptr};
  TransformerDenoiser denoiser_{nullptr};
};
TORCH_MODULE(PolicyNetwork);

}  // namespace diffusion_facilitator
