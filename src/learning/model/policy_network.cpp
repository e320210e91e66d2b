#include "diffusion_facilitator/learning/model/policy_network.h"

#include <algorithm>
#include <cmath>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/core/pose/body_parts.h"
#include "diffusion_facilitator/learning/model/speaking_state_label.h"

namespace diffusion_facilitator {

std::string policyKindName(PolicyKind kind) { return kind == PolicyKind::kDiffusion ? "diffusion" : "mse"; }

PolicyKind parsePolicyKind(const std::string& name) {
  if (name == "diffusion") return PolicyKind::kDiffusion;
  if (name == "mse") return PolicyKind::kMse;
  throw ConfigError("unknown policy kind '" + name + "': allowed values are diffusion, mse");
}

PolicyNetworkConfig PolicyNetworkConfig::fromConfig(const ConfigNode& m) {
  m.rejectUnknownKeys({"kind",
                       "encoder_stem_channels",
                       "encoder_channels",
                       "encoder_pooling",
                       "embed_dim",
                       "token_dim",
                       "blocks",
                       "heads",
                       "attention_dim",
                       "feedforward_dim",
                       "schedule",
                       "diffusion_steps",
                       "beta_first",
                       "beta_last",
                       "max_beta",
                       "sampler",
                       "extra_steps",
                       "ddim_steps",
                       "ddim_eta",
                       "clip_sample",
                       "blind",
                       "condition_dropout",
                       "guidance_scale",
                       "prediction",
                       "keypoint_inputs",
                       "action_transform",
                       "auxiliary_weight",
                       "invitation_decision",
                       "invitation_decision_input",
                       "invitation_decision_lead_s",
                       "mean_residual",
                       "mean_residual_joints",
                       "mean_detached",
                       "mean_input",
                       "mean_dropout"});
  PolicyNetworkConfig c;
  c.kind = parsePolicyKind(m.getChoice("kind", {"diffusion", "mse"}, "diffusion"));
  c.encoder.stem_channels(m.getInt("encoder_stem_channels", 16, 1, 1024));
  std::vector<int64_t> channels;
  for (double v : m.getDoubleList("encoder_channels", {32, 64, 128})) {
    if (v < 1 || v > 4096 || v != static_cast<double>(static_cast<int64_t>(v)))
      throw ConfigError(m.path() + ".encoder_channels: each entry must be an integer in 1..4096");
    channels.push_back(static_cast<int64_t>(v));
  }
  if (channels.empty()) throw ConfigError(m.path() + ".encoder_channels: needs at least one entry");
  c.encoder.channels(channels);
  c.encoder.pooling(
      parseImagePooling(m.getChoice("encoder_pooling", {"average", "flatten", "spatial_softmax"}, "average")));
  c.embed_dim = m.getInt("embed_dim", 128, 1, 65536);
  c.token_dim = m.getInt("token_dim", 64, 1, 65536);
  c.blocks = m.getInt("blocks", 4, 0, 64);
  c.heads = m.getInt("heads", 16, 1, 1024);
  c.attention_dim = m.getInt("attention_dim", 1024, 1, 65536);
  if (c.attention_dim % c.heads != 0)
    throw ConfigError(m.path() + ".attention_dim (" + std::to_string(c.attention_dim) +
                      ") must be divisible by heads (" + std::to_string(c.heads) + ")");
  c.feedforward_dim = m.getInt("feedforward_dim", 256, 1, 65536);
  c.schedule = m.getChoice("schedule", {"linear", "squared_cosine"}, "linear");
  c.diffusion_steps = static_cast<int>(m.getInt("diffusion_steps", 50, 1, 10000));
  c.beta_first = m.getDouble("beta_first", 1e-4, 1e-8, 0.5);
  c.beta_last = m.getDouble("beta_last", 0.02, 1e-8, 0.999);
  c.max_beta = m.getDouble("max_beta", 0.999, 1e-6, 0.999999);
  c.sampler.kind = parseSamplerKind(m.getChoice("sampler", {"diffusion_x", "ddpm", "ddim"}, "diffusion_x"));
  c.sampler.extra_steps = static_cast<int>(m.getInt("extra_steps", 8, 0, 1000));
  c.sampler.ddim_steps = static_cast<int>(m.getInt("ddim_steps", 10, 1, c.diffusion_steps));
  c.sampler.ddim_eta = m.getDouble("ddim_eta", 0.0, 0.0, 1.0);
  c.sampler.clip_sample = m.getDouble("clip_sample", 0.0, 0.0, 1e6);
  c.blind = m.getBool("blind", false);
  c.condition_dropout = m.getDouble("condition_dropout", 0.0, 0.0, 1.0);
  c.guidance_scale = m.getDouble("guidance_scale", 1.0, 0.0, 100.0);
  c.checkGuidance(m.path());
  c.prediction = m.getChoice("prediction", {"epsilon", "sample"}, "epsilon");
  c.keypoint_inputs = m.getChoice("keypoint_inputs", {"raw", "standardized_motion"}, "raw");
  c.action_transform = m.getEnum("action_transform", actionTransformNames(), ActionTransform::kNone);
  c.auxiliary_weight = m.getDouble("auxiliary_weight", 0.0, 0.0, 100.0);
  c.invitation_decision = m.getBool("invitation_decision", false);
  if (c.invitation_decision && c.kind != PolicyKind::kDiffusion)
    throw ConfigError(m.path() + ".invitation_decision applies to diffusion models only (an MSE model draws nothing)");
  c.invitation_decision_input = m.getChoice("invitation_decision_input", {"added", "token"}, "added");
  c.invitation_decision_lead_s = m.getDouble("invitation_decision_lead_s", kInvitationLeadSeconds, 0.01, 10.0);
  c.mean_residual = m.getBool("mean_residual", false);
  c.mean_residual_joints = m.getChoice("mean_residual_joints", {"all", "head"}, "all");
  if (c.mean_residual_joints != "all" && !c.mean_residual)
    throw ConfigError(m.path() + ".mean_residual_joints " + c.mean_residual_joints + " needs mean_residual: true");
  c.mean_detached = m.getBool("mean_detached", false);
  if (c.mean_detached && !c.mean_residual) throw ConfigError(m.path() + ".mean_detached needs mean_residual: true");
  c.mean_input = m.getChoice("mean_input", {"token", "features"}, "token");
  if (c.mean_input != "token" && !c.mean_residual)
    throw ConfigError(m.path() + ".mean_input " + c.mean_input + " needs mean_residual: true");
  c.mean_dropout = m.getDouble("mean_dropout", 0.0, 0.0, 0.9);
  if (c.mean_dropout > 0.0 && !c.mean_residual) throw ConfigError(m.path() + ".mean_dropout needs mean_residual: true");
  if (c.mean_input == "features" && c.mean_detached)
    throw ConfigError(m.path() +
                      ".mean_detached with mean_input features: the features are read without their "
                      "gradient already; set one of them");
  if (c.mean_residual && c.kind != PolicyKind::kDiffusion)
    throw ConfigError(m.path() + ".mean_residual applies to diffusion models only (an MSE model is the mean)");
  c.makeSchedule();  // validates the schedule
  return c;
}

void PolicyNetworkConfig::checkGuidance(const std::string& where) const {
  if (guided() && (kind != PolicyKind::kDiffusion || condition_dropout <= 0.0 || blind))
    throw ConfigError(where + ".guidance_scale " + std::to_string(guidance_scale) +
                      " needs a diffusion model trained with condition_dropout > 0 and not blind (the null "
                      "observation's noise is otherwise never learned); 1 turns guidance off");
  if (condition_dropout > 0.0 && kind != PolicyKind::kDiffusion)
    throw ConfigError(where +
                      ".condition_dropout applies to diffusion models only (it trains the null "
                      "observation that guidance_scale uses)");
}

void PolicyNetworkConfig::configureFor(const ObservationSpec& spec) {
  spec.validate();
  action_dim = spec.actionDim();
  action_tokens = spec.horizon;
  if (isImageConditioning(spec.conditioning)) {
    keypoint_features = 0;
    encoder.image_size(spec.image_size);
    encoder.in_channels(3 * spec.history);
  } else {
    keypoint_features = observationFeatureDim(spec);
    keypoint_history = spec.history;
    keypoint_context = discussionContextDim(spec);
  }
  mean_entries.clear();
  if (mean_residual && mean_residual_joints == "head") {
    // The chunk is [H, J, 2]: step k's joint j is entries (k J + j) 2 and + 1.
    const std::size_t joints = spec.joints.size();
    std::vector<float> per_joint;
    for (int joint : spec.joints) per_joint.push_back(bodyPartOf(joint) == BodyPart::kHead ? 1.0f : 0.0f);
    if (std::find(per_joint.begin(), per_joint.end(), 1.0f) == per_joint.end())
      throw ConfigError("model.mean_residual_joints head: the spec's joints hold no head joint (nose, eyes, ears)");
    for (int k = 0; k < spec.horizon; ++k)
      for (std::size_t j = 0; j < joints; ++j) mean_entries.insert(mean_entries.end(), 2, per_joint[j]);
  }
}

NoiseSchedule PolicyNetworkConfig::makeSchedule() const {
  return schedule == "squared_cosine" ? NoiseSchedule::squaredCosine(diffusion_steps, max_beta)
                                      : NoiseSchedule::linear(diffusion_steps, beta_first, beta_last);
}

std::string PolicyNetworkConfig::toYaml() const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << policyKindName(kind);
  out << YAML::Key << "encoder_stem_channels" << YAML::Value << encoder.stem_channels();
  out << YAML::Key << "encoder_channels" << YAML::Value << YAML::Flow << encoder.channels();
  out << YAML::Key << "encoder_pooling" << YAML::Value << imagePoolingName(encoder.pooling());
  out << YAML::Key << "embed_dim" << YAML::Value << embed_dim;
  out << YAML::Key << "token_dim" << YAML::Value << token_dim;
  out << YAML::Key << "blocks" << YAML::Value << blocks;
  out << YAML::Key << "heads" << YAML::Value << heads;
  out << YAML::Key << "attention_dim" << YAML::Value << attention_dim;
  out << YAML::Key << "feedforward_dim" << YAML::Value << feedforward_dim;
  out << YAML::Key << "schedule" << YAML::Value << schedule;
  out << YAML::Key << "diffusion_steps" << YAML::Value << diffusion_steps;
  out << YAML::Key << "beta_first" << YAML::Value << beta_first;
  out << YAML::Key << "beta_last" << YAML::Value << beta_last;
  out << YAML::Key << "max_beta" << YAML::Value << max_beta;
  out << YAML::Key << "sampler" << YAML::Value << samplerKindName(sampler.kind);
  out << YAML::Key << "extra_steps" << YAML::Value << sampler.extra_steps;
  out << YAML::Key << "ddim_steps" << YAML::Value << sampler.ddim_steps;
  out << YAML::Key << "ddim_eta" << YAML::Value << sampler.ddim_eta;
  out << YAML::Key << "clip_sample" << YAML::Value << sampler.clip_sample;
  out << YAML::Key << "blind" << YAML::Value << blind;
  out << YAML::Key << "condition_dropout" << YAML::Value << condition_dropout;
  out << YAML::Key << "guidance_scale" << YAML::Value << guidance_scale;
  out << YAML::Key << "prediction" << YAML::Value << prediction;
  out << YAML::Key << "keypoint_inputs" << YAML::Value << keypoint_inputs;
  out << YAML::Key << "action_transform" << YAML::Value << enumName(actionTransformNames(), action_transform);
  out << YAML::Key << "auxiliary_weight" << YAML::Value << auxiliary_weight;
  out << YAML::Key << "invitation_decision" << YAML::Value << invitation_decision;
  out << YAML::Key << "invitation_decision_input" << YAML::Value << invitation_decision_input;
  out << YAML::Key << "invitation_decision_lead_s" << YAML::Value << invitation_decision_lead_s;
  out << YAML::Key << "mean_residual" << YAML::Value << mean_residual;
  out << YAML::Key << "mean_residual_joints" << YAML::Value << mean_residual_joints;
  out << YAML::Key << "mean_detached" << YAML::Value << mean_detached;
  out << YAML::Key << "mean_input" << YAML::Value << mean_input;
  out << YAML::Key << "mean_dropout" << YAML::Value << mean_dropout;
  out << YAML::EndMap;
  return out.c_str();
}

PolicyNetworkImpl::PolicyNetworkImpl(const PolicyNetworkConfig& config)
    : config_(config), schedule_(config.makeSchedule()) {
  TORCH_CHECK(config.action_dim > 0, "the policy network's action size is not set (PolicyNetworkConfig::configureFor)");
  int64_t observation_dim = config.keypoint_features;
  if (observation_dim == 0) {
    encoder_ = register_module("encoder", ImageEncoder(config.encoder));
    observation_dim = encoder_->featureDim();
  } else if (config.keypoint_inputs == "standardized_motion") {
    const int64_t per_frame = observation_dim - config.keypoint_context;
    TORCH_CHECK(config.keypoint_history >= 1 && config.keypoint_context >= 0 && per_frame > 0 &&
                    per_frame % config.keypoint_history == 0,
                "keypoint features (", per_frame, " beside ", config.keypoint_context,
                " of discussion context) are not a whole number of the ", config.keypoint_history, " history frames");
    input_mean_ = register_buffer("input_mean", torch::zeros({observation_dim}));
    input_std_ = register_buffer("input_std", torch::ones({observation_dim}));
  }
  denoiser_ =
      register_module("denoiser", TransformerDenoiser(TransformerDenoiserOptions(config.action_dim, observation_dim)
                                                          .action_tokens(config.action_tokens)
                                                          .embed_dim(config.embed_dim)
                                                          .token_dim(config.token_dim)
                                                          .blocks(config.blocks)
                                                          .heads(config.heads)
                                                          .attention_dim(config.attention_dim)
                                                          .feedforward_dim(config.feedforward_dim)));
  if (config.auxiliary_weight > 0.0)
    auxiliary_ = register_module("auxiliary", torch::nn::Linear(config.token_dim, kSpeakingStateLabels));
  if (config.invitation_decision) {
    decision_ = register_module("decision", torch::nn::Linear(config.token_dim, 1));
    if (config.decisionHasToken()) {
      decision_tokens_ = register_parameter("decision_tokens", torch::randn({2, config.token_dim}));
    } else {
      // Zero at the start: the untrained denoiser sees the same token either way, and the embedding grows
      // only as far as telling the two modes apart lowers the loss.
      invite_embedding_ = register_parameter("invite_embedding", torch::zeros({config.token_dim}));
    }
  }
  if (config.mean_residual) {
    // Reading the features, the head is its own encoder: one more hidden layer than on the token, which the
    // denoiser's observation MLP has already embedded.
    const bool own = config.meanReadsFeatures();
    torch::nn::Sequential head(torch::nn::Linear(own ? observation_dim : config.token_dim, config.feedforward_dim),
                               torch::nn::GELU());
    if (own) {
      head->push_back(torch::nn::Linear(config.feedforward_dim, config.feedforward_dim));
      head->push_back(torch::nn::GELU());
    }
    head->push_back(torch::nn::Linear(config.feedforward_dim, config.action_dim));
    mean_head_ = register_module("mean_head", head);
  }
  if (!config.mean_entries.empty()) {
    TORCH_CHECK(static_cast<int64_t>(config.mean_entries.size()) == config.action_dim, "the mean's entries (",
                config.mean_entries.size(), ") are not the action's ", config.action_dim);
    mean_entries_ = register_buffer("mean_entries", torch::tensor(config.mean_entries));
  }
}

torch::Tensor PolicyNetworkImpl::prepareImages(const torch::Tensor& images_uint8) {
  TORCH_CHECK(images_uint8.dim() == 5 && images_uint8.size(4) == 3 && images_uint8.scalar_type() == torch::kUInt8,
              "images must be uint8 [batch, history, H, W, 3], got ", images_uint8.sizes(), " of ",
              images_uint8.scalar_type());
  const int64_t b = images_uint8.size(0), h = images_uint8.size(1);
  // [B, To, S, S, 3] -> [B, To, 3, S, S] -> [B, 3 To, S, S]: frame k's channels are 3k..3k+2.
  return images_uint8.permute({0, 1, 4, 2, 3})
      .reshape({b, 3 * h, images_uint8.size(2), images_uint8.size(3)})
      .to(torch::kFloat32)
      .div(127.5)
      .sub(1.0)
      .contiguous();
}

torch::Tensor PolicyNetworkImpl::encode(const torch::Tensor& observation) {
  torch::Tensor features;
  if (encoder_) {
    features = encoder_->forward(observation);
  } else {
    TORCH_CHECK(observation.dim() == 2 && observation.size(1) == config_.keypoint_features,
                "keypoint features must be [batch, ", config_.keypoint_features, "], got ", observation.sizes());
    features = standardizesInputs() ? (keypointMotion(observation) - input_mean_) / input_std_ : observation;
  }
  return config_.blind ? torch::zeros_like(features) : features;
}

torch::Tensor PolicyNetworkImpl::keypointMotion(const torch::Tensor& features) const {
  TORCH_CHECK(features.dim() == 2 && features.size(1) == config_.keypoint_features,
              "keypoint features must be [batch, ", config_.keypoint_features, "], got ", features.sizes());
  const int64_t history = config_.keypoint_history;
  if (history == 1) return features;
  // The discussion context (the last keypoint_context values) is one moment's state, not a frame: it passes.
  const int64_t per_frames = config_.keypoint_features - config_.keypoint_context;
  torch::Tensor frames = features.slice(1, 0, per_frames).reshape({features.size(0), history, -1});  // newest first
  torch::Tensor motion = frames.slice(1, 0, history - 1) - frames.slice(1, 1, history);
  torch::Tensor out = torch::cat({frames.slice(1, 0, 1), motion}, 1).reshape({features.size(0), -1});
  if (config_.keypoint_context == 0) return out;
  return torch::cat({out, features.slice(1, per_frames)}, 1);
}

void PolicyNetworkImpl::setInputStatistics(const torch::Tensor& mean, const torch::Tensor& std) {
  if (!standardizesInputs())
    throw ConfigError(
        "this network takes its keypoint features raw (model.keypoint_inputs); it has no input statistics");
  const int64_t f = input_mean_.size(0);
  if (mean.dim() != 1 || mean.size(0) != f || std.dim() != 1 || std.size(0) != f)
    throw InputError("input statistics must have " + std::to_string(f) + " entries each");
  if (!torch::isfinite(mean).all().item<bool>() || !torch::isfinite(std).all().item<bool>())
    throw InputError("input statistics hold a non-finite entry");
  torch::NoGradGuard no_grad;
  input_mean_.copy_(mean.to(input_mean_.options()));
  input_std_.copy_(torch::where(std < 1e-6, torch::ones_like(std), std).to(input_std_.options()));
}

namespace {
torch::Tensor maskedMse(const torch::Tensor& prediction, const torch::Tensor& target, const torch::Tensor& mask) {
  return ((prediction - target).pow(2) * mask).sum() / mask.sum().clamp_min(1.0);
}
}  // namespace

torch::Tensor PolicyNetworkImpl::auxiliaryLogits(const torch::Tensor& observation) {
  TORCH_CHECK(!auxiliary_.is_empty(), "this network has no auxiliary head (model.auxiliary_weight 0)");
  return auxiliary_->forward(denoiser_->embedObservation(encode(observation)));
}

torch::Tensor PolicyNetworkImpl::loss(const torch::Tensor& observation, const torch::Tensor& actions,
                                      const torch::Tensor& mask, const torch::Tensor& labels,
                                      const torch::Tensor& positive_weight, const torch::Tensor& mean_rows,
                                      LossParts* parts) {
  TORCH_CHECK(actions.dim() == 2 && actions.size(1) == config_.action_dim && mask.sizes() == actions.sizes(),
              "actions and mask must be [batch, ", config_.action_dim, "], got ", actions.sizes(), " and ",
              mask.sizes());
  torch::Tensor features = encode(observation);
  const int64_t batch = actions.size(0);
  const torch::Tensor seen = features;
  const bool dropout = config_.condition_dropout > 0.0 && config_.kind == PolicyKind::kDiffusion;
  if (dropout) {
    torch::Tensor keep = (torch::rand({batch, 1}, features.options()) >= config_.condition_dropout);
    features = features * keep.to(features.dtype());
  }
  torch::Tensor token = denoiser_->embedObservation(features);
  // The auxiliary head and the mean head see the observation as seen, whatever condition_dropout hid.
  const bool heads_see = !auxiliary_.is_empty() || !decision_.is_empty() || config_.mean_residual;
  const torch::Tensor seen_token = dropout && heads_see ? denoiser_->embedObservation(seen) : token;
  torch::Tensor auxiliary = torch::zeros({}, actions.options());
  if (!auxiliary_.is_empty()) {
    TORCH_CHECK(
        labels.defined() && labels.dim() == 2 && labels.size(0) == batch && labels.size(1) == kSpeakingStateLabels,
        "the auxiliary head needs labels [", batch, ", ", kSpeakingStateLabels, "]");
    auxiliary = config_.auxiliary_weight *
                torch::binary_cross_entropy_with_logits(auxiliary_->forward(seen_token), labels, {}, positive_weight);
  }
  torch::Tensor decision = torch::zeros({}, actions.options());
  torch::Tensor decision_token;
  if (!decision_.is_empty()) {
    TORCH_CHECK(
        labels.defined() && labels.dim() == 2 && labels.size(0) == batch && labels.size(1) == kSpeakingStateLabels,
        "the invitation decision needs labels [", batch, ", ", kSpeakingStateLabels, "]");
    const torch::Tensor invite = labels.select(1, kInvitationComingLabel);
    decision = torch::binary_cross_entropy_with_logits(decision_->forward(seen_token).squeeze(1), invite);
    // Teacher forcing: the denoiser learns the chunk of the mode the human chose.
    decision_token = tellDecision(token, invite);
  }
  const auto report = [&](const torch::Tensor& chunk, const torch::Tensor& mean) {
    if (!parts) return;
    parts->chunk = chunk.item<double>();
    parts->mean_head = mean.item<double>();
    parts->auxiliary = auxiliary.item<double>();
    parts->decision = decision.item<double>();
  };
  if (config_.kind == PolicyKind::kMse) {
    const torch::Tensor chunk = maskedMse(regressedChunk(token), actions, mask);
    report(chunk, torch::zeros({}));
    return chunk + auxiliary;
  }
  // Missing entries are set to 0 (the mean) and left out of the loss.
  torch::Tensor target = actions * mask;
  torch::Tensor mean_loss = torch::zeros({}, actions.options());
  if (config_.mean_residual) {
    const torch::Tensor mean = conditionalMean(config_.meanReadsFeatures() ? seen
                                               : config_.mean_detached     ? seen_token.detach()
                                                                           : seen_token);
    torch::Tensor mean_mask = mean_entries_.defined() ? mask * mean_entries_ : mask;
    if (mean_rows.defined()) {
      TORCH_CHECK(mean_rows.dim() == 1 && mean_rows.size(0) == batch, "mean_rows must be [", batch, "], got ",
                  mean_rows.sizes());
      mean_mask = mean_mask * mean_rows.to(mask.options()).unsqueeze(1);
    }
    mean_loss = maskedMse(mean, actions, mean_mask);
    target = (actions - mean.detach()) * mask;
  }
  const int T = schedule_.steps();
  torch::Tensor t = torch::randint(1, T + 1, {batch}, actions.options().dtype(torch::kLong));
  torch::Tensor eps = torch::randn_like(actions);
  torch::Tensor noisy = addNoise(schedule_, target, eps, t);
  torch::Tensor prediction = denoiser_->forwardEmbedded(noisy, t.to(actions.dtype()) / T, token, decision_token);
  const torch::Tensor chunk = maskedMse(prediction, config_.prediction == "sample" ? target : eps, mask);
  report(chunk, mean_loss);
  return chunk + mean_loss + auxiliary + decision;
}

torch::Tensor PolicyNetworkImpl::regressedChunk(const torch::Tensor& token) {
  const int64_t batch = token.size(0);
  return denoiser_->forwardEmbedded(torch::zeros({batch, config_.action_dim}, token.options()),
                                    torch::zeros({batch}, token.options()), token);
}

torch::Tensor PolicyNetworkImpl::tellDecision(torch::Tensor& token, const torch::Tensor& invite) const {
  if (decision_tokens_.defined()) return decision_tokens_.index_select(0, invite.to(torch::kLong));
  token = token + invite.unsqueeze(1) * invite_embedding_;
  return {};
}

torch::Tensor PolicyNetworkImpl::conditionalMean(const torch::Tensor& input) {
  TORCH_CHECK(!mean_head_.is_empty(), "this network has no mean head (model.mean_residual false)");
  // Features are read without their gradient, so an image encoder is shaped by the diffusion alone.
  torch::Tensor mean = config_.meanReadsFeatures() ? input.detach() : input;
  const bool dropout = config_.mean_dropout > 0.0 && is_training();
  for (auto& layer : *mean_head_) {  // mean_dropout: before every Linear, the input's included
    if (dropout && layer.ptr()->as<torch::nn::LinearImpl>()) mean = torch::dropout(mean, config_.mean_dropout, true);
    mean = layer.forward(mean);
  }
  return mean_entries_.defined() ? mean * mean_entries_ : mean;
}

torch::Tensor PolicyNetworkImpl::invitationProbability(const torch::Tensor& observation) {
  TORCH_CHECK(!decision_.is_empty(), "this network has no invitation decision (model.invitation_decision false)");
  return torch::sigmoid(decision_->forward(denoiser_->embedObservation(encode(observation))).squeeze(1));
}

torch::Tensor PolicyNetworkImpl::predict(const torch::Tensor& observation, const torch::Tensor& initial,
                                         const StepNoise& step_noise, const torch::Tensor& decision_uniform) {
  torch::Tensor features = encode(observation);
  // The token as seen, which the mean head reads; the denoiser's carries the decision as well.
  const torch::Tensor seen_token = denoiser_->embedObservation(features);
  torch::Tensor token = seen_token;
  const int64_t batch = observation.size(0);
  auto opts = token.options();
  if (config_.kind == PolicyKind::kMse) return regressedChunk(token);
  TORCH_CHECK(initial.dim() == 2 && initial.size(0) == batch && initial.size(1) == config_.action_dim,
              "initial noise must be [", batch, ", ", config_.action_dim, "], got ", initial.sizes());
  const double T = schedule_.steps();
  const bool sample_prediction = config_.prediction == "sample";
  // Guidance acts on the raw output: the conversion of a clean-chunk prediction to noise is affine in it, so
  // guiding either is the same.
  torch::Tensor null_token = config_.guided() ? denoiser_->embedObservation(torch::zeros_like(features)) : token;
  torch::Tensor decision_token;  // invitation_decision_input token only
  if (!decision_.is_empty()) {
    TORCH_CHECK(decision_uniform.defined() && decision_uniform.dim() == 1 && decision_uniform.size(0) == batch,
                "the invitation decision needs a uniform draw per row [", batch, "]");
    const torch::Tensor probability = torch::sigmoid(decision_->forward(seen_token).squeeze(1));
    const torch::Tensor invite = (decision_uniform.to(probability.device()) < probability).to(token.dtype());
    decision_token = tellDecision(token, invite);
    if (config_.guided()) tellDecision(null_token, invite);  // the guidance contrasts the observation only
  }
  const double w = config_.guidance_scale;
  Denoiser denoiser = [&](const at::Tensor& a, int t) {
    const torch::Tensor step = torch::full({1}, t / T, opts);
    torch::Tensor out = denoiser_->forwardEmbedded(a, step, token, decision_token);
    if (config_.guided()) {
      const torch::Tensor null_out = denoiser_->forwardEmbedded(a, step, null_token, decision_token);
      out = null_out + w * (out - null_out);
    }
    if (!sample_prediction) return out;
    const double ab = schedule_.alphaBar(t);
    return (a - std::sqrt(ab) * out) / std::sqrt(1.0 - ab);
  };
  torch::Tensor sampled = sample(schedule_, denoiser, initial, step_noise, config_.sampler);
  if (!config_.mean_residual) return sampled;
  return sampled + config_.mean_scale * conditionalMean(config_.meanReadsFeatures() ? features : seen_token);
}

int PolicyNetworkImpl::networkCalls() const {
  if (config_.kind == PolicyKind::kMse) return 1;
  return (config_.guided() ? 2 : 1) * denoiserCalls(schedule_, config_.sampler);
}

}  // namespace diffusion_facilitator
