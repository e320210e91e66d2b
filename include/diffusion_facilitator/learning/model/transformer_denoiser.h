// The transformer denoiser of Pearce et al. (REFERENCE.md section 2): 64-d tokens [timestep, noisy action,
// observation], 4 post-norm encoder blocks (BatchNorm, residuals scaled by 1/1.414, 16-head attention of width
// 1024), and a linear read-off of the flattened tokens. The sizes are options so a compact variant can run in
// real time on a CPU.
//
// Action chunks: a chunk of H steps is H action tokens, one per step (as in Diffusion Policy's transformer),
// not one token. Squeezing a whole chunk (12 joints x 30 steps x 2 = 720 numbers) through one 64-d token
// cannot carry the noise of every entry, so the noise-prediction loss stays near 1 (measured: 0.99 after
// 660 steps, against 0.87 for the MSE model on the same data, and samples far worse than no motion). Tokens
// are [timestep, a_1 .. a_H, observation] with sine position embeddings of 1 .. H + 2, and step k is read off
// from the concatenation of the timestep, a_k and observation tokens. With H = 1 this is exactly Pearce's
// three tokens and flattened read-off.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

namespace diffusion_facilitator {

// Linear(in -> out, no bias), sin, Linear(out -> out): the learned sine embedding of a scalar.
class SineEmbeddingImpl : public torch::nn::Module {
 public:
  SineEmbeddingImpl(int64_t in_dim, int64_t out_dim);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Linear lin1_{nullptr};
  torch::nn::Linear lin2_{nullptr};
};
TORCH_MODULE(SineEmbedding);

struct TransformerBlockOptions {
  TORCH_ARG(int64_t, token_dim) = 64;
  TORCH_ARG(int64_t, attention_dim) = 1024;
  TORCH_ARG(int64_t, heads) = 16;
  TORCH_ARG(int64_t, feedforward_dim) = 256;
};

// Input and output [tokens, batch, token_dim].
class TransformerBlockImpl : public torch::nn::Module {
 public:
  explicit TransformerBlockImpl(const TransformerBlockOptions& options);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::Tensor batchNorm(torch::nn::BatchNorm1d& norm, const torch::Tensor& x);
  TransformerBlockOptions options_;
  torch::nn::Linear to_qkv_{nullptr};
  torch::nn::MultiheadAttention attention_{nullptr};
  torch::nn::Linear attention_out_{nullptr};
  torch::nn::BatchNorm1d norm1_{nullptr};
  torch::nn::Sequential feedforward_{nullptr};
  torch::nn::BatchNorm1d norm2_{nullptr};
};
TORCH_MODULE(TransformerBlock);

struct TransformerDenoiserOptions {
  TransformerDenoiserOptions(int64_t action_dim, int64_t observation_dim)
      : action_dim_(action_dim), observation_dim_(observation_dim) {}
  TORCH_ARG(int64_t, action_dim);  // the whole chunk: action_tokens x per-step size
  TORCH_ARG(int64_t, observation_dim);
  TORCH_ARG(int64_t, action_tokens) = 1;
  TORCH_ARG(int64_t, embed_dim) = 128;
  TORCH_ARG(int64_t, token_dim) = 64;
  TORCH_ARG(int64_t, blocks) = 4;
  TORCH_ARG(int64_t, heads) = 16;
  TORCH_ARG(int64_t, attention_dim) = 1024;
  TORCH_ARG(int64_t, feedforward_dim) = 256;
};

class TransformerDenoiserImpl : public torch::nn::Module {
 public:
  explicit TransformerDenoiserImpl(const TransformerDenoiserOptions& options);

  // The observation token ([B, token_dim], position embedding included): depends on the observation only,
  // so a sampler computes it once per action.
  torch::Tensor embedObservation(const torch::Tensor& observation_features);
  // Predicted noise [B, action_dim] for noisy actions [B, action_dim] at normalised steps t/T ([B] or [B, 1]).
  // `decision_token` [B, token_dim], when defined, is one more token after the observation's, which every
  // token attends to (the policy's invitation decision: PolicyNetworkConfig::invitation_decision_input).
  torch::Tensor forwardEmbedded(const torch::Tensor& noisy_action, const torch::Tensor& t_normalized,
                                const torch::Tensor& observation_token, const torch::Tensor& decision_token = {});
  torch::Tensor forward(const torch::Tensor& noisy_action, const torch::Tensor& t_normalized,
                        const torch::Tensor& observation_features);

  const TransformerDenoiserOptions& options() const { return options_; }

 private:
  TransformerDenoiserOptions options_;
  torch::nn::Sequential observation_embed_{nullptr};
  torch::nn::Sequential action_embed_{nullptr};
  SineEmbedding time_embed_{nullptr};
  torch::nn::Linear time_to_token_{nullptr};
  torch::nn::Linear action_to_token_{nullptr};
  torch::nn::Linear observation_to_token_{nullptr};
  SineEmbedding position_embed_{nullptr};
  torch::nn::ModuleList blocks_{nullptr};
  torch::nn::Linear readout_{nullptr};
};
TORCH_MODULE(TransformerDenoiser);

}  // namespace diffusion_facilitator
