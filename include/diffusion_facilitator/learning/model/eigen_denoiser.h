// A trained policy network's transformer denoiser and sampler in plain Eigen, for run-time decisions.
//
// Why: the compact denoiser is a few million multiply-adds per call, but libtorch dispatches each of its
// ~100 operations separately (about 0.7 ms per call, 47 ms for one 58-call Diffusion-X decision), so the
// overhead, not the arithmetic, set the cost. Here the weights are copied once from a PolicyNetwork in eval
// mode and rearranged so that a call is a short chain of matrix products:
//  - eval-mode BatchNorm (and the 1/1.414 residual scale before it) is a per-channel affine map, folded into
//    the linear layer on the residual's branch and a per-channel scale of the residual itself;
//  - the block's two stacked query/key/value projections (to_qkv, then the attention's in_proj) are one
//    linear map, as are the attention's out_proj and attention_out, and each embedding MLP's last linear
//    layer and its *_to_token layer; the 1/sqrt(head width) attention scale goes into the query weights;
//  - the timestep token (time embedding, projection and position embedding) is a table over t = 0..T;
//  - the observation token is computed once per decision (embedObservation), the action tokens' position
//    embeddings are constant biases, and the read-off's timestep and observation parts are computed once
//    per sample instead of once per chunk step.
// The result equals the libtorch network in eval mode up to float rounding (the unit test compares them).
// Nothing here calls libtorch after construction; the encoder stays in libtorch (PolicyNetworkImpl::encode,
// once per decision: the CNN of image conditionings, the standardisation of keypoint inputs) and its output
// is what predict() and embedObservation take.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace diffusion_facilitator {

class NoiseSchedule;
class PolicyNetworkImpl;
struct PolicyNetworkConfig;

class EigenDenoiser {
 public:
  // Row-major, so a [B, D] matrix has the memory layout of a contiguous torch tensor of that shape: one
  // sample per row, the chunk's steps one after the other within a row.
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  // The noise z [B, D] added by the reverse step that leaves step t, called exactly when and in the order
  // the libtorch sampler calls its StepNoise (sampler.h), so the same noise gives the same action.
  using StepNoise = std::function<RowMatrix(int t)>;

  // The observation token of each sample ([token_dim, B], one column per sample): what embedObservation
  // returns and denoise() takes, so that a caller making its own calls embeds the observation only once.
  struct ObservationTokens {
    Eigen::MatrixXf token;
  };

  // Whether a network of this configuration can run here; if not, `reason` (when given) says why, so that a
  // caller can fall back to libtorch. Every configuration PolicyNetworkConfig::fromConfig accepts is
  // supported at present; the check is the place for a future option this path does not implement.
  static bool supports(const PolicyNetworkConfig& config, std::string* reason = nullptr);

  // Copies and folds the parameters of `network`, which must be in eval mode (BatchNorm's running
  // statistics are folded; training mode would use the batch's). Later changes to `network` are not seen.
  // Throws ConfigError for a network in training mode or an unsupported configuration (with supports()'s
  // reason) and InputError if the network's modules are not those of TransformerDenoiser.
  explicit EigenDenoiser(PolicyNetworkImpl& network);

  // Observation features [B, featureDim()] (the keypoint feature vector, or the image encoder's output) ->
  // the observation tokens. A blind network ignores the features (as PolicyNetworkImpl::encode zeroes them).
  // Throws InputError for features of another width.
  ObservationTokens embedObservation(const RowMatrix& features) const;

  // One network call: the raw output [B, actionDim()] (noise, or the clean chunk for prediction "sample") for
  // noisy actions [B, actionDim()] at step t (0..T; the network sees t / T), as forwardEmbedded would give.
  // Throws InputError for inputs of another shape or t outside 0..T.
  RowMatrix denoise(const RowMatrix& noisy_action, int t, const ObservationTokens& observation) const;

  // The configured policy's normalised action [B, actionDim()], as PolicyNetworkImpl::predict: for a diffusion
  // policy the configured sampler from `initial` [B, actionDim()] with `step_noise`, the observation embedded
  // once, plus the mean head's output for model.mean_residual; for an MSE policy the single call with a zero
  // action at t = 0 (`initial` and the noise unused).
  // Throws InputError for inputs or noise of another shape.
  RowMatrix predict(const RowMatrix& features, const RowMatrix& initial, const StepNoise& step_noise) const;

  // Network calls per predict(): 1 for MSE, the sampler's denoiserCalls() for diffusion, twice that when
  // guided (model.guidance_scale other than 1: each step also calls the network on the null observation).
  int networkCalls() const { return mse_ ? 1 : (guided_ ? 2 : 1) * static_cast<int>(steps_.size()); }
  int64_t actionDim() const { return action_dim_; }
  int64_t featureDim() const { return feature_dim_; }
  // Floats held by the folded network (weights, biases and tables), for reports.
  int64_t storedValues() const;

 private:
  // One encoder block after folding; X is [token_dim, tokens] with one column per token.
  struct Block {
    Eigen::MatrixXf qkv_weight;  // [3 attention_dim, token_dim]: query rows (pre-scaled), key rows, value rows
    Eigen::VectorXf qkv_bias;
    Eigen::MatrixXf out_weight;  // [token_dim, attention_dim]: out_proj, attention_out and norm1's scale
    Eigen::VectorXf out_bias;
    Eigen::VectorXf residual1_scale;  // norm1's scale / 1.414, applied to the block's input
    Eigen::MatrixXf ff1_weight;       // [feedforward_dim, token_dim]
    Eigen::VectorXf ff1_bias;
    Eigen::MatrixXf ff2_weight;  // [token_dim, feedforward_dim], norm2's scale folded in
    Eigen::VectorXf ff2_bias;
    Eigen::VectorXf residual2_scale;
  };

  // One step of the sampling loop, with the sampler's arithmetic reduced to coefficients:
  //   eps  = out, or (a - sample_ab * out) * sample_inv for prediction "sample";
  //   x0   = clip(x0_a * a + x0_eps * eps) when the step uses x0 (clipping or DDIM), with clip <= 0 = none;
  //   next = next_x0 * x0 + next_a * a + next_eps * eps + noise_scale * step_noise(noise_t)  (noise_t 0: none).
  struct SamplerStep {
    int t = 1;
    float sample_ab = 0.0f, sample_inv = 1.0f;
    bool uses_x0 = false;
    float x0_a = 0.0f, x0_eps = 0.0f;
    float next_x0 = 0.0f, next_a = 1.0f, next_eps = 0.0f, noise_scale = 0.0f;
    int noise_t = 0;
  };

  struct Workspace;

  void readNetwork(PolicyNetworkImpl& network);
  void planSampler(const PolicyNetworkConfig& config, const NoiseSchedule& schedule);
  void checkRows(const RowMatrix& m, int64_t rows, int64_t cols, const std::string& what) const;
  // The network call on raw buffers: noisy [B, actionDim()] row-major in, output likewise.
  void forward(const float* noisy, int t, const Eigen::MatrixXf& observation, float* out, Workspace& ws) const;
  void attention(const Block& block, Workspace& ws) const;

  bool mse_ = false;
  bool mean_residual_ = false;  // the sampled residual is added to the mean head's output
  bool blind_ = false;
  bool guided_ = false;  // classifier-free guidance: out(null) + guidance_ (out(observation) - out(null))
  float guidance_ = 1.0f;
  bool sample_prediction_ = false;
  int diffusion_steps_ = 0;  // T
  float clip_ = 0.0f;        // the sampler's clip_sample; 0: off
  int64_t action_dim_ = 0, feature_dim_ = 0, horizon_ = 0, step_dim_ = 0;
  int64_t embed_dim_ = 0, token_dim_ = 0, attention_dim_ = 0, heads_ = 0, feedforward_dim_ = 0;
  float leaky_slope_ = 0.01f;
  std::vector<SamplerStep> steps_;

  Eigen::MatrixXf obs_weight1_;  // [embed_dim, feature_dim]
  Eigen::VectorXf obs_bias1_;
  Eigen::MatrixXf obs_weight2_;  // [token_dim, embed_dim]: observation_embed's last layer and observation_to_token
  Eigen::VectorXf obs_bias2_;    // with the observation token's position embedding
  Eigen::MatrixXf act_weight1_;  // [embed_dim, step_dim]
  Eigen::VectorXf act_bias1_;
  Eigen::MatrixXf act_weight2_;  // [token_dim, embed_dim]: action_embed's last layer and action_to_token
  Eigen::MatrixXf act_bias2_;    // [token_dim, horizon]: that bias plus each step's position embedding
  Eigen::MatrixXf time_tokens_;  // [token_dim, T + 1]: column t is the timestep token for t / T
  std::vector<Block> blocks_;
  Eigen::MatrixXf read_time_, read_action_, read_obs_;  // [step_dim, token_dim] each: the read-off's three parts
  Eigen::VectorXf read_bias_;
  // mean_residual: the mean head's layers, GELU between them: [feedforward_dim, token_dim] (or
  // [feedforward_dim, feature_dim] then [feedforward_dim, feedforward_dim] with mean_input features), then
  // [action_dim, feedforward_dim].
  struct MeanLayer {
    Eigen::MatrixXf weight;
    Eigen::VectorXf bias;
  };
  std::vector<MeanLayer> mean_layers_;
  bool mean_reads_features_ = false;  // model.mean_input features
};

}  // namespace diffusion_facilitator
