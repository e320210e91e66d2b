#include "diffusion_facilitator/learning/model/transformer_denoiser.h"

#include <torch/torch.h>

namespace diffusion_facilitator {
namespace {
// Residual connections are scaled as in the reference so that the sum keeps unit variance.
constexpr double kResidualScale = 1.414;
}  // namespace

SineEmbeddingImpl::SineEmbeddingImpl(int64_t in_dim, int64_t out_dim) {
  lin1_ = register_module("lin1", torch::nn::Linear(torch::nn::LinearOptions(in_dim, out_dim).bias(false)));
  lin2_ = register_module("lin2", torch::nn::Linear(out_dim, out_dim));
}

torch::Tensor SineEmbeddingImpl::forward(const torch::Tensor& x) { return lin2_(torch::sin(lin1_(x))); }

TransformerBlockImpl::TransformerBlockImpl(const TransformerBlockOptions& o) : options_(o) {
  TORCH_CHECK(o.attention_dim() % o.heads() == 0, "attention width ", o.attention_dim(),
              " is not divisible by the number of heads ", o.heads());
  to_qkv_ = register_module("to_qkv", torch::nn::Linear(o.token_dim(), 3 * o.attention_dim()));
  attention_ = register_module(
      "attention", torch::nn::MultiheadAttention(torch::nn::MultiheadAttentionOptions(o.attention_dim(), o.heads())));
  attention_out_ = register_module("attention_out", torch::nn::Linear(o.attention_dim(), o.token_dim()));
  norm1_ = register_module("norm1", torch::nn::BatchNorm1d(o.token_dim()));
  feedforward_ = register_module(
      "feedforward", torch::nn::Sequential(torch::nn::Linear(o.token_dim(), o.feedforward_dim()), torch::nn::GELU(),
                                           torch::nn::Linear(o.feedforward_dim(), o.token_dim())));
  norm2_ = register_module("norm2", torch::nn::BatchNorm1d(o.token_dim()));
}

torch::Tensor TransformerBlockImpl::batchNorm(torch::nn::BatchNorm1d& norm, const torch::Tensor& x) {
  // [tokens, batch, C] -> [batch, C, tokens]: statistics over the batch and the tokens, per channel.
  return norm(x.permute({1, 2, 0})).permute({2, 0, 1});
}

torch::Tensor TransformerBlockImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 3 && x.size(2) == options_.token_dim(), "transformer block expects [tokens, batch, ",
              options_.token_dim(), "], got ", x.sizes());
  auto qkv = to_qkv_(x).chunk(3, -1);
  torch::Tensor attended =
      std::get<0>(attention_->forward(qkv[0], qkv[1], qkv[2], torch::Tensor(), /*need_weights=*/false));
  torch::Tensor h = batchNorm(norm1_, (x + attention_out_(attended)) / kResidualScale);
  return batchNorm(norm2_, (h + feedforward_->forward(h)) / kResidualScale);
}

TransformerDenoiserImpl::TransformerDenoiserImpl(const TransformerDenoiserOptions& o) : options_(o) {
  TORCH_CHECK(o.action_dim() > 0 && o.observation_dim() > 0, "action and observation sizes must be positive");
  TORCH_CHECK(o.action_tokens() >= 1 && o.action_dim() % o.action_tokens() == 0, "action size ", o.action_dim(),
              " is not a multiple of the ", o.action_tokens(), " action tokens");
  const int64_t e = o.embed_dim();
  const int64_t step_dim = o.action_dim() / o.action_tokens();
  observation_embed_ =
      register_module("observation_embed", torch::nn::Sequential(torch::nn::Linear(o.observation_dim(), e),
                                                                 torch::nn::LeakyReLU(), torch::nn::Linear(e, e)));
  action_embed_ = register_module(
      "action_embed",
      torch::nn::Sequential(torch::nn::Linear(step_dim, e), torch::nn::LeakyReLU(), torch::nn::Linear(e, e)));
  time_embed_ = register_module("time_embed", SineEmbedding(1, e));
  time_to_token_ = register_module("time_to_token", torch::nn::Linear(e, o.token_dim()));
  action_to_token_ = register_module("action_to_token", torch::nn::Linear(e, o.token_dim()));
  observation_to_token_ = register_module("observation_to_token", torch::nn::Linear(e, o.token_dim()));
  position_embed_ = register_module("position_embed", SineEmbedding(1, o.token_dim()));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < o.blocks(); ++i)
    blocks_->push_back(TransformerBlock(TransformerBlockOptions()
                                            .token_dim(o.token_dim())
                                            .attention_dim(o.attention_dim())
                                            .heads(o.heads())
                                            .feedforward_dim(o.feedforward_dim())));
  readout_ = register_module("readout", torch::nn::Linear(3 * o.token_dim(), step_dim));
}

torch::Tensor TransformerDenoiserImpl::embedObservation(const torch::Tensor& features) {
  TORCH_CHECK(features.dim() == 2 && features.size(1) == options_.observation_dim(),
              "observation features must be [batch, ", options_.observation_dim(), "], got ", features.sizes());
  torch::Tensor position = torch::full({1, 1}, static_cast<double>(options_.action_tokens() + 2), features.options());
  return observation_to_token_(observation_embed_->forward(features)) + position_embed_(position);
}

torch::Tensor TransformerDenoiserImpl::forwardEmbedded(const torch::Tensor& noisy_action,
                                                       const torch::Tensor& t_normalized,
                                                       const torch::Tensor& observation_token,
                                                       const torch::Tensor& decision_token) {
  const int64_t batch = noisy_action.size(0);
  TORCH_CHECK(noisy_action.dim() == 2 && noisy_action.size(1) == options_.action_dim(), "noisy action must be [batch, ",
              options_.action_dim(), "], got ", noisy_action.sizes());
  TORCH_CHECK(observation_token.dim() == 2 && observation_token.size(0) == batch &&
                  observation_token.size(1) == options_.token_dim(),
              "observation token must be [", batch, ", ", options_.token_dim(), "], got ", observation_token.sizes());
  torch::Tensor t = t_normalized.reshape({-1, 1}).to(noisy_action.dtype());
  TORCH_CHECK(t.size(0) == batch || t.size(0) == 1, "timestep must have 1 or ", batch, " entries, got ", t.size(0));
  if (t.size(0) != batch) t = t.expand({batch, 1});
  const int64_t H = options_.action_tokens();
  const int64_t step_dim = options_.action_dim() / H;
  // Positions 1 (timestep) and 2 .. H + 1 (action steps); the observation token has H + 2.
  torch::Tensor positions = torch::arange(1, H + 2, noisy_action.options()).reshape({H + 1, 1});
  torch::Tensor position_tokens = position_embed_(positions);                   // [H + 1, token_dim]
  torch::Tensor t_token = time_to_token_(time_embed_(t)) + position_tokens[0];  // [B, C]
  torch::Tensor steps = noisy_action.reshape({batch, H, step_dim});
  torch::Tensor a_tokens =
      action_to_token_(action_embed_->forward(steps)) + position_tokens.slice(0, 1).unsqueeze(0);  // [B, H, C]
  torch::Tensor x = torch::cat({t_token.unsqueeze(0), a_tokens.permute({1, 0, 2}), observation_token.unsqueeze(0)}, 0);
  if (decision_token.defined()) {
    TORCH_CHECK(decision_token.sizes() == observation_token.sizes(), "decision token must be [", batch, ", ",
                options_.token_dim(), "], got ", decision_token.sizes());
    x = torch::cat({x, decision_token.unsqueeze(0)}, 0);
  }
  for (const auto& block : *blocks_) x = block->as<TransformerBlock>()->forward(x);  // [H + 2, B, C]
  // Step k reads [timestep, a_k, observation]: for H = 1, Pearce's flattened read-off of the three tokens.
  torch::Tensor a_out = x.slice(0, 1, H + 1);  // [H, B, C]
  torch::Tensor context_t = x[0].unsqueeze(0).expand({H, batch, options_.token_dim()});
  torch::Tensor context_o = x[H + 1].unsqueeze(0).expand({H, batch, options_.token_dim()});
  torch::Tensor read = torch::cat({context_t, a_out, context_o}, 2).permute({1, 0, 2});  // [B, H, 3C]
  return readout_(read).reshape({batch, options_.action_dim()});
}

torch::Tensor TransformerDenoiserImpl::forward(const torch::Tensor& noisy_action, const torch::Tensor& t_normalized,
                                               const torch::Tensor& observation_features) {
  return forwardEmbedded(noisy_action, t_normalized, embedObservation(observation_features));
}

}  // namespace diffusion_facilitator
