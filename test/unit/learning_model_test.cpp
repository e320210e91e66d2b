// Torch modules: output shapes, the reference size, save/load, and the behaviour that motivates diffusion:
// on a two-mode action distribution diffusion keeps both modes while the MSE baseline collapses to the mean.
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/learning/diffusion/sampler.h"
#include "diffusion_facilitator/learning/model/image_encoder.h"
#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/model/transformer_denoiser.h"

using namespace diffusion_facilitator;

namespace {
// Tiny models gain nothing from threads, and OpenMP's spinning threads slow to a crawl on a loaded 2-core
// machine (measured: 8 s single-threaded vs 265 s with 2 threads at load 6 for the two-mode test).
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);
  return true;
}();
}  // namespace

namespace {
int64_t parameterCount(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

PolicyNetworkConfig tinyConfig(PolicyKind kind, int64_t action_dim) {
  PolicyNetworkConfig c;
  c.kind = kind;
  c.action_dim = action_dim;
  c.encoder.image_size(16).stem_channels(4).channels({8});
  c.embed_dim = 32;
  c.token_dim = 16;
  c.blocks = 2;
  c.heads = 2;
  c.attention_dim = 32;
  c.feedforward_dim = 32;
  return c;
}

// A diffusion network on 5 keypoint features and 6 action entries whose sample is one reverse step from
// the initial noise (T = 1, M = 0), so a test can check a sample by hand.
PolicyNetworkConfig oneStepConfig() {
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, 6);
  c.keypoint_features = 5;
  c.diffusion_steps = 1;
  c.sampler.extra_steps = 0;
  return c;
}
}  // namespace

TEST(LearningModel, ReferenceDenoiserShapesAndSize) {
  torch::NoGradGuard no_grad;
  TransformerDenoiser net(TransformerDenoiserOptions(24, 128));
  // REFERENCE.md: about 18 M parameters, most in the 1024-wide attention projections.
  const int64_t n = parameterCount(*net);
  EXPECT_GT(n, 17'000'000);
  EXPECT_LT(n, 19'000'000);
  net->eval();
  torch::Tensor eps = net->forward(torch::randn({5, 24}), torch::rand({5}), torch::randn({5, 128}));
  EXPECT_EQ(eps.sizes(), (std::vector<int64_t>{5, 24}));
  // A single t for the whole batch is broadcast.
  torch::Tensor token = net->embedObservation(torch::randn({5, 128}));
  EXPECT_EQ(token.sizes(), (std::vector<int64_t>{5, 64}));
  EXPECT_EQ(net->forwardEmbedded(torch::randn({5, 24}), torch::full({1}, 0.5), token).sizes(),
            (std::vector<int64_t>{5, 24}));
  EXPECT_THROW(net->forward(torch::randn({5, 23}), torch::rand({5}), torch::randn({5, 128})), c10::Error);
  EXPECT_THROW(net->forward(torch::randn({5, 24}), torch::rand({5}), torch::randn({5, 127})), c10::Error);
}

TEST(LearningModel, ImageEncoderShapes) {
  torch::NoGradGuard no_grad;
  ImageEncoder enc{ImageEncoderOptions{}};
  enc->eval();
  torch::Tensor f = enc->forward(torch::randn({2, 3, 128, 128}));
  EXPECT_EQ(f.sizes(), (std::vector<int64_t>{2, 128}));
  EXPECT_THROW(enc->forward(torch::randn({2, 3, 64, 64})), c10::Error);
  EXPECT_THROW(enc->forward(torch::randn({2, 1, 128, 128})), c10::Error);
}

TEST(LearningModel, PolicyNetworkConfigFromYamlAndErrors) {
  ConfigNode m = ConfigNode::fromString("kind: mse\nattention_dim: 128\nheads: 8\nencoder_channels: [8, 16]\n");
  PolicyNetworkConfig c = PolicyNetworkConfig::fromConfig(m);
  EXPECT_EQ(c.kind, PolicyKind::kMse);
  EXPECT_EQ(c.attention_dim, 128);
  EXPECT_EQ(c.encoder.channels(), (std::vector<int64_t>{8, 16}));
  // Round trip through the YAML a checkpoint stores.
  PolicyNetworkConfig d = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(c.toYaml()));
  EXPECT_EQ(d.toYaml(), c.toYaml());
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("heads: 7\n")), ConfigError);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("kind: gan\n")), ConfigError);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("atention_dim: 64\n")), ConfigError);
}

TEST(LearningModel, GuidanceSettingsAreCheckedAndRoundTrip) {
  PolicyNetworkConfig c =
      PolicyNetworkConfig::fromConfig(ConfigNode::fromString("condition_dropout: 0.1\nguidance_scale: 2.5\n"));
  EXPECT_TRUE(c.guided());
  EXPECT_EQ(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(c.toYaml())).guidance_scale, 2.5);
  EXPECT_FALSE(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("condition_dropout: 0.1\n")).guided());
  // The null observation's noise must have been learned, by a diffusion model that sees observations.
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("guidance_scale: 2\n")), ConfigError);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(
                   ConfigNode::fromString("condition_dropout: 0.1\nguidance_scale: 2\nblind: true\n")),
               ConfigError);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("kind: mse\ncondition_dropout: 0.1\n")),
               ConfigError);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("condition_dropout: 1.5\n")), ConfigError);
}

TEST(LearningModel, GuidedSamplingCombinesTheObservedAndTheNullCall) {
  // One Diffusion-X step is checked by hand: with T = 1 and M = 0 the sample is the single step from the
  // initial noise, whose noise estimate must be out(null) + w (out(obs) - out(null)).
  PolicyNetworkConfig c = oneStepConfig();
  c.condition_dropout = 0.2;
  c.guidance_scale = 3.0;
  torch::manual_seed(5);
  PolicyNetwork net(c);
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor obs = torch::randn({4, 5}), initial = torch::randn({4, 6});
  const StepNoise no_noise = [](int) -> at::Tensor { throw std::logic_error("T = 1 adds no noise"); };
  const torch::Tensor guided = net->predict(obs, initial, no_noise);
  const torch::Tensor t = torch::full({1}, 1.0);
  const torch::Tensor with_obs = net->denoiser()->forward(initial, t, obs);
  const torch::Tensor with_null = net->denoiser()->forward(initial, t, torch::zeros_like(obs));
  const torch::Tensor eps = with_null + 3.0 * (with_obs - with_null);
  const torch::Tensor expected = ddpmReverseStep(net->schedule(), initial, eps, 1, torch::Tensor());
  EXPECT_LT((guided - expected).abs().max().item<double>(), 1e-5);
  EXPECT_EQ(net->networkCalls(), 2);
  // The same weights unguided (w = 1) make one call: the conditional model itself.
  PolicyNetworkConfig plain = c;
  plain.guidance_scale = 1.0;
  torch::manual_seed(5);
  PolicyNetwork same(plain);
  same->eval();
  const torch::Tensor conditional = ddpmReverseStep(net->schedule(), initial, with_obs, 1, torch::Tensor());
  EXPECT_LT((same->predict(obs, initial, no_noise) - conditional).abs().max().item<double>(), 1e-5);
  EXPECT_EQ(same->networkCalls(), 1);
}

TEST(LearningModel, MeanResidualIsCheckedAndRoundTrips) {
  const PolicyNetworkConfig c = PolicyNetworkConfig::fromConfig(ConfigNode::fromString("mean_residual: true\n"));
  EXPECT_TRUE(c.mean_residual);
  EXPECT_TRUE(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(c.toYaml())).mean_residual);
  EXPECT_FALSE(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("kind: diffusion\n")).mean_residual);
  // An MSE model is the mean already.
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("kind: mse\nmean_residual: true\n")),
               ConfigError);
}

TEST(LearningModel, MeanResidualOfTheHeadLeavesTheOtherJointsToTheDiffusion) {
  ObservationSpec spec;
  spec.joints = {0, 4};  // the nose (head), the right wrist (arm)
  spec.horizon = 2;
  spec.execute_steps = 1;
  PolicyNetworkConfig c =
      PolicyNetworkConfig::fromConfig(ConfigNode::fromString("mean_residual: true\nmean_residual_joints: head\n"));
  c.attention_dim = c.feedforward_dim = 32;
  c.heads = 2;
  c.configureFor(spec);
  // The chunk is [H, J, 2]: each step's nose x, y, then its wrist x, y.
  EXPECT_EQ(c.mean_entries, (std::vector<float>{1, 1, 0, 0, 1, 1, 0, 0}));
  EXPECT_EQ(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(c.toYaml())).mean_residual_joints, "head");
  torch::manual_seed(3);
  PolicyNetwork net(c);
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor mean =
      net->conditionalMean(net->denoiser()->embedObservation(torch::randn({3, c.keypoint_features})));
  EXPECT_EQ(mean.index_select(1, torch::tensor({2, 3, 6, 7})).abs().max().item<double>(), 0.0);
  EXPECT_GT(mean.index_select(1, torch::tensor({0, 1, 4, 5})).abs().max().item<double>(), 0.0);
  // A spec without a head joint, and the joints without the mean, are errors.
  spec.joints = {4, 7};
  EXPECT_THROW(c.configureFor(spec), ConfigError);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("mean_residual_joints: head\n")), ConfigError);
}

TEST(LearningModel, MeanResidualAddsTheMeanHeadsOutputToTheSampledResidual) {
  // With T = 1 and M = 0 the sample is one reverse step from the initial noise, checked by hand: that step
  // on the residual plus the mean head's output on the observation token.
  PolicyNetworkConfig c = oneStepConfig();
  c.mean_residual = true;
  torch::manual_seed(5);
  PolicyNetwork net(c);
  net->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor obs = torch::randn({4, 5}), initial = torch::randn({4, 6});
  const StepNoise no_noise = [](int) -> at::Tensor { throw std::logic_error("T = 1 adds no noise"); };
  const torch::Tensor eps = net->denoiser()->forward(initial, torch::full({1}, 1.0), obs);
  const torch::Tensor mean = net->meanHead()->forward(net->denoiser()->embedObservation(obs));
  const torch::Tensor expected = ddpmReverseStep(net->schedule(), initial, eps, 1, torch::Tensor()) + mean;
  EXPECT_LT((net->predict(obs, initial, no_noise) - expected).abs().max().item<double>(), 1e-5);
  EXPECT_EQ(net->networkCalls(), 1);

  // mean_scale: the same weights, the mean added back times the factor (0: the residual alone).
  for (double scale : {0.0, 0.25}) {
    PolicyNetworkConfig scaled = c;
    scaled.mean_scale = scale;
    PolicyNetwork copy(scaled);
    copy->eval();
    const auto from = net->named_parameters(), to = copy->named_parameters();
    for (const auto& p : from) to[p.key()].copy_(p.value());
    const torch::Tensor expected_scaled =
        ddpmReverseStep(net->schedule(), initial, eps, 1, torch::Tensor()) + scale * mean;
    EXPECT_LT((copy->predict(obs, initial, no_noise) - expected_scaled).abs().max().item<double>(), 1e-5)
        << "mean_scale " << scale;
  }
}

TEST(LearningModel, MeanResidualLearnsTheConditionalMeanAndTheSpreadAroundIt) {
  // The action is the observation's sign times (1, 1) plus noise of std 0.3 on each entry. The regressed
  // mean must find the sign and the samples the spread: the mean alone would have std 0, the marginal's
  // std is about 1.04.
  const int64_t dim = 2, features = 3;
  torch::manual_seed(11);
  auto draw = [&](int64_t n) {
    torch::Tensor obs = torch::randn({n, features});
    torch::Tensor sign = obs.select(1, 0).sign().unsqueeze(1);
    return std::make_pair(obs, (sign + 0.3 * torch::randn({n, dim})).contiguous());
  };
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, dim);
  c.keypoint_features = features;
  c.mean_residual = true;
  c.schedule = "squared_cosine";
  c.sampler.clip_sample = 3.0;
  PolicyNetwork net(c);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(3e-3));
  net->train();
  for (int step = 0; step < 600; ++step) {
    const auto [obs, actions] = draw(64);
    opt.zero_grad();
    net->loss(obs, actions, torch::ones({64, dim})).backward();
    opt.step();
  }
  net->eval();
  torch::NoGradGuard no_grad;
  const int64_t n = 400;
  torch::Tensor obs = torch::randn({n, features});
  obs.select(1, 0).copy_(torch::cat({torch::full({n / 2}, 1.0), torch::full({n / 2}, -1.0)}));
  const torch::Tensor mean = net->conditionalMean(net->denoiser()->embedObservation(net->encode(obs)));
  EXPECT_NEAR(mean.slice(0, 0, n / 2).mean().item<double>(), 1.0, 0.2);
  EXPECT_NEAR(mean.slice(0, n / 2, n).mean().item<double>(), -1.0, 0.2);
  const torch::Tensor a = net->predict(obs, torch::randn({n, dim}), [&](int) { return torch::randn({n, dim}); });
  for (const auto& [from, sign] : {std::pair<int64_t, double>{0, 1.0}, {n / 2, -1.0}}) {
    const torch::Tensor half = a.slice(0, from, from + n / 2);
    EXPECT_NEAR(half.mean().item<double>(), sign, 0.2) << "sign " << sign;
    const double spread = half.std().item<double>();
    EXPECT_GT(spread, 0.15) << "the samples collapsed onto the mean";
    EXPECT_LT(spread, 0.5) << "the samples ignore the observation";
  }
}

TEST(LearningModel, MeanRowsKeepTheMeanHeadsLossToTheRowsMarked) {
  // training.mean_loss_rows lagged passes the lagged rows as mean_rows: the mean head learns from them only,
  // the diffusion from every row.
  const int64_t dim = 4, features = 3, batch = 8;
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, dim);
  c.keypoint_features = features;
  c.mean_residual = true;
  PolicyNetwork net(c);
  net->train();
  const torch::Tensor obs = torch::randn({batch, features}), actions = torch::randn({batch, dim});
  const torch::Tensor mask = torch::ones({batch, dim});
  auto meanHeadGradient = [&](const torch::Tensor& mean_rows) {
    net->zero_grad();
    torch::manual_seed(5);
    const torch::Tensor loss = net->loss(obs, actions, mask, {}, {}, mean_rows);
    loss.backward();
    double sum = 0.0;
    for (const auto& p : net->meanHead()->parameters()) sum += p.grad().abs().sum().item<double>();
    return std::make_pair(loss.item<double>(), sum);
  };
  const auto every = meanHeadGradient({});
  EXPECT_GT(every.second, 0.0);
  const auto all_marked = meanHeadGradient(torch::ones({batch}));
  EXPECT_DOUBLE_EQ(all_marked.first, every.first);
  EXPECT_DOUBLE_EQ(all_marked.second, every.second);
  // No row marked: the mean head gets no gradient, though the loss still trains the denoiser.
  EXPECT_EQ(meanHeadGradient(torch::zeros({batch})).second, 0.0);
  // Some rows marked: the mean head's loss is that of those rows alone.
  const torch::Tensor first_half = torch::cat({torch::ones({batch / 2}), torch::zeros({batch / 2})});
  const double half_gradient = meanHeadGradient(first_half).second;
  EXPECT_GT(half_gradient, 0.0);
  EXPECT_NE(half_gradient, every.second);
  EXPECT_THROW(net->loss(obs, actions, mask, {}, {}, torch::ones({batch + 1})), c10::Error);
}

namespace {
// After one loss on a seeded network: the gradients of every parameter outside the mean head, and the sum of
// the mean head's. mean_rows all 0 leaves the mean's loss out.
struct MeanGradients {
  std::vector<torch::Tensor> shared;
  double mean_head = 0.0;
};
MeanGradients meanGradients(const PolicyNetworkConfig& config, const torch::Tensor& obs, const torch::Tensor& actions,
                            const torch::Tensor& mean_rows) {
  torch::manual_seed(3);
  PolicyNetwork net(config);
  net->train();
  torch::manual_seed(5);
  net->loss(obs, actions, torch::ones_like(actions), {}, {}, mean_rows).backward();
  MeanGradients g;
  for (const auto& p : net->named_parameters()) {
    if (!p.value().grad().defined()) continue;
    if (p.key().rfind("mean_head", 0) == 0)
      g.mean_head += p.value().grad().abs().sum().item<double>();
    else
      g.shared.push_back(p.value().grad().clone());
  }
  return g;
}

// Whether every shared gradient equals the reference's (the same parameters in the same order).
bool sameSharedGradients(const MeanGradients& a, const MeanGradients& reference) {
  EXPECT_EQ(a.shared.size(), reference.shared.size());
  if (a.shared.size() != reference.shared.size()) return false;
  for (std::size_t i = 0; i < a.shared.size(); ++i)
    if (!torch::allclose(a.shared[i], reference.shared[i], 1e-5, 1e-7)) return false;
  return true;
}

PolicyNetworkConfig meanConfigFromYaml(const std::string& yaml) {
  return PolicyNetworkConfig::fromConfig(ConfigNode::fromString(yaml));
}
}  // namespace

TEST(LearningModel, MeanDetachedKeepsTheMeansLossOutOfTheSharedEmbedding) {
  // model.mean_detached: the mean head reads the observation token without its gradient, so every parameter
  // but the mean head's gets the gradient it would get were the mean's loss left out (mean_rows all 0).
  const int64_t dim = 4, features = 3, batch = 8;
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, dim);
  c.keypoint_features = features;
  c.mean_residual = true;
  const torch::Tensor obs = torch::randn({batch, features}), actions = torch::randn({batch, dim});
  const MeanGradients without_mean_loss = meanGradients(c, obs, actions, torch::zeros({batch}));
  const MeanGradients attached = meanGradients(c, obs, actions, {});
  c.mean_detached = true;
  const MeanGradients detached = meanGradients(c, obs, actions, {});
  EXPECT_TRUE(sameSharedGradients(detached, without_mean_loss));
  EXPECT_FALSE(sameSharedGradients(attached, without_mean_loss))
      << "the mean's loss should reach the shared embedding when not detached";
  EXPECT_GT(detached.mean_head, 0.0) << "the detached mean head must still learn";
  // The key round-trips and needs the mean.
  EXPECT_TRUE(
      meanConfigFromYaml(meanConfigFromYaml("mean_residual: true\nmean_detached: true\n").toYaml()).mean_detached);
  EXPECT_THROW(meanConfigFromYaml("mean_detached: true\n"), ConfigError);
}

TEST(LearningModel, MeanOnTheFeaturesHasItsOwnEncoderAndLeavesTheSharedEmbeddingAlone) {
  // model.mean_input features: the mean head reads the observation features through its own hidden layers.
  // Its loss reaches no parameter outside the head (an image encoder's included), and the mean it gives
  // depends on the features, not on the denoiser's token.
  const int64_t dim = 4, features = 3, batch = 8;
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, dim);
  c.keypoint_features = features;
  c.mean_residual = true;
  c.mean_input = "features";
  const torch::Tensor obs = torch::randn({batch, features}), actions = torch::randn({batch, dim});
  const MeanGradients own = meanGradients(c, obs, actions, {});
  EXPECT_TRUE(sameSharedGradients(own, meanGradients(c, obs, actions, torch::zeros({batch}))));
  EXPECT_GT(own.mean_head, 0.0) << "the mean head must learn";
  {
    PolicyNetwork net(c);
    net->eval();
    ASSERT_EQ(net->meanHead()->size(), 5u);  // Linear, GELU, Linear, GELU, Linear
    torch::NoGradGuard no_grad;
    const torch::Tensor mean = net->conditionalMean(net->encode(obs));
    EXPECT_EQ(mean.sizes(), (std::vector<int64_t>{batch, dim}));
    // The denoiser's observation embedding does not enter it.
    for (auto& p : net->denoiser()->named_parameters())
      if (p.key().rfind("observation_embed", 0) == 0) p.value().add_(1.0);
    EXPECT_TRUE(torch::allclose(net->conditionalMean(net->encode(obs)), mean));
  }
  // With an image encoder, the encoder's gradient is the diffusion's alone too.
  PolicyNetworkConfig image = tinyConfig(PolicyKind::kDiffusion, dim);
  image.mean_residual = true;
  image.mean_input = "features";
  const torch::Tensor images = torch::randn({2, image.encoder.in_channels(), 16, 16});
  const torch::Tensor image_actions = torch::randn({2, dim});
  EXPECT_TRUE(sameSharedGradients(meanGradients(image, images, image_actions, {}),
                                  meanGradients(image, images, image_actions, torch::zeros({2}))));
  // The key round-trips, needs the mean, and is not combined with mean_detached.
  EXPECT_EQ(meanConfigFromYaml(meanConfigFromYaml("mean_residual: true\nmean_input: features\n").toYaml()).mean_input,
            "features");
  EXPECT_EQ(meanConfigFromYaml("mean_residual: true\n").mean_input, "token");
  EXPECT_THROW(meanConfigFromYaml("mean_input: features\n"), ConfigError);
  EXPECT_THROW(meanConfigFromYaml("mean_residual: true\nmean_input: features\nmean_detached: true\n"), ConfigError);
  EXPECT_THROW(meanConfigFromYaml("mean_residual: true\nmean_input: pixels\n"), ConfigError);
}

TEST(LearningModel, MeanDropoutActsWhileTrainingOnly) {
  // model.mean_dropout: the mean head's output varies from call to call in training and not at inference,
  // where it equals the same weights' without dropout.
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, 4);
  c.keypoint_features = 6;
  c.mean_residual = true;
  c.mean_input = "features";
  c.mean_dropout = 0.5;
  torch::manual_seed(7);
  PolicyNetwork net(c);
  PolicyNetworkConfig plain_config = c;
  plain_config.mean_dropout = 0.0;
  PolicyNetwork plain(plain_config);
  {
    torch::NoGradGuard no_grad;
    for (std::size_t i = 0; i < net->parameters().size(); ++i) plain->parameters()[i].copy_(net->parameters()[i]);
  }
  const torch::Tensor obs = torch::randn({5, 6});
  torch::NoGradGuard no_grad;
  net->train();
  EXPECT_FALSE(torch::allclose(net->conditionalMean(net->encode(obs)), net->conditionalMean(net->encode(obs))));
  net->eval();
  plain->eval();
  EXPECT_TRUE(torch::allclose(net->conditionalMean(net->encode(obs)), plain->conditionalMean(plain->encode(obs))));
  EXPECT_DOUBLE_EQ(
      meanConfigFromYaml(meanConfigFromYaml("mean_residual: true\nmean_dropout: 0.3\n").toYaml()).mean_dropout, 0.3);
  EXPECT_THROW(meanConfigFromYaml("mean_dropout: 0.3\n"), ConfigError);
  EXPECT_THROW(meanConfigFromYaml("mean_residual: true\nmean_dropout: 0.95\n"), ConfigError);
}

TEST(LearningModel, ConditionDropoutTrainsSomeRowsOnTheNullObservation) {
  // With every row dropped the loss cannot depend on the observation; with none it does.
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, 6);
  c.keypoint_features = 5;
  const torch::Tensor actions = torch::randn({16, 6}), mask = torch::ones({16, 6});
  auto lossWith = [&](double dropout, const torch::Tensor& obs) {
    c.condition_dropout = dropout;
    torch::manual_seed(7);
    PolicyNetwork net(c);
    net->eval();  // BatchNorm's running statistics, so that the batch's observations do not enter through it
    torch::manual_seed(8);
    return net->loss(obs, actions, mask).item<double>();
  };
  const torch::Tensor a = torch::randn({16, 5}), b = torch::randn({16, 5});
  EXPECT_EQ(lossWith(1.0, a), lossWith(1.0, b));
  EXPECT_NE(lossWith(0.0, a), lossWith(0.0, b));
}

TEST(LearningModel, SaveLoadGivesIdenticalOutputs) {
  torch::manual_seed(3);
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, 6);
  PolicyNetwork a(c);
  // One training step so that BatchNorm running statistics are not the defaults.
  a->train();
  a->loss(torch::randn({8, 3, 16, 16}), torch::randn({8, 6}), torch::ones({8, 6})).backward();
  a->eval();
  const std::string path = (std::filesystem::temp_directory_path() / "df_learning_model_test.pt").string();
  torch::save(a, path);
  torch::manual_seed(99);
  PolicyNetwork b(c);
  torch::load(b, path);
  b->eval();
  std::remove(path.c_str());
  torch::NoGradGuard no_grad;
  torch::Tensor images = torch::randn({3, 3, 16, 16});
  torch::Tensor initial = torch::randn({3, 6});
  torch::Tensor z = torch::randn({3, 6});
  StepNoise noise = [&](int) { return z; };
  torch::Tensor pa = a->predict(images, initial, noise);
  torch::Tensor pb = b->predict(images, initial, noise);
  EXPECT_EQ(pa.sizes(), (std::vector<int64_t>{3, 6}));
  EXPECT_TRUE(torch::equal(pa, pb));
}

TEST(LearningModel, StandardizedMotionInputsAreTheNewestFrameAndItsMotionStandardised) {
  // Keypoints conditioning, history 3 of 2 features a frame (newest first): [f0, f0 - f1, f1 - f2], then
  // (x - mean) / std with the statistics the trainer sets.
  PolicyNetworkConfig c = tinyConfig(PolicyKind::kDiffusion, 6);
  c.keypoint_features = 6;
  c.keypoint_history = 3;
  c.keypoint_inputs = "standardized_motion";
  PolicyNetwork net(c);
  ASSERT_TRUE(net->standardizesInputs());
  const torch::Tensor x = torch::tensor({1.0F, 2.0F, 0.5F, 1.0F, 0.0F, 4.0F}).reshape({1, 6});
  const torch::Tensor motion = net->keypointMotion(x);
  EXPECT_TRUE(torch::allclose(motion, torch::tensor({1.0F, 2.0F, 0.5F, 1.0F, 0.5F, -3.0F}).reshape({1, 6}))) << motion;
  // Before statistics are set, mean 0 and std 1: the inputs are the motion itself.
  EXPECT_TRUE(torch::allclose(net->encode(x), motion));
  const torch::Tensor mean = torch::tensor({1.0F, 0.0F, 0.0F, 0.0F, 0.5F, 0.0F});
  // A std below 1e-6 (a feature that never changes) becomes 1, so that the entry is only centred.
  const torch::Tensor spread = torch::tensor({2.0F, 4.0F, 0.5F, 1e-9F, 1.0F, 3.0F});
  net->setInputStatistics(mean, spread);
  const torch::Tensor expected = torch::tensor({0.0F, 0.5F, 1.0F, 1.0F, 0.0F, -1.0F}).reshape({1, 6});
  EXPECT_TRUE(torch::allclose(net->encode(x), expected)) << net->encode(x);
  EXPECT_THROW(net->setInputStatistics(mean.slice(0, 0, 5), spread.slice(0, 0, 5)), InputError);
  torch::Tensor not_finite = spread.clone();
  not_finite[0] = NAN;
  EXPECT_THROW(net->setInputStatistics(mean, not_finite), InputError);
  // The statistics are buffers: they are saved and loaded with the weights.
  const std::string path = (std::filesystem::temp_directory_path() / "df_learning_model_inputs_test.pt").string();
  torch::save(net, path);
  PolicyNetwork loaded(c);
  torch::load(loaded, path);
  std::remove(path.c_str());
  EXPECT_TRUE(torch::allclose(loaded->encode(x), expected));
  // raw (the default, and every checkpoint made before the option): no statistics, the features as given.
  c.keypoint_inputs = "raw";
  PolicyNetwork raw(c);
  EXPECT_FALSE(raw->standardizesInputs());
  EXPECT_TRUE(torch::equal(raw->encode(x), x));
  EXPECT_THROW(raw->setInputStatistics(mean, spread), ConfigError);
  EXPECT_EQ(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("{}")).keypoint_inputs, "raw");
  EXPECT_EQ(
      PolicyNetworkConfig::fromConfig(ConfigNode::fromString("keypoint_inputs: standardized_motion\n")).keypoint_inputs,
      "standardized_motion");
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("keypoint_inputs: whitened\n")), ConfigError);
}

TEST(LearningModel, DiffusionKeepsTwoModesMseCollapsesToMean) {
  // The observation (random pixels) says nothing about the action, which is +(1, 1) or -(1, 1) with equal
  // probability. (Random rather than constant images: a constant image has zero variance in BatchNorm.)
  const int64_t dim = 2;
  auto draw = [&](int64_t n) {
    torch::Tensor sign = torch::randint(0, 2, {n, 1}).to(torch::kFloat32) * 2 - 1;
    return sign.expand({n, dim}).contiguous();
  };
  auto train = [&](PolicyKind kind) {
    torch::manual_seed(7);
    PolicyNetwork net(tinyConfig(kind, dim));
    torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(3e-3));
    net->train();
    const int64_t batch = 64;
    for (int step = 0; step < 400; ++step) {
      opt.zero_grad();
      torch::Tensor loss = net->loss(torch::rand({batch, 3, 16, 16}) * 2 - 1, draw(batch), torch::ones({batch, dim}));
      loss.backward();
      opt.step();
    }
    net->eval();
    return net;
  };
  const int64_t n = 200;
  PolicyNetwork diffusion = train(PolicyKind::kDiffusion);
  PolicyNetwork mse = train(PolicyKind::kMse);
  torch::NoGradGuard no_grad;
  torch::Tensor batch_images = torch::rand({n, 3, 16, 16}) * 2 - 1;
  torch::Tensor a = diffusion->predict(batch_images, torch::randn({n, dim}), [&](int) {
    return torch::randn({n, dim});
  });
  torch::Tensor first = a.select(1, 0);
  const double near_plus = (first - 1).abs().lt(0.35).to(torch::kFloat32).mean().item<double>();
  const double near_minus = (first + 1).abs().lt(0.35).to(torch::kFloat32).mean().item<double>();
  EXPECT_GT(near_plus, 0.25) << "diffusion lost the +1 mode";
  EXPECT_GT(near_minus, 0.25) << "diffusion lost the -1 mode";
  EXPECT_GT(near_plus + near_minus, 0.8) << "diffusion samples fall between the modes";

  torch::Tensor m = mse->predict(batch_images, torch::Tensor(), StepNoise());
  EXPECT_LT(m.abs().max().item<double>(), 0.3) << "the MSE baseline should predict the mean, 0";
}
