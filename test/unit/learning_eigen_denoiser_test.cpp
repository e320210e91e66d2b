// The Eigen inference path against the libtorch network it was built from: on the same observation and
// the same noise, predict() and single denoiser calls agree within 1e-4 (largest absolute difference) for
// the compact and a reference-width denoiser, keypoints and image conditionings, diffusion and MSE policies,
// each sampler and option. Networks are randomly initialised, their BatchNorm running statistics and affine
// parameters perturbed so that folding them is exercised, then put in eval mode.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/learning/model/eigen_denoiser.h"
#include "diffusion_facilitator/learning/model/policy_network.h"

using namespace diffusion_facilitator;
using RowMatrix = EigenDenoiser::RowMatrix;

namespace {
// As in learning_model_test: small models gain nothing from threads on a loaded 2-core machine.
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);
  return true;
}();

constexpr double kTolerance = 1e-4;

enum class Size { kCompact, kReferenceWidth };

ObservationSpec specFor(Conditioning conditioning, int horizon = 30) {
  ObservationSpec s;  // the defaults: history 2, 12 joints
  s.conditioning = conditioning;
  s.horizon = horizon;
  s.execute_steps = std::min(s.execute_steps, horizon);
  return s;
}

// Compact: the benchmark's size meant for a CPU. Reference width: Pearce et al.'s attention (1024 x 16 heads,
// feed-forward 256), with a shorter chunk in the tests that use it, so libtorch's side stays quick.
PolicyNetworkConfig configFor(const ObservationSpec& spec, Size size, PolicyKind kind = PolicyKind::kDiffusion) {
  PolicyNetworkConfig c;
  c.kind = kind;
  c.encoder.stem_channels(16).channels({16, 32, 64}).pooling(ImagePooling::kFlatten);
  if (size == Size::kCompact) {
    c.attention_dim = 128;
    c.heads = 4;
    c.feedforward_dim = 128;
  }
  c.configureFor(spec);
  return c;
}

// Eval-mode BatchNorm with the defaults (mean 0, variance 1, scale 1, shift 0) is almost the identity, which
// would hide a folding mistake; these values are not.
template <class Norm>
void perturb(Norm& bn) {
  bn.running_mean.copy_(0.3 * torch::randn_like(bn.running_mean));
  bn.running_var.copy_(0.5 + torch::rand_like(bn.running_var));
  bn.weight.copy_(1.0 + 0.2 * torch::randn_like(bn.weight));
  bn.bias.copy_(0.1 * torch::randn_like(bn.bias));
}

void perturbBatchNorms(torch::nn::Module& net) {
  torch::NoGradGuard no_grad;
  for (const auto& m : net.modules()) {
    if (auto* bn = m->as<torch::nn::BatchNorm1dImpl>()) perturb(*bn);
    if (auto* bn = m->as<torch::nn::BatchNorm2dImpl>()) perturb(*bn);
  }
}

PolicyNetwork makeNetwork(const PolicyNetworkConfig& c, uint64_t seed) {
  torch::manual_seed(seed);
  PolicyNetwork net(c);
  perturbBatchNorms(*net);
  net->eval();
  return net;
}

RowMatrix toEigen(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
  return Eigen::Map<const RowMatrix>(c.data_ptr<float>(), c.size(0), c.size(1));
}

double maxAbsDiff(const torch::Tensor& expected, const RowMatrix& actual) {
  EXPECT_EQ(expected.size(0), actual.rows());
  EXPECT_EQ(expected.size(1), actual.cols());
  if (expected.size(0) != actual.rows() || expected.size(1) != actual.cols()) return 1e30;
  return (toEigen(expected) - actual).cwiseAbs().maxCoeff();
}

// The stored-form observation prepared as the network takes it: keypoint features or images in [-1, 1].
torch::Tensor observationFor(const ObservationSpec& spec, int64_t batch) {
  if (spec.conditioning == Conditioning::kKeypoints) return torch::randn({batch, keypointFeatureDim(spec)});
  return PolicyNetworkImpl::prepareImages(
      torch::randint(0, 256, {batch, spec.history, spec.image_size, spec.image_size, 3}, torch::kUInt8));
}

// Noise drawn once, served to both samplers; each records the steps it asked for.
struct SharedNoise {
  SharedNoise(int64_t batch, int64_t dim, int steps) : initial(torch::randn({batch, dim})) {
    for (int t = 1; t <= steps; ++t) z[t] = torch::randn({batch, dim});
  }
  StepNoise torchNoise() {
    return [this](int t) {
      torch_calls.push_back(t);
      return z.at(t);
    };
  }
  EigenDenoiser::StepNoise eigenNoise() {
    return [this](int t) {
      eigen_calls.push_back(t);
      return toEigen(z.at(t));
    };
  }
  torch::Tensor initial;
  std::map<int, torch::Tensor> z;
  std::vector<int> torch_calls, eigen_calls;
};

// predict() on both paths from the same observation and noise; returns the largest absolute difference.
double comparePredict(PolicyNetwork& net, const ObservationSpec& spec, int64_t batch, const std::string& label) {
  torch::NoGradGuard no_grad;
  const EigenDenoiser eigen(*net);
  const torch::Tensor obs = observationFor(spec, batch);
  SharedNoise noise(batch, net->config().action_dim, net->schedule().steps());
  const torch::Tensor expected = net->predict(obs, noise.initial, noise.torchNoise());
  // For images the CNN stays in libtorch, once per decision; the keypoint vector is its own feature.
  const RowMatrix actual = eigen.predict(toEigen(net->encode(obs)), toEigen(noise.initial), noise.eigenNoise());
  EXPECT_EQ(noise.eigen_calls, noise.torch_calls) << label << ": the step noise was asked for differently";
  EXPECT_EQ(eigen.networkCalls(), net->networkCalls()) << label;
  const double diff = maxAbsDiff(expected, actual);
  std::printf("[ eigen    ] %-44s predict  max |diff| %.3g  (|a| max %.3g, %d calls)\n", label.c_str(), diff,
              expected.abs().max().item<double>(), eigen.networkCalls());
  return diff;
}

// One denoiser call at step t on both paths; returns the largest absolute difference.
double compareCall(PolicyNetwork& net, const ObservationSpec& spec, int64_t batch, int t, const std::string& label) {
  torch::NoGradGuard no_grad;
  const EigenDenoiser eigen(*net);
  const torch::Tensor features = net->encode(observationFor(spec, batch));
  const torch::Tensor noisy = torch::randn({batch, net->config().action_dim});
  const double T = net->schedule().steps();
  const torch::Tensor expected = net->denoiser()->forward(noisy, torch::full({1}, t / T), features);
  const RowMatrix actual = eigen.denoise(toEigen(noisy), t, eigen.embedObservation(toEigen(features)));
  const double diff = maxAbsDiff(expected, actual);
  std::printf("[ eigen    ] %-44s call t=%-3d max |diff| %.3g  (|out| max %.3g)\n", label.c_str(), t, diff,
              expected.abs().max().item<double>());
  return diff;
}

}  // namespace

TEST(EigenDenoiser, CompactKeypointsDiffusionXAgreesWithLibtorch) {
  const ObservationSpec spec = specFor(Conditioning::kKeypoints);
  PolicyNetwork net = makeNetwork(configFor(spec, Size::kCompact), 1);
  for (int t : {0, 1, 25, 50}) EXPECT_LT(compareCall(net, spec, 4, t, "compact keypoints"), kTolerance);
  EXPECT_LT(comparePredict(net, spec, 1, "compact keypoints diffusion_x B=1"), kTolerance);
  EXPECT_LT(comparePredict(net, spec, 4, "compact keypoints diffusion_x B=4"), kTolerance);
}

TEST(EigenDenoiser, ReferenceWidthKeypointsAgreesWithLibtorch) {
  const ObservationSpec spec = specFor(Conditioning::kKeypoints, /*horizon=*/6);
  PolicyNetwork net = makeNetwork(configFor(spec, Size::kReferenceWidth), 2);
  for (int t : {1, 50}) EXPECT_LT(compareCall(net, spec, 2, t, "reference width H=6 keypoints"), kTolerance);
  EXPECT_LT(comparePredict(net, spec, 2, "reference width H=6 keypoints diffusion_x"), kTolerance);
}

TEST(EigenDenoiser, SingleActionTokenAgreesWithLibtorch) {
  // H = 1: Pearce et al.'s three tokens [timestep, action, observation].
  const ObservationSpec spec = specFor(Conditioning::kKeypoints, /*horizon=*/1);
  PolicyNetwork net = makeNetwork(configFor(spec, Size::kReferenceWidth), 3);
  EXPECT_LT(compareCall(net, spec, 3, 17, "reference width H=1 keypoints"), kTolerance);
  EXPECT_LT(comparePredict(net, spec, 3, "reference width H=1 keypoints diffusion_x"), kTolerance);
}

TEST(EigenDenoiser, ImageConditioningAgreesWithLibtorch) {
  for (Conditioning conditioning : {Conditioning::kPlotted, Conditioning::kRaw}) {
    const ObservationSpec spec = specFor(conditioning);
    PolicyNetwork net = makeNetwork(configFor(spec, Size::kCompact), conditioning == Conditioning::kRaw ? 14 : 4);
    const std::string label = "compact " + conditioningName(conditioning);
    EXPECT_LT(compareCall(net, spec, 2, 30, label), kTolerance);
    EXPECT_LT(comparePredict(net, spec, 2, label + " diffusion_x"), kTolerance);
  }
}

TEST(EigenDenoiser, MsePoliciesAgreeWithLibtorch) {
  const ObservationSpec keypoints = specFor(Conditioning::kKeypoints);
  PolicyNetwork compact = makeNetwork(configFor(keypoints, Size::kCompact, PolicyKind::kMse), 5);
  EXPECT_LT(comparePredict(compact, keypoints, 4, "compact keypoints mse"), kTolerance);
  const ObservationSpec plotted = specFor(Conditioning::kPlotted);
  PolicyNetwork image = makeNetwork(configFor(plotted, Size::kCompact, PolicyKind::kMse), 6);
  EXPECT_LT(comparePredict(image, plotted, 2, "compact plotted mse"), kTolerance);
  const ObservationSpec short_chunk = specFor(Conditioning::kKeypoints, /*horizon=*/6);
  PolicyNetwork reference = makeNetwork(configFor(short_chunk, Size::kReferenceWidth, PolicyKind::kMse), 7);
  EXPECT_LT(comparePredict(reference, short_chunk, 2, "reference width H=6 keypoints mse"), kTolerance);
}

TEST(EigenDenoiser, EverySamplerAndOptionAgreesWithLibtorch) {
  const ObservationSpec spec = specFor(Conditioning::kKeypoints, /*horizon=*/8);
  struct Variant {
    std::string label;
    void (*apply)(PolicyNetworkConfig&);
  };
  const std::vector<Variant> variants = {
      {"ddpm", [](PolicyNetworkConfig& c) { c.sampler.kind = SamplerKind::kDdpm; }},
      {"ddim eta 0", [](PolicyNetworkConfig& c) { c.sampler.kind = SamplerKind::kDdim; }},
      {"ddim eta 0.7 S 7 M 3",
       [](PolicyNetworkConfig& c) {
         c.sampler.kind = SamplerKind::kDdim;
         c.sampler.ddim_eta = 0.7;
         c.sampler.ddim_steps = 7;
         c.sampler.extra_steps = 3;
       }},
      {"diffusion_x clip 1", [](PolicyNetworkConfig& c) { c.sampler.clip_sample = 1.0; }},
      {"ddim clip 0.5",
       [](PolicyNetworkConfig& c) {
         c.sampler.kind = SamplerKind::kDdim;
         c.sampler.clip_sample = 0.5;
       }},
      {"ddpm clip 1",
       [](PolicyNetworkConfig& c) {
         c.sampler.kind = SamplerKind::kDdpm;
         c.sampler.clip_sample = 1.0;
       }},
      {"prediction sample", [](PolicyNetworkConfig& c) { c.prediction = "sample"; }},
      // With clipping, as Diffusion Policy samples: unclipped, an untrained network's first step divides its
      // error by sqrt(alpha_T) = sqrt(1 - 0.999), the chunk grows past 1000, and float rounding alone reaches
      // 1e-3 there (measured: 8.5e-4 at |a| 1443, 6e-7 relative).
      {"squared_cosine T 20 clip 1",
       [](PolicyNetworkConfig& c) {
         c.schedule = "squared_cosine";
         c.diffusion_steps = 20;
         c.sampler.clip_sample = 1.0;
       }},
      {"blind", [](PolicyNetworkConfig& c) { c.blind = true; }},
      {"guidance 3 clip 1",
       [](PolicyNetworkConfig& c) {
         c.condition_dropout = 0.1;
         c.guidance_scale = 3.0;
         c.sampler.clip_sample = 1.0;
       }},
      {"mean_residual clip 1",
       [](PolicyNetworkConfig& c) {
         c.mean_residual = true;
         c.sampler.clip_sample = 1.0;
       }},
      {"mean_residual head",
       [](PolicyNetworkConfig& c) {
         c.mean_residual = true;
         c.mean_residual_joints = "head";
         c.configureFor(specFor(Conditioning::kKeypoints, /*horizon=*/8));
       }},
      {"mean_residual head mean_scale 0.5",
       [](PolicyNetworkConfig& c) {
         c.mean_residual = true;
         c.mean_residual_joints = "head";
         c.mean_scale = 0.5;
         c.configureFor(specFor(Conditioning::kKeypoints, /*horizon=*/8));
       }},
      {"mean_input features head mean_scale 0.5",
       [](PolicyNetworkConfig& c) {
         c.mean_residual = true;
         c.mean_residual_joints = "head";
         c.mean_input = "features";
         c.mean_scale = 0.5;
         c.configureFor(specFor(Conditioning::kKeypoints, /*horizon=*/8));
       }},
      {"mean_input features blind",
       [](PolicyNetworkConfig& c) {
         c.mean_residual = true;
         c.mean_input = "features";
         c.blind = true;
       }},
      {"ddim guidance 0.5 prediction sample",
       [](PolicyNetworkConfig& c) {
         c.sampler.kind = SamplerKind::kDdim;
         c.condition_dropout = 0.1;
         c.guidance_scale = 0.5;
         c.prediction = "sample";
       }},
  };
  for (const Variant& v : variants) {
    PolicyNetworkConfig c = configFor(spec, Size::kCompact);
    v.apply(c);
    PolicyNetwork net = makeNetwork(c, 8);
    EXPECT_LT(comparePredict(net, spec, 2, "compact H=8 " + v.label), kTolerance) << v.label;
  }
}

TEST(EigenDenoiser, CopiesTheWeightsOnceSoALaterChangeShows) {
  // A negative control: the comparison detects a real disagreement. After a weight of the libtorch network
  // changes, the Eigen copy made before it no longer agrees; one made after it does again.
  const ObservationSpec spec = specFor(Conditioning::kKeypoints, /*horizon=*/4);
  PolicyNetwork net = makeNetwork(configFor(spec, Size::kCompact), 9);
  torch::NoGradGuard no_grad;
  const EigenDenoiser before(*net);
  for (const auto& p : net->named_parameters())
    if (p.key() == "denoiser.blocks.1.feedforward.2.weight") p.value().add_(0.05 * torch::randn_like(p.value()));
  const torch::Tensor features = observationFor(spec, 2);
  const torch::Tensor noisy = torch::randn({2, net->config().action_dim});
  const torch::Tensor expected = net->denoiser()->forward(noisy, torch::full({1}, 0.5), features);
  const auto call = [&](const EigenDenoiser& e) {
    return e.denoise(toEigen(noisy), 25, e.embedObservation(toEigen(features)));
  };
  EXPECT_GT(maxAbsDiff(expected, call(before)), 1e-2);
  EXPECT_LT(maxAbsDiff(expected, call(EigenDenoiser(*net))), kTolerance);
}

TEST(EigenDenoiser, RejectsWhatItCannotRun) {
  const ObservationSpec spec = specFor(Conditioning::kKeypoints, /*horizon=*/4);
  PolicyNetworkConfig c = configFor(spec, Size::kCompact);
  std::string reason = "unset";
  EXPECT_TRUE(EigenDenoiser::supports(c, &reason));
  EXPECT_EQ(reason, "");
  PolicyNetworkConfig odd = c;
  odd.prediction = "velocity";  // not a value fromConfig accepts; stands for a future option
  EXPECT_FALSE(EigenDenoiser::supports(odd, &reason));
  EXPECT_NE(reason.find("velocity"), std::string::npos) << reason;

  torch::manual_seed(10);
  PolicyNetwork net(c);
  net->train();
  EXPECT_THROW(EigenDenoiser{*net}, ConfigError);  // BatchNorm would use the batch's statistics
  net->eval();
  const EigenDenoiser eigen(*net);
  const int64_t F = eigen.featureDim(), D = eigen.actionDim();
  EXPECT_EQ(F, keypointFeatureDim(spec));
  EXPECT_EQ(D, 4 * 24);
  const auto noise = [&](int) { return RowMatrix::Zero(1, D).eval(); };
  EXPECT_THROW(eigen.embedObservation(RowMatrix::Zero(1, F + 1)), InputError);
  EXPECT_THROW(eigen.predict(RowMatrix::Zero(1, F), RowMatrix::Zero(1, D - 1), noise), InputError);
  EXPECT_THROW(eigen.predict(RowMatrix::Zero(2, F), RowMatrix::Zero(1, D), noise), InputError);
  EXPECT_THROW(eigen.predict(RowMatrix::Zero(1, F), RowMatrix::Zero(1, D),
                             [&](int) { return RowMatrix::Zero(1, D + 1).eval(); }),
               InputError);
  const EigenDenoiser::ObservationTokens tokens = eigen.embedObservation(RowMatrix::Zero(1, F));
  EXPECT_THROW(eigen.denoise(RowMatrix::Zero(1, D), 51, tokens), InputError);
  EXPECT_THROW(eigen.denoise(RowMatrix::Zero(2, D), 1, tokens), InputError);
  EXPECT_EQ(eigen.denoise(RowMatrix::Zero(1, D), 50, tokens).cols(), D);
}
