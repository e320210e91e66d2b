#include "diffusion_facilitator/core/learning/policy/diffusion_policy.h"

#include <sstream>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/dataset/observation.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/learning/model/policy_network.h"
#include "diffusion_facilitator/core/learning/training/batch_tensors.h"
#include "diffusion_facilitator/core/learning/training/checkpoint.h"

namespace diffusion_facilitator {
namespace {
std::string jointList(const std::vector<int>& joints) {
  std::string s = "[";
  for (std::size_t i = 0; i < joints.size(); ++i) s += (i ? ", " : "") + std::to_string(joints[i]);
  return s + "]";
}
}  // namespace

struct DiffusionPolicy::Impl {
  std::string folder;
  CheckpointInfo info;
  PolicyNetwork network{nullptr};
  std::unique_ptr<BatchNormalizer> normalizer;
  ObservationOptions observation;
  torch::Device device{torch::kCPU};
  at::Generator generator;
};

DiffusionPolicy::DiffusionPolicy() : impl_(std::make_unique<Impl>()) {}
DiffusionPolicy::~DiffusionPolicy() = default;

std::unique_ptr<DiffusionPolicy> DiffusionPolicy::load(const std::string& folder, const PolicyLoadOptions& options) {
  std::unique_ptr<DiffusionPolicy> policy(new DiffusionPolicy());
  Impl& m = *policy->impl_;
  m.folder = folder;
  m.info = readCheckpointInfo(folder);
  if (options.expected_conditioning && *options.expected_conditioning != m.info.conditioning)
    throw ConfigError(folder + ": the checkpoint was trained on " + conditioningName(m.info.conditioning) +
                      " observations, but " + conditioningName(*options.expected_conditioning) +
                      " was asked for (train a policy for that conditioning or change the setting)");
  if (options.expected_joints && *options.expected_joints != m.info.joints)
    throw ConfigError(folder + ": the checkpoint predicts joints " + jointList(m.info.joints) + ", but joints " +
                      jointList(*options.expected_joints) + " were asked for");
  if (options.threads > 0) torch::set_num_threads(options.threads);
  m.device = resolveDevice(options.device);
  PolicyNetworkConfig config = m.info.model;
  if (options.extra_steps >= 0) config.extra_steps = options.extra_steps;
  m.network = PolicyNetwork(config);
  loadCheckpointWeights(folder, m.info, m.network);
  m.network->to(m.device);
  m.network->eval();
  m.normalizer = std::make_unique<BatchNormalizer>(m.info.normalization, m.info.joints.size());
  m.observation.conditioning = m.info.conditioning;
  m.observation.size = m.info.observation_size;
  m.generator = at::make_generator<at::CPUGeneratorImpl>(options.seed);
  return policy;
}

Conditioning DiffusionPolicy::conditioning() const { return impl_->info.conditioning; }
std::vector<int> DiffusionPolicy::joints() const { return impl_->info.joints; }
std::string DiffusionPolicy::kindName() const { return policyKindName(impl_->info.model.kind); }

std::string DiffusionPolicy::description() const {
  std::ostringstream s;
  const CheckpointInfo& i = impl_->info;
  s << kindName() << " policy (" << conditioningName(i.conditioning) << ", " << i.joints.size() << " joints, attention "
    << i.model.attention_dim << "x" << i.model.heads << " heads, " << i.epochs_done << " epochs) from " << impl_->folder;
  return s.str();
}

PolicyPrediction DiffusionPolicy::predict(const PolicyObservation& observation) {
  if (impl_->info.conditioning == Conditioning::kRaw && observation.image.empty())
    throw InputError("this raw-image policy needs a camera frame, the observation has none");
  return predictFromObservation(makeObservation(impl_->observation, observation.image, observation.people));
}

PolicyPrediction DiffusionPolicy::predictFromObservation(const cv::Mat& observation) {
  Impl& m = *impl_;
  const int s = m.info.observation_size;
  if (observation.rows != s || observation.cols != s || observation.type() != CV_8UC3)
    throw InputError("observation must be " + std::to_string(s) + "x" + std::to_string(s) + " 8-bit BGR");
  torch::InferenceMode inference;
  cv::Mat contiguous = observation.isContinuous() ? observation : observation.clone();
  torch::Tensor image = torch::from_blob(contiguous.data, {1, s, s, 3}, torch::kUInt8).to(m.device);
  const int64_t d = m.info.model.action_dim;
  // Noise is drawn on the CPU from the policy's own seeded generator, so runs repeat on any device.
  torch::Tensor initial = torch::randn({1, d}, m.generator).to(m.device);
  torch::Tensor normalized = m.network->predict(PolicyNetworkImpl::prepareImages(image), initial, [&](int) {
    return torch::randn({1, d}, m.generator).to(m.device);
  });
  torch::Tensor pixels = m.normalizer->denormalize(normalized).contiguous();
  PolicyPrediction p;
  p.joints = m.info.joints;
  const Eigen::Index j = static_cast<Eigen::Index>(m.info.joints.size());
  p.dx.resize(1, j);
  p.dy.resize(1, j);
  const float* data = pixels.data_ptr<float>();
  for (Eigen::Index k = 0; k < j; ++k) {
    p.dx(0, k) = data[2 * k];
    p.dy(0, k) = data[2 * k + 1];
  }
  return p;
}

std::unique_ptr<FacilitatorPolicy> loadFacilitatorPolicy(const std::string& folder, const PolicyLoadOptions& options) {
  return DiffusionPolicy::load(folder, options);
}

}  // namespace diffusion_facilitator
