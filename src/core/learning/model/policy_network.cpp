#include "diffusion_facilitator/core/learning/model/policy_network.h"

#include <sstream>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

std::string policyKindName(PolicyKind kind) { return kind == PolicyKind::kDiffusion ? "diffusion" : "mse"; }

PolicyKind parsePolicyKind(const std::string& name) {
  if (name == "diffusion") return PolicyKind::kDiffusion;
  if (name == "mse") return PolicyKind::kMse;
  throw ConfigError("unknown policy kind '" + name + "': allowed values are diffusion, mse");
}

PolicyNetworkConfig PolicyNetworkConfig::fromConfig(const ConfigNode& m, int64_t action_dim) {
  m.rejectUnknownKeys({"kind", "image_size", "encoder_stem_channels", "encoder_channels", "embed_dim", "token_dim",
                       "blocks", "heads", "attention_dim", "feedforward_dim", "diffusion_steps", "beta_first",
                       "beta_last", "extra_steps"});
  PolicyNetworkConfig c;
  c.kind = parsePolicyKind(m.getChoice("kind", {"diffusion", "mse"}, "diffusion"));
  c.action_dim = action_dim;
  c.encoder.image_size(m.getInt("image_size", 128, 16, 1024));
  c.encoder.stem_channels(m.getInt("encoder_stem_channels", 16, 1, 1024));
  std::vector<int64_t> channels;
  for (double v : m.getDoubleList("encoder_channels", {32, 64, 128})) {
    if (v < 1 || v > 4096 || v != static_cast<double>(static_cast<int64_t>(v)))
      throw ConfigError(m.path() + ".encoder_channels: each entry must be an integer in 1..4096");
    channels.push_back(static_cast<int64_t>(v));
  }
  if (channels.empty()) throw ConfigError(m.path() + ".encoder_channels: needs at least one entry");
  c.encoder.channels(channels);
  c.embed_dim = m.getInt("embed_dim", 128, 1, 65536);
  c.token_dim = m.getInt("token_dim", 64, 1, 65536);
  c.blocks = m.getInt("blocks", 4, 0, 64);
  c.heads = m.getInt("heads", 16, 1, 1024);
  c.attention_dim = m.getInt("attention_dim", 1024, 1, 65536);
  if (c.attention_dim % c.heads != 0)
    throw ConfigError(m.path() + ".attention_dim (" + std::to_string(c.attention_dim) +
                      ") must be divisible by heads (" + std::to_string(c.heads) + ")");
  c.feedforward_dim = m.getInt("feedforward_dim", 256, 1, 65536);
  c.diffusion_steps = static_cast<int>(m.getInt("diffusion_steps", 50, 1, 10000));
  c.beta_first = m.getDouble("beta_first", 1e-4, 1e-8, 0.5);
  c.beta_last = m.getDouble("beta_last", 0.02, 1e-8, 0.999);
  c.extra_steps = static_cast<int>(m.getInt("extra_steps", 8, 0, 1000));
  NoiseSchedule::linear(c.diffusion_steps, c.beta_first, c.beta_last);  // validates the schedule
  return c;
}

std::string PolicyNetworkConfig::toYaml() const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << policyKindName(kind);
  out << YAML::Key << "image_size" << YAML::Value << encoder.image_size();
  out << YAML::Key << "encoder_stem_channels" << YAML::Value << encoder.stem_channels();
  out << YAML::Key << "encoder_channels" << YAML::Value << YAML::Flow << encoder.channels();
  out << YAML::Key << "embed_dim" << YAML::Value << embed_dim;
  out << YAML::Key << "token_dim" << YAML::Value << token_dim;
  out << YAML::Key << "blocks" << YAML::Value << blocks;
  out << YAML::Key << "heads" << YAML::Value << heads;
  out << YAML::Key << "attention_dim" << YAML::Value << attention_dim;
  out << YAML::Key << "feedforward_dim" << YAML::Value << feedforward_dim;
  out << YAML::Key << "diffusion_steps" << YAML::Value << diffusion_steps;
  out << YAML::Key << "beta_first" << YAML::Value << beta_first;
  out << YAML::Key << "beta_last" << YAML::Value << beta_last;
  out << YAML::Key << "extra_steps" << YAML::Value << extra_steps;
  out << YAML::EndMap;
  return out.c_str();
}

PolicyNetworkImpl::PolicyNetworkImpl(const PolicyNetworkConfig& config)
    : config_(config), schedule_(NoiseSchedule::linear(config.diffusion_steps, config.beta_first, config.beta_last)) {
  encoder_ = register_module("encoder", ImageEncoder(config.encoder));
  denoiser_ = register_module(
      "denoiser", TransformerDenoiser(TransformerDenoiserOptions(config.action_dim, encoder_->featureDim())
                                          .embed_dim(config.embed_dim)
                                          .token_dim(config.token_dim)
                                          .blocks(config.blocks)
                                          .heads(config.heads)
                                          .attention_dim(config.attention_dim)
                                          .feedforward_dim(config.feedforward_dim)));
}

torch::Tensor PolicyNetworkImpl::prepareImages(const torch::Tensor& images_uint8) {
  TORCH_CHECK(images_uint8.dim() == 4 && images_uint8.size(3) == 3 && images_uint8.scalar_type() == torch::kUInt8,
              "images must be uint8 [batch, H, W, 3], got ", images_uint8.sizes(), " of ", images_uint8.scalar_type());
  return images_uint8.permute({0, 3, 1, 2}).to(torch::kFloat32).div(127.5).sub(1.0).contiguous();
}

torch::Tensor PolicyNetworkImpl::encode(const torch::Tensor& images) { return encoder_->forward(images); }

namespace {
torch::Tensor maskedMse(const torch::Tensor& prediction, const torch::Tensor& target, const torch::Tensor& mask) {
  return ((prediction - target).pow(2) * mask).sum() / mask.sum().clamp_min(1.0);
}
}  // namespace

torch::Tensor PolicyNetworkImpl::loss(const torch::Tensor& images, const torch::Tensor& actions, const torch::Tensor& mask) {
  TORCH_CHECK(actions.dim() == 2 && actions.size(1) == config_.action_dim && mask.sizes() == actions.sizes(),
              "actions and mask must be [batch, ", config_.action_dim, "], got ", actions.sizes(), " and ", mask.sizes());
  torch::Tensor token = denoiser_->embedObservation(encode(images));
  const int64_t batch = actions.size(0);
  if (config_.kind == PolicyKind::kMse) {
    torch::Tensor zeros = torch::zeros_like(actions);
    torch::Tensor prediction = denoiser_->forwardEmbedded(zeros, torch::zeros({batch}, actions.options()), token);
    return maskedMse(prediction, actions, mask);
  }
  const int T = schedule_.steps();
  torch::Tensor t = torch::randint(1, T + 1, {batch}, actions.options().dtype(torch::kLong));
  torch::Tensor eps = torch::randn_like(actions);
  // Missing entries are set to 0 (the mean) and left out of the loss.
  torch::Tensor noisy = addNoise(schedule_, actions * mask, eps, t);
  torch::Tensor prediction = denoiser_->forwardEmbedded(noisy, t.to(actions.dtype()) / T, token);
  return maskedMse(prediction, eps, mask);
}

torch::Tensor PolicyNetworkImpl::predict(const torch::Tensor& images, const torch::Tensor& initial,
                                         const StepNoise& step_noise) {
  torch::Tensor token = denoiser_->embedObservation(encode(images));
  const int64_t batch = images.size(0);
  auto opts = token.options();
  if (config_.kind == PolicyKind::kMse)
    return denoiser_->forwardEmbedded(torch::zeros({batch, config_.action_dim}, opts), torch::zeros({batch}, opts), token);
  TORCH_CHECK(initial.dim() == 2 && initial.size(0) == batch && initial.size(1) == config_.action_dim,
              "initial noise must be [", batch, ", ", config_.action_dim, "], got ", initial.sizes());
  const double T = schedule_.steps();
  Denoiser denoiser = [&](const at::Tensor& a, int t) {
    return denoiser_->forwardEmbedded(a, torch::full({1}, t / T, opts), token);
  };
  DiffusionXOptions dx;
  dx.extra_steps = config_.extra_steps;
  return sampleDiffusionX(schedule_, denoiser, initial, step_noise, dx);
}

}  // namespace diffusion_facilitator
