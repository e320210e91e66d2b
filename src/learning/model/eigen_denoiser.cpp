#include "diffusion_facilitator/learning/model/eigen_denoiser.h"

#include <algorithm>
#include <cmath>

#include <torch/torch.h>
#include <unsupported/Eigen/SpecialFunctions>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/diffusion/sampler.h"
#include "diffusion_facilitator/learning/model/policy_network.h"

namespace diffusion_facilitator {
namespace {

// transformer_denoiser.cpp divides each residual sum by this before its BatchNorm; the agreement test fails
// if the two ever differ.
constexpr double kResidualScale = 1.414;

// A linear map y = w x + b in double: the folding multiplies weights together, and doing that in double
// keeps the folded float weights as close to the network's as one rounding.
struct Affine {
  Eigen::MatrixXd w;  // [out, in]
  Eigen::VectorXd b;  // [out]
};

// outer(inner(x)) as one map.
Affine compose(const Affine& outer, const Affine& inner) { return {outer.w * inner.w, outer.w * inner.b + outer.b}; }

// Reads a network's tensors by name, in double, with errors that name what is missing.
class ParameterReader {
 public:
  explicit ParameterReader(torch::nn::Module& module)
      : parameters_(module.named_parameters()), buffers_(module.named_buffers()), modules_(module.named_modules()) {}

  Eigen::MatrixXd matrix(const std::string& name) const {
    torch::Tensor t = tensor(name).detach().to(torch::kCPU, torch::kDouble).contiguous();
    if (t.dim() == 1) t = t.unsqueeze(1);
    if (t.dim() != 2) throw InputError("EigenDenoiser: tensor '" + name + "' is not a matrix");
    using RowMajorD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    return Eigen::Map<const RowMajorD>(t.data_ptr<double>(), t.size(0), t.size(1));
  }
  Eigen::VectorXd vector(const std::string& name) const {
    const Eigen::MatrixXd m = matrix(name);
    if (m.cols() != 1) throw InputError("EigenDenoiser: tensor '" + name + "' is not a vector");
    return m.col(0);
  }
  Affine linear(const std::string& prefix) const { return {matrix(prefix + ".weight"), vector(prefix + ".bias")}; }

  template <class ModuleImpl>
  const ModuleImpl& module(const std::string& name) const {
    const std::shared_ptr<torch::nn::Module>* m = modules_.find(name);
    const ModuleImpl* typed = m ? (*m)->as<ModuleImpl>() : nullptr;
    if (!typed) throw InputError("EigenDenoiser: the denoiser has no module '" + name + "' of the expected type");
    return *typed;
  }

 private:
  const torch::Tensor& tensor(const std::string& name) const {
    if (const torch::Tensor* p = parameters_.find(name)) return *p;
    if (const torch::Tensor* b = buffers_.find(name)) return *b;
    throw InputError("EigenDenoiser: the denoiser has no tensor '" + name +
                     "' (has TransformerDenoiser changed? eigen_denoiser.cpp reads its modules by name)");
  }

  torch::OrderedDict<std::string, torch::Tensor> parameters_;
  torch::OrderedDict<std::string, torch::Tensor> buffers_;
  torch::OrderedDict<std::string, std::shared_ptr<torch::nn::Module>> modules_;
};

// SineEmbedding (lin2(sin(lin1 x)), lin1 without bias) of a scalar.
Eigen::VectorXd sineEmbedding(const ParameterReader& r, const std::string& prefix, double x) {
  const Eigen::VectorXd inner = (r.matrix(prefix + ".lin1.weight").col(0) * x).array().sin().matrix();
  return r.matrix(prefix + ".lin2.weight") * inner + r.vector(prefix + ".lin2.bias");
}

// Eval-mode BatchNorm as y = scale * x + shift per channel.
struct ChannelAffine {
  Eigen::VectorXd scale, shift;
};

ChannelAffine batchNorm(const ParameterReader& r, const std::string& prefix) {
  const auto& norm = r.module<torch::nn::BatchNorm1dImpl>(prefix);
  if (norm.is_training())
    throw ConfigError("EigenDenoiser: '" + prefix + "' is in training mode; call eval() on the network first");
  if (!norm.options.affine() || !norm.options.track_running_stats())
    throw ConfigError("EigenDenoiser: '" + prefix + "' needs affine parameters and running statistics");
  const Eigen::VectorXd inv_std = (r.vector(prefix + ".running_var").array() + norm.options.eps()).rsqrt().matrix();
  ChannelAffine a;
  a.scale = r.vector(prefix + ".weight").cwiseProduct(inv_std);
  a.shift = r.vector(prefix + ".bias") - r.vector(prefix + ".running_mean").cwiseProduct(a.scale);
  return a;
}

Eigen::MatrixXf toFloat(const Eigen::MatrixXd& m) { return m.cast<float>(); }
Eigen::VectorXf toFloat(const Eigen::VectorXd& v) { return v.cast<float>(); }

template <class Derived>
void leakyRelu(Eigen::MatrixBase<Derived>& m, float slope) {
  m.array() = (m.array() > 0.0f).select(m.array(), m.array() * slope);
}

// torch's exact GELU, x / 2 (1 + erf(x / sqrt 2)), with Eigen's vectorised erf.
void gelu(Eigen::MatrixXf& m) {
  m.array() = 0.5f * m.array() * (1.0f + (m.array() * static_cast<float>(M_SQRT1_2)).erf());
}

}  // namespace

// Buffers for one batch size, allocated once per predict() rather than at each of its network calls.
struct EigenDenoiser::Workspace {
  Workspace(const EigenDenoiser& d, int64_t b)
      : batch(b),
        hidden(d.embed_dim_, b * d.horizon_),
        action_tokens(d.token_dim_, b * d.horizon_),
        x(d.token_dim_, b * (d.horizon_ + 2)),
        y(d.token_dim_, b * (d.horizon_ + 2)),
        qkv(3 * d.attention_dim_, b * (d.horizon_ + 2)),
        attended(d.attention_dim_, b * (d.horizon_ + 2)),
        ff(d.feedforward_dim_, b * (d.horizon_ + 2)),
        scores(d.horizon_ + 2, d.horizon_ + 2),
        context(d.step_dim_) {}
  int64_t batch;
  Eigen::MatrixXf hidden, action_tokens;    // per chunk step, one column each
  Eigen::MatrixXf x, y, qkv, attended, ff;  // per token, sample s in columns s (H + 2) .. s (H + 2) + H + 1
  Eigen::MatrixXf scores;                   // [key, query] of one sample and head
  Eigen::VectorXf context;
};

bool EigenDenoiser::supports(const PolicyNetworkConfig& config, std::string* reason) {
  std::string why;
  if (config.prediction != "epsilon" && config.prediction != "sample")
    why = "prediction '" + config.prediction + "' (supported: epsilon, sample)";
  if (config.invitation_decision) why = "invitation_decision (its decision is drawn in libtorch only)";
  if (reason) *reason = why;
  return why.empty();
}

EigenDenoiser::EigenDenoiser(PolicyNetworkImpl& network) {
  std::string reason;
  if (!supports(network.config(), &reason)) throw ConfigError("EigenDenoiser does not support " + reason);
  if (network.is_training())
    throw ConfigError(
        "EigenDenoiser: the network is in training mode; call eval() first (BatchNorm is folded "
        "with its running statistics)");
  readNetwork(network);
  planSampler(network.config(), network.schedule());
}

void EigenDenoiser::readNetwork(PolicyNetworkImpl& network) {
  const PolicyNetworkConfig& config = network.config();
  TransformerDenoiser denoiser = network.denoiser();
  const TransformerDenoiserOptions& o = denoiser->options();
  mse_ = config.kind == PolicyKind::kMse;
  mean_residual_ = config.mean_residual;
  blind_ = config.blind;
  guided_ = config.guided();
  guidance_ = static_cast<float>(config.guidance_scale);
  sample_prediction_ = config.prediction == "sample";
  action_dim_ = o.action_dim();
  feature_dim_ = o.observation_dim();
  horizon_ = o.action_tokens();
  step_dim_ = action_dim_ / horizon_;
  embed_dim_ = o.embed_dim();
  token_dim_ = o.token_dim();
  attention_dim_ = o.attention_dim();
  heads_ = o.heads();
  feedforward_dim_ = o.feedforward_dim();
  diffusion_steps_ = network.schedule().steps();

  const ParameterReader r(*denoiser);
  const double slope = r.module<torch::nn::LeakyReLUImpl>("action_embed.1").options.negative_slope();
  if (r.module<torch::nn::LeakyReLUImpl>("observation_embed.1").options.negative_slope() != slope)
    throw InputError("EigenDenoiser: the two embedding MLPs' LeakyReLU slopes differ");
  leaky_slope_ = static_cast<float>(slope);
  auto position = [&](int64_t p) { return sineEmbedding(r, "position_embed", static_cast<double>(p)); };

  // Observation: Linear, LeakyReLU, then the MLP's last layer, observation_to_token and the position H + 2.
  const Affine obs1 = r.linear("observation_embed.0");
  const Affine obs2 = compose(r.linear("observation_to_token"), r.linear("observation_embed.2"));
  obs_weight1_ = toFloat(obs1.w);
  obs_bias1_ = toFloat(obs1.b);
  obs_weight2_ = toFloat(obs2.w);
  obs_bias2_ = toFloat(Eigen::VectorXd(obs2.b + position(horizon_ + 2)));

  // Action steps: the same shape; step k (0-based) has position k + 2.
  const Affine act1 = r.linear("action_embed.0");
  const Affine act2 = compose(r.linear("action_to_token"), r.linear("action_embed.2"));
  act_weight1_ = toFloat(act1.w);
  act_bias1_ = toFloat(act1.b);
  act_weight2_ = toFloat(act2.w);
  act_bias2_.resize(token_dim_, horizon_);
  for (int64_t k = 0; k < horizon_; ++k) act_bias2_.col(k) = toFloat(Eigen::VectorXd(act2.b + position(k + 2)));

  // Timestep token for every t the samplers use. The network is fed t / T as a float, so the table is too.
  const Affine time_to_token = r.linear("time_to_token");
  const Eigen::VectorXd time_position = position(1);
  time_tokens_.resize(token_dim_, diffusion_steps_ + 1);
  for (int t = 0; t <= diffusion_steps_; ++t) {
    const double t_normalized = static_cast<float>(static_cast<double>(t) / diffusion_steps_);
    const Eigen::VectorXd token =
        time_to_token.w * sineEmbedding(r, "time_embed", t_normalized) + time_to_token.b + time_position;
    time_tokens_.col(t) = toFloat(token);
  }

  const int64_t A = attention_dim_;
  const double query_scale = 1.0 / std::sqrt(static_cast<double>(A / heads_));
  blocks_.clear();
  for (int64_t i = 0; i < o.blocks(); ++i) {
    const std::string p = "blocks." + std::to_string(i) + ".";
    const auto& mha = r.module<torch::nn::MultiheadAttentionImpl>(p + "attention");
    if (mha.bias_k.defined() || mha.bias_v.defined() || mha.options.add_zero_attn() || !mha._qkv_same_embed_dim)
      throw InputError("EigenDenoiser: '" + p + "attention' uses options this path does not implement");
    if (r.module<torch::nn::GELUImpl>(p + "feedforward.1").options.approximate() != "none")
      throw InputError("EigenDenoiser: '" + p + "feedforward.1' is not the exact (erf) GELU");
    // to_qkv gives the attention its query, key and value inputs, which in_proj projects again: one map each.
    const Affine to_qkv = r.linear(p + "to_qkv");
    const Affine in_proj{r.matrix(p + "attention.in_proj_weight"), r.vector(p + "attention.in_proj_bias")};
    Affine qkv{Eigen::MatrixXd(3 * A, token_dim_), Eigen::VectorXd(3 * A)};
    for (int64_t part = 0; part < 3; ++part) {
      const Affine outer{in_proj.w.middleRows(part * A, A), in_proj.b.segment(part * A, A)};
      const Affine inner{to_qkv.w.middleRows(part * A, A), to_qkv.b.segment(part * A, A)};
      const Affine fused = compose(outer, inner);
      // multi_head_attention_forward scales the projected query (bias included) by 1/sqrt(head width).
      const double scale = part == 0 ? query_scale : 1.0;
      qkv.w.middleRows(part * A, A) = fused.w * scale;
      qkv.b.segment(part * A, A) = fused.b * scale;
    }
    // norm1((x + attention_out(out_proj(o))) / 1.414) = k1 x + (k1 W) o + (k1 b + shift1), k1 = scale1 / 1.414.
    const Affine out = compose(r.linear(p + "attention_out"), r.linear(p + "attention.out_proj"));
    const ChannelAffine norm1 = batchNorm(r, p + "norm1");
    const Eigen::VectorXd k1 = norm1.scale / kResidualScale;
    // The same for the feed-forward branch and norm2.
    const Affine ff1 = r.linear(p + "feedforward.0");
    const Affine ff2 = r.linear(p + "feedforward.2");
    const ChannelAffine norm2 = batchNorm(r, p + "norm2");
    const Eigen::VectorXd k2 = norm2.scale / kResidualScale;

    Block b;
    b.qkv_weight = toFloat(qkv.w);
    b.qkv_bias = toFloat(qkv.b);
    b.out_weight = toFloat(Eigen::MatrixXd(k1.asDiagonal() * out.w));
    b.out_bias = toFloat(Eigen::VectorXd(k1.cwiseProduct(out.b) + norm1.shift));
    b.residual1_scale = toFloat(k1);
    b.ff1_weight = toFloat(ff1.w);
    b.ff1_bias = toFloat(ff1.b);
    b.ff2_weight = toFloat(Eigen::MatrixXd(k2.asDiagonal() * ff2.w));
    b.ff2_bias = toFloat(Eigen::VectorXd(k2.cwiseProduct(ff2.b) + norm2.shift));
    b.residual2_scale = toFloat(k2);
    blocks_.push_back(std::move(b));
  }

  // readout reads [timestep, a_k, observation] concatenated: three [step_dim, token_dim] parts.
  const Affine readout = r.linear("readout");
  read_time_ = toFloat(Eigen::MatrixXd(readout.w.leftCols(token_dim_)));
  read_action_ = toFloat(Eigen::MatrixXd(readout.w.middleCols(token_dim_, token_dim_)));
  read_obs_ = toFloat(Eigen::MatrixXd(readout.w.rightCols(token_dim_)));
  read_bias_ = toFloat(readout.b);

  if (mean_residual_) {
    // Linear, exact GELU, ..., Linear: two layers on the token, three on the features (mean_input).
    mean_reads_features_ = config.meanReadsFeatures();
    torch::nn::Sequential head = network.meanHead();
    const std::size_t expected = mean_reads_features_ ? 5 : 3;
    bool shaped = !head.is_empty() && head->size() == expected;
    for (std::size_t i = 1; shaped && i < expected; i += 2)
      shaped =
          head[i]->as<torch::nn::GELUImpl>() && head[i]->as<torch::nn::GELUImpl>()->options.approximate() == "none";
    if (!shaped)
      throw InputError("EigenDenoiser: the mean head is not " +
                       std::string(mean_reads_features_ ? "Linear, exact GELU, Linear, exact GELU, Linear"
                                                        : "Linear, exact GELU, Linear"));
    const ParameterReader h(*head);
    mean_layers_.clear();
    for (std::size_t i = 0; i < expected; i += 2) {
      const Affine layer = h.linear(std::to_string(i));
      mean_layers_.push_back({toFloat(layer.w), toFloat(layer.b)});
    }
    // mean_scale multiplies the mean's output layer; mean_residual_joints head: the entries left out are 0,
    // as rows of zeros.
    MeanLayer& last = mean_layers_.back();
    last.weight *= static_cast<float>(config.mean_scale);
    last.bias *= static_cast<float>(config.mean_scale);
    const std::vector<float>& entries = config.mean_entries;
    if (!entries.empty()) {
      if (static_cast<int64_t>(entries.size()) != last.bias.size())
        throw InputError("EigenDenoiser: the mean's entries are not the action's");
      for (Eigen::Index i = 0; i < last.bias.size(); ++i) {
        last.weight.row(i) *= entries[static_cast<std::size_t>(i)];
        last.bias(i) *= entries[static_cast<std::size_t>(i)];
      }
    }
  }
}

void EigenDenoiser::planSampler(const PolicyNetworkConfig& config, const NoiseSchedule& schedule) {
  steps_.clear();
  if (mse_) return;
  const SamplerOptions& options = config.sampler;
  const int expected_calls = denoiserCalls(schedule, options);  // validates the options as sample() does
  clip_ = static_cast<float>(options.clip_sample);
  const bool clip = options.clip_sample > 0.0;

  // The DDPM step of sampler.cpp: its eps form, or its x0 (posterior) form when clipping.
  auto ddpm = [&](int t) {
    SamplerStep s;
    s.t = t;
    const double alpha = schedule.alpha(t);
    if (clip) {
      const double ab = schedule.alphaBar(t), ab_prev = t > 1 ? schedule.alphaBar(t - 1) : 1.0;
      s.uses_x0 = true;
      s.x0_a = static_cast<float>(1.0 / std::sqrt(ab));
      s.x0_eps = static_cast<float>(-std::sqrt(1.0 - ab) / std::sqrt(ab));
      s.next_x0 = static_cast<float>(std::sqrt(ab_prev) * schedule.beta(t) / (1.0 - ab));
      s.next_a = static_cast<float>(std::sqrt(alpha) * (1.0 - ab_prev) / (1.0 - ab));
      s.next_eps = 0.0f;
    } else {
      s.next_a = static_cast<float>(1.0 / std::sqrt(alpha));
      s.next_eps = static_cast<float>(-schedule.epsilonCoefficient(t) / std::sqrt(alpha));
    }
    if (t > 1) {
      s.noise_scale = static_cast<float>(schedule.sigma(t));
      s.noise_t = t;
    }
    return s;
  };

  if (options.kind == SamplerKind::kDdim) {
    const std::vector<int> taus = ddimTimesteps(schedule.steps(), options.ddim_steps);
    for (std::size_t k = 0; k < taus.size(); ++k) {
      const int t = taus[k];
      const bool last = k + 1 == taus.size();
      const double ab = schedule.alphaBar(t);
      const double ab_prev = last ? 1.0 : schedule.alphaBar(taus[k + 1]);
      const double sigma = options.ddim_eta * std::sqrt((1.0 - ab_prev) / (1.0 - ab) * (1.0 - ab / ab_prev));
      SamplerStep s;
      s.t = t;
      s.uses_x0 = true;
      s.x0_a = static_cast<float>(1.0 / std::sqrt(ab));
      s.x0_eps = static_cast<float>(-std::sqrt(1.0 - ab) / std::sqrt(ab));
      s.next_x0 = static_cast<float>(std::sqrt(ab_prev));
      s.next_a = 0.0f;
      s.next_eps = static_cast<float>(std::sqrt(std::max(0.0, 1.0 - ab_prev - sigma * sigma)));
      if (options.ddim_eta > 0.0 && !last) {
        s.noise_scale = static_cast<float>(sigma);
        s.noise_t = t;
      }
      steps_.push_back(s);
    }
  } else {
    for (int t = schedule.steps(); t >= 1; --t) steps_.push_back(ddpm(t));
  }
  // Diffusion-X's (and DDIM's) noise-free steps at t = 1; plain DDPM has none.
  if (options.kind != SamplerKind::kDdpm)
    for (int i = 0; i < options.extra_steps; ++i) steps_.push_back(ddpm(1));

  if (sample_prediction_)
    for (SamplerStep& s : steps_) {
      const double ab = schedule.alphaBar(s.t);
      s.sample_ab = static_cast<float>(std::sqrt(ab));
      s.sample_inv = static_cast<float>(1.0 / std::sqrt(1.0 - ab));
    }
  if (static_cast<int>(steps_.size()) != expected_calls)
    throw ConfigError("EigenDenoiser: planned " + std::to_string(steps_.size()) + " network calls, the sampler makes " +
                      std::to_string(expected_calls));
}

int64_t EigenDenoiser::storedValues() const {
  int64_t n = obs_weight1_.size() + obs_bias1_.size() + obs_weight2_.size() + obs_bias2_.size() + act_weight1_.size() +
              act_bias1_.size() + act_weight2_.size() + act_bias2_.size() + time_tokens_.size() + read_time_.size() +
              read_action_.size() + read_obs_.size() + read_bias_.size();
  for (const MeanLayer& layer : mean_layers_) n += layer.weight.size() + layer.bias.size();
  for (const Block& b : blocks_)
    n += b.qkv_weight.size() + b.qkv_bias.size() + b.out_weight.size() + b.out_bias.size() + b.residual1_scale.size() +
         b.ff1_weight.size() + b.ff1_bias.size() + b.ff2_weight.size() + b.ff2_bias.size() + b.residual2_scale.size();
  return n;
}

void EigenDenoiser::checkRows(const RowMatrix& m, int64_t rows, int64_t cols, const std::string& what) const {
  if (m.rows() != rows || m.cols() != cols)
    throw InputError("EigenDenoiser: " + what + " must be [" + std::to_string(rows) + ", " + std::to_string(cols) +
                     "], got [" + std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + "]");
}

EigenDenoiser::ObservationTokens EigenDenoiser::embedObservation(const RowMatrix& features) const {
  checkRows(features, features.rows(), feature_dim_, "observation features");
  const int64_t batch = features.rows();
  Eigen::MatrixXf hidden(embed_dim_, batch);
  if (blind_) {
    hidden = obs_bias1_.replicate(1, batch);  // the network sees zeros: the first layer gives its bias
  } else {
    // Row-major [B, F] is column-major [F, B]: one column per sample.
    const Eigen::Map<const Eigen::MatrixXf> f(features.data(), feature_dim_, batch);
    hidden.noalias() = obs_weight1_ * f;
    hidden.colwise() += obs_bias1_;
  }
  leakyRelu(hidden, leaky_slope_);
  ObservationTokens tokens;
  tokens.token.noalias() = obs_weight2_ * hidden;
  tokens.token.colwise() += obs_bias2_;
  return tokens;
}

EigenDenoiser::RowMatrix EigenDenoiser::denoise(const RowMatrix& noisy_action, int t,
                                                const ObservationTokens& observation) const {
  const int64_t batch = noisy_action.rows();
  checkRows(noisy_action, batch, action_dim_, "noisy action");
  if (observation.token.rows() != token_dim_ || observation.token.cols() != batch)
    throw InputError("EigenDenoiser: observation tokens are for another batch size or network");
  if (t < 0 || t > diffusion_steps_)
    throw InputError("EigenDenoiser: step " + std::to_string(t) + " outside 0.." + std::to_string(diffusion_steps_));
  Workspace ws(*this, batch);
  RowMatrix out(batch, action_dim_);
  forward(noisy_action.data(), t, observation.token, out.data(), ws);
  return out;
}

EigenDenoiser::RowMatrix EigenDenoiser::predict(const RowMatrix& features, const RowMatrix& initial,
                                                const StepNoise& step_noise) const {
  const ObservationTokens observation = embedObservation(features);
  const int64_t batch = features.rows();
  Workspace ws(*this, batch);
  RowMatrix out(batch, action_dim_);
  RowMatrix mean;
  if (mean_residual_) {
    // One column per sample: the token, or the features ([B, F] row-major is [F, B] column-major; a blind
    // network's are zeros, as its encode() gives).
    Eigen::MatrixXf m = observation.token;
    if (mean_reads_features_)
      m = blind_ ? Eigen::MatrixXf::Zero(feature_dim_, batch)
                 : Eigen::MatrixXf(Eigen::Map<const Eigen::MatrixXf>(features.data(), feature_dim_, batch));
    for (std::size_t i = 0; i < mean_layers_.size(); ++i) {
      if (i > 0) gelu(m);
      Eigen::MatrixXf next = mean_layers_[i].weight * m;
      next.colwise() += mean_layers_[i].bias;
      m.swap(next);
    }
    mean = m.transpose();
  }
  if (mse_) {
    const RowMatrix zero = RowMatrix::Zero(batch, action_dim_);
    forward(zero.data(), 0, observation.token, out.data(), ws);
    return out;
  }
  checkRows(initial, batch, action_dim_, "initial noise");
  // The null observation is zero features, as the network saw in training (condition_dropout).
  const ObservationTokens null_observation =
      guided_ ? embedObservation(RowMatrix::Zero(batch, feature_dim_)) : ObservationTokens{};
  RowMatrix a = initial, eps(batch, action_dim_), x0(batch, action_dim_), next(batch, action_dim_);
  RowMatrix null_out(guided_ ? batch : 0, action_dim_);
  for (const SamplerStep& s : steps_) {
    forward(a.data(), s.t, observation.token, out.data(), ws);
    if (guided_) {
      forward(a.data(), s.t, null_observation.token, null_out.data(), ws);
      out = null_out + guidance_ * (out - null_out);
    }
    if (sample_prediction_)
      eps = (a - s.sample_ab * out) * s.sample_inv;
    else
      eps.swap(out);
    next = s.next_a * a + s.next_eps * eps;
    if (s.uses_x0) {
      x0 = s.x0_a * a + s.x0_eps * eps;
      if (clip_ > 0.0f) x0 = x0.cwiseMax(-clip_).cwiseMin(clip_);
      next += s.next_x0 * x0;
    }
    if (s.noise_t > 0) {
      const RowMatrix z = step_noise(s.noise_t);
      checkRows(z, batch, action_dim_, "sampling noise at step " + std::to_string(s.noise_t));
      next += s.noise_scale * z;
    }
    a.swap(next);
  }
  if (mean_residual_) a += mean;
  return a;
}

void EigenDenoiser::forward(const float* noisy, int t, const Eigen::MatrixXf& observation, float* out,
                            Workspace& ws) const {
  const int64_t batch = ws.batch, H = horizon_, L = horizon_ + 2;
  // Row-major [B, H * step_dim] is column-major [step_dim, B H]: column s H + k is step k of sample s.
  const Eigen::Map<const Eigen::MatrixXf> steps(noisy, step_dim_, batch * H);
  ws.hidden.noalias() = act_weight1_ * steps;
  ws.hidden.colwise() += act_bias1_;
  leakyRelu(ws.hidden, leaky_slope_);
  ws.action_tokens.noalias() = act_weight2_ * ws.hidden;
  // Tokens of sample s: [timestep, a_1 .. a_H, observation] in columns s L .. s L + H + 1.
  for (int64_t s = 0; s < batch; ++s) {
    ws.x.col(s * L) = time_tokens_.col(t);
    ws.x.middleCols(s * L + 1, H) = ws.action_tokens.middleCols(s * H, H) + act_bias2_;
    ws.x.col(s * L + H + 1) = observation.col(s);
  }
  for (const Block& b : blocks_) {
    ws.qkv.noalias() = b.qkv_weight * ws.x;
    ws.qkv.colwise() += b.qkv_bias;
    attention(b, ws);
    ws.y.noalias() = b.out_weight * ws.attended;
    ws.y.array() += (ws.x.array().colwise() * b.residual1_scale.array()).colwise() + b.out_bias.array();
    ws.ff.noalias() = b.ff1_weight * ws.y;
    ws.ff.colwise() += b.ff1_bias;
    gelu(ws.ff);
    ws.x.noalias() = b.ff2_weight * ws.ff;
    ws.x.array() += (ws.y.array().colwise() * b.residual2_scale.array()).colwise() + b.ff2_bias.array();
  }
  for (int64_t s = 0; s < batch; ++s) {
    // Step k's output: read_action a_k + (read_time timestep + read_obs observation + bias), the bracket
    // shared by all H steps. Written straight into row s of the row-major output.
    Eigen::Map<Eigen::MatrixXf> out_s(out + s * action_dim_, step_dim_, H);
    out_s.noalias() = read_action_ * ws.x.middleCols(s * L + 1, H);
    ws.context.noalias() = read_time_ * ws.x.col(s * L);
    ws.context.noalias() += read_obs_ * ws.x.col(s * L + H + 1);
    ws.context += read_bias_;
    out_s.colwise() += ws.context;
  }
}

void EigenDenoiser::attention(const Block& b, Workspace& ws) const {
  const int64_t A = attention_dim_, width = attention_dim_ / heads_, L = horizon_ + 2;
  for (int64_t s = 0; s < ws.batch; ++s) {
    for (int64_t h = 0; h < heads_; ++h) {
      const auto q = ws.qkv.block(h * width, s * L, width, L);
      const auto k = ws.qkv.block(A + h * width, s * L, width, L);
      const auto v = ws.qkv.block(2 * A + h * width, s * L, width, L);
      // scores(j, i): key j for query i, so each query's softmax runs down one contiguous column. Column by
      // column rather than with rowwise() broadcasts, which Eigen cannot vectorise in a column-major matrix
      // (measured: a scalar expf then took 12% of a decision).
      ws.scores.noalias() = k.transpose() * q;
      for (int64_t i = 0; i < L; ++i) {
        auto column = ws.scores.col(i);
        column = (column.array() - column.maxCoeff()).exp().matrix();
        column /= column.sum();
      }
      ws.attended.block(h * width, s * L, width, L).noalias() = v * ws.scores;
    }
  }
}

}  // namespace diffusion_facilitator
