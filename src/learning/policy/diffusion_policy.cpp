#include "diffusion_facilitator/learning/policy/diffusion_policy.h"

#include <filesystem>
#include <sstream>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/core/observation/image_observation.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/learning/model/eigen_denoiser.h"
#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/training/batch_tensors.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"

namespace diffusion_facilitator {

struct DiffusionPolicy::Impl {
  std::string folder;
  CheckpointInfo info;
  PolicyNetwork network{nullptr};
  std::unique_ptr<BatchNormalizer> normalizer;
  ObservationOptions observation;
  torch::Device device{torch::kCPU};
  at::Generator generator;
  std::unique_ptr<EigenDenoiser> fast;        // the Eigen path, when used
  std::string invitation_decision = "drawn";  // PolicyLoadOptions::invitation_decision

  // The normalised actions [count, D] from `input` (the network input of input()), with the noise drawn
  // from the policy's generator in the same order on either path.
  torch::Tensor sample(const torch::Tensor& input, int64_t count) {
    const int64_t d = info.model.action_dim;
    // Noise is drawn on the CPU from the policy's own seeded generator, so runs repeat on any device.
    auto noise = [&] { return torch::randn({count, d}, generator); };
    if (!fast) {
      // The invitation decision's draw comes first, so a network without one draws the same noise as before.
      torch::Tensor decision = info.model.invitation_decision ? torch::rand({count}, generator) : torch::Tensor();
      // shared: the first sample's draw decides for all, so the samples a closed loop averages into one
      // command are of one mode (a reach averaged with a rest is half a reach).
      if (invitation_decision == "shared") decision = decision.slice(0, 0, 1).expand({count}).contiguous();
      // A uniform of 0 lies below every probability the head gives (invite), 1 above it (wait).
      if (invitation_decision == "invite") decision = torch::zeros({count});
      if (invitation_decision == "wait") decision = torch::ones({count});
      torch::Tensor initial = noise().to(device);
      return network->predict(
          input, initial, [&](int) { return noise().to(device); }, decision);
    }
    using Rows = EigenDenoiser::RowMatrix;
    auto rows = [](const torch::Tensor& t) {
      const torch::Tensor c = t.to(torch::kFloat).contiguous();
      return Rows(Eigen::Map<const Rows>(c.data_ptr<float>(), c.size(0), c.numel() / c.size(0)));
    };
    // The encoder (the CNN of image conditionings, the keypoint inputs' standardisation) stays in libtorch,
    // once per decision.
    const torch::Tensor features = network->encode(input);
    const Rows out = fast->predict(rows(features), rows(noise()), [&](int) { return rows(noise()); });
    return torch::from_blob(const_cast<float*>(out.data()), {out.rows(), out.cols()}, torch::kFloat).clone();
  }

  // The network input of one observation, repeated `count` times along the batch.
  torch::Tensor input(const PolicyObservation& o, int64_t count) {
    if (o.frames.empty()) throw InputError("the policy observation has no frame");
    const ObservationSpec& spec = info.spec;
    std::vector<std::uint8_t> images;
    std::vector<float> features;
    for (int k = 0; k < spec.history; ++k) {
      const ObservedFrame& f = o.frames[std::min(o.frames.size() - 1, static_cast<std::size_t>(k))];
      if (isImageConditioning(spec.conditioning)) {
        if (spec.conditioning == Conditioning::kRaw && f.image.empty())
          throw InputError("this raw-image policy needs a camera frame, the observation has none");
        cv::Mat obs = makeObservation(observation, f.image, f.people);
        if (!obs.isContinuous()) obs = obs.clone();
        images.insert(images.end(), obs.data, obs.data + obs.total() * 3);
      } else {
        const std::vector<float> v = keypointFrameFeatures(f.people, spec);
        features.insert(features.end(), v.begin(), v.end());
      }
    }
    if (spec.discussion_context != DiscussionContext::kNone) {
      if (!o.discussion)
        throw InputError("this policy observes the discussion context " +
                         discussionContextName(spec.discussion_context) +
                         " beside the keypoints, and the observation carries none (only simulated sessions give it)");
      const std::vector<float> v = discussionContextFeatures(*o.discussion, o.frames.front().people, spec);
      features.insert(features.end(), v.begin(), v.end());
    }
    torch::Tensor one = normalizer->observationTensor(images, features, 1, device);
    if (count == 1) return one;
    std::vector<int64_t> sizes(static_cast<std::size_t>(one.dim()), -1);
    sizes[0] = count;
    return one.expand(sizes).contiguous();
  }
};

DiffusionPolicy::DiffusionPolicy() : impl_(std::make_unique<Impl>()) {}
DiffusionPolicy::~DiffusionPolicy() = default;

std::unique_ptr<DiffusionPolicy> DiffusionPolicy::load(const std::string& folder, const PolicyLoadOptions& options) {
  std::unique_ptr<DiffusionPolicy> policy(new DiffusionPolicy());
  Impl& m = *policy->impl_;
  m.folder = folder;
  m.info = readCheckpointInfo(folder);
  if (options.expected_spec) options.expected_spec->requireSame(m.info.spec, "the caller", "checkpoint " + folder);
  if (options.expected_conditioning && *options.expected_conditioning != m.info.spec.conditioning)
    throw ConfigError(folder + ": the checkpoint was trained on " + conditioningName(m.info.spec.conditioning) +
                      " observations, but " + conditioningName(*options.expected_conditioning) +
                      " was asked for (train a policy for that conditioning or change the setting)");
  if (options.threads > 0) torch::set_num_threads(options.threads);
  m.device = resolveDevice(options.device);
  PolicyNetworkConfig config = m.info.model;
  if (!options.sampler.empty()) config.sampler.kind = parseSamplerKind(options.sampler);
  if (options.extra_steps >= 0) config.sampler.extra_steps = options.extra_steps;
  if (options.ddim_steps >= 0) {
    if (options.ddim_steps < 1 || options.ddim_steps > config.diffusion_steps)
      throw ConfigError("ddim_steps must be in 1.." + std::to_string(config.diffusion_steps) + ", got " +
                        std::to_string(options.ddim_steps));
    config.sampler.ddim_steps = options.ddim_steps;
  }
  if (options.guidance_scale >= 0.0) {
    if (options.guidance_scale > 100.0)
      throw ConfigError("guidance_scale must be in 0..100 (negative keeps the checkpoint's), got " +
                        std::to_string(options.guidance_scale));
    config.guidance_scale = options.guidance_scale;
    config.checkGuidance(folder + ": the requested model");
  }
  if (options.mean_scale >= 0.0) {
    if (options.mean_scale > 1.0)
      throw ConfigError("mean_scale must be in 0..1 (negative keeps 1), got " + std::to_string(options.mean_scale));
    if (!config.mean_residual && options.mean_scale != 1.0)
      throw ConfigError(folder + ": mean_scale " + std::to_string(options.mean_scale) +
                        " needs a checkpoint trained with model.mean_residual: true (this one has no mean)");
    config.mean_scale = options.mean_scale;
  }
  if (options.invitation_decision != "drawn" && options.invitation_decision != "shared" &&
      options.invitation_decision != "invite" && options.invitation_decision != "wait")
    throw ConfigError("invitation_decision: allowed values are drawn, shared, invite, wait; given '" +
                      options.invitation_decision + "'");
  if (options.invitation_decision != "drawn" && !config.invitation_decision)
    throw ConfigError(folder + ": invitation_decision " + options.invitation_decision +
                      " needs a checkpoint trained with model.invitation_decision: true (this one decides nothing)");
  m.invitation_decision = options.invitation_decision;
  m.network = PolicyNetwork(config);
  loadCheckpointWeights(folder, m.info, m.network);
  m.network->to(m.device);
  m.network->eval();
  const std::string inference = checkInferenceName(options.inference, "inference");
  std::string reason;
  const bool eigen_possible = m.device.is_cpu() && EigenDenoiser::supports(config, &reason);
  if (inference == "eigen" && !eigen_possible)
    throw ConfigError(folder + ": inference eigen is not possible here (" +
                      (m.device.is_cpu() ? reason : std::string("it runs on the CPU only")) +
                      "); use inference auto or libtorch");
  if (inference != "libtorch" && eigen_possible) m.fast = std::make_unique<EigenDenoiser>(*m.network);
  m.normalizer = std::make_unique<BatchNormalizer>(m.info.normalization, m.info.spec, config.action_transform);
  m.observation.conditioning = m.info.spec.conditioning;
  m.observation.size = m.info.spec.image_size;
  m.observation.plot = m.info.spec.plotOptions();
  m.generator = at::make_generator<at::CPUGeneratorImpl>(options.seed);
  return policy;
}

const ObservationSpec& DiffusionPolicy::spec() const { return impl_->info.spec; }
std::string DiffusionPolicy::kindName() const { return policyKindName(impl_->info.model.kind); }
std::string DiffusionPolicy::inferenceName() const { return impl_->fast ? "eigen" : "libtorch"; }

std::string checkInferenceName(const std::string& name, const std::string& where) {
  if (name != "auto" && name != "eigen" && name != "libtorch")
    throw ConfigError(where + ": allowed values are auto, eigen, libtorch; given '" + name + "'");
  return name;
}
std::string DiffusionPolicy::name() const {
  return kindName() + ":" + std::filesystem::path(impl_->folder).lexically_normal().filename().string();
}
int DiffusionPolicy::networkCallsPerDecision() const { return impl_->network->networkCalls(); }

std::string DiffusionPolicy::description() const {
  std::ostringstream s;
  const CheckpointInfo& i = impl_->info;
  s << kindName() << " policy (" << conditioningName(i.spec.conditioning) << ", " << i.spec.joints.size()
    << " joints, history " << i.spec.history << " x " << i.spec.history_stride << " frames, horizon " << i.spec.horizon
    << ", attention " << i.model.attention_dim << "x" << i.model.heads << " heads, ";
  const PolicyNetworkConfig& run = impl_->network->config();
  if (run.guided()) s << "classifier-free guidance w = " << run.guidance_scale << ", ";
  if (run.mean_residual && run.mean_scale != 1.0) s << "mean x " << run.mean_scale << ", ";
  if (impl_->invitation_decision != "drawn") s << "invitation decision forced: " << impl_->invitation_decision << ", ";
  if (i.model.kind == PolicyKind::kDiffusion) s << samplerKindName(run.sampler.kind) << " with ";
  s << networkCallsPerDecision() << " network call(s) a decision on " << inferenceName() << ", " << i.epochs_done
    << " epochs) from " << impl_->folder;
  return s.str();
}

PolicyPrediction DiffusionPolicy::predict(const PolicyObservation& observation) {
  return predictSamples(observation, 1).front();
}

std::vector<PolicyPrediction> DiffusionPolicy::predictSamples(const PolicyObservation& observation, int count) {
  if (count < 1) throw InputError("predictSamples needs at least one sample, got " + std::to_string(count));
  Impl& m = *impl_;
  torch::InferenceMode inference;
  const int64_t d = m.info.model.action_dim;
  const torch::Tensor normalized = m.sample(m.input(observation, count), count);
  torch::Tensor pixels = m.normalizer->denormalize(normalized).contiguous();
  if (!torch::isfinite(pixels).all().item<bool>())
    throw Error(m.folder + ": the policy produced a non-finite action (corrupt weights?); nothing is published");
  const ObservationSpec& spec = m.info.spec;
  const Eigen::Index J = static_cast<Eigen::Index>(spec.joints.size());
  std::vector<PolicyPrediction> out;
  const float* data = pixels.data_ptr<float>();
  for (int k = 0; k < count; ++k) {
    PolicyPrediction p;
    p.joints = spec.joints;
    p.dx.resize(spec.horizon, J);
    p.dy.resize(spec.horizon, J);
    const float* row = data + static_cast<std::size_t>(k) * static_cast<std::size_t>(d);
    for (int s = 0; s < spec.horizon; ++s)
      for (Eigen::Index j = 0; j < J; ++j) {
        const std::size_t e = static_cast<std::size_t>(s * J + j);
        p.dx(s, j) = row[2 * e];
        p.dy(s, j) = row[2 * e + 1];
      }
    out.push_back(std::move(p));
  }
  return out;
}

std::unique_ptr<FacilitatorPolicy> loadFacilitatorPolicy(const std::string& folder, const PolicyLoadOptions& options) {
  return DiffusionPolicy::load(folder, options);
}

RestPose checkpointRestPose(const std::string& folder) {
  const CheckpointInfo info = readCheckpointInfo(folder);
  if (info.rest_pose.empty())
    throw ConfigError(folder +
                      ": the checkpoint has no rest pose (it was trained before closed-loop support), so a "
                      "robot cannot start its generated facilitator from it; retrain it with train_policy, or use "
                      "the observed facilitator (facilitator_source observed)");
  return info.rest_pose;
}

}  // namespace diffusion_facilitator
