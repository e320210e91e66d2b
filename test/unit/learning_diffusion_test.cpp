// Noise schedule and Diffusion-X sampler against numbers computed by hand (and, for the long loops, by an
// independent scalar re-implementation in Python whose results are pasted here).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/learning/diffusion/noise_schedule.h"
#include "diffusion_facilitator/core/learning/diffusion/sampler.h"

using namespace diffusion_facilitator;

namespace {
// Tiny models gain nothing from threads, and OpenMP's spinning threads slow to a crawl on a loaded 2-core
// machine (measured: 8 s single-threaded vs 265 s with 2 threads at load 6 for the two-mode test).
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);
  return true;
}();
}  // namespace

TEST(NoiseSchedule, LinearBetaEndpointsAndAlphaBar) {
  const NoiseSchedule s = NoiseSchedule::linear(50, 1e-4, 0.02);
  EXPECT_EQ(s.steps(), 50);
  EXPECT_DOUBLE_EQ(s.beta(1), 1e-4);
  EXPECT_NEAR(s.beta(50), 0.02, 1e-15);
  // beta_2 = 1e-4 + (0.02 - 1e-4) / 49
  EXPECT_NEAR(s.beta(2), 1e-4 + 0.0199 / 49.0, 1e-15);
  EXPECT_NEAR(s.alphaBar(1), 0.9999, 1e-15);
  EXPECT_NEAR(s.alphaBar(2), 0.9999 * (1.0 - 0.0005061224489795918), 1e-15);
  EXPECT_NEAR(s.alphaBar(10), 0.98088412930003, 1e-12);
  EXPECT_NEAR(s.alphaBar(25), 0.8827129294402376, 1e-12);
  EXPECT_NEAR(s.alphaBar(50), 0.602951597329715, 1e-12);  // the "about 0.603" of REFERENCE.md
  EXPECT_NEAR(s.sigma(50), std::sqrt(0.02), 1e-15);
  // beta_1 / sqrt(1 - alphabar_1) = 1e-4 / sqrt(1e-4) = 0.01
  EXPECT_NEAR(s.epsilonCoefficient(1), 0.01, 1e-12);
}

TEST(NoiseSchedule, RejectsBadSettingsAndSteps) {
  EXPECT_THROW(NoiseSchedule::linear(0), ConfigError);
  EXPECT_THROW(NoiseSchedule::linear(50, 0.02, 1e-4), ConfigError);
  EXPECT_THROW(NoiseSchedule::linear(50, 0.0, 0.02), ConfigError);
  const NoiseSchedule s = NoiseSchedule::linear();
  EXPECT_THROW(s.beta(0), InputError);
  EXPECT_THROW(s.alphaBar(51), InputError);
}

TEST(Sampler, ReverseStepAtOneByHand) {
  const NoiseSchedule s = NoiseSchedule::linear();
  // (1 - 0.01 * 0.5) / sqrt(0.9999); no noise at t = 1.
  at::Tensor a = ddpmReverseStep(s, torch::ones({1, 1}), torch::full({1, 1}, 0.5), 1, at::Tensor());
  EXPECT_NEAR(a.item<float>(), 0.995 / std::sqrt(0.9999), 1e-6);
  // At t = 2 the noise term sigma_2 * z is added.
  const double c = s.epsilonCoefficient(2);
  at::Tensor b = ddpmReverseStep(s, torch::ones({1, 1}), torch::full({1, 1}, 0.5), 2, torch::full({1, 1}, 0.1));
  EXPECT_NEAR(b.item<float>(), (1.0 - c * 0.5) / std::sqrt(s.alpha(2)) + std::sqrt(s.beta(2)) * 0.1, 1e-6);
  EXPECT_THROW(ddpmReverseStep(s, torch::ones({1, 2}), torch::ones({1, 3}), 1, at::Tensor()), InputError);
  EXPECT_THROW(ddpmReverseStep(s, torch::ones({1, 2}), torch::ones({1, 2}), 5, at::Tensor()), InputError);
}

TEST(Sampler, DiffusionXLoopWithDummyDenoiserAndFixedNoise) {
  const NoiseSchedule s = NoiseSchedule::linear();
  std::vector<int> taus;
  std::vector<int> noise_steps;
  Denoiser denoiser = [&](const at::Tensor& a, int t) {
    taus.push_back(t);
    return 0.5 * a;
  };
  StepNoise noise = [&](int t) {
    noise_steps.push_back(t);
    return torch::full({2, 1}, 0.1);
  };
  at::Tensor initial = torch::tensor({1.0f, -2.0f}).reshape({2, 1});
  DiffusionXOptions opts;
  opts.extra_steps = 2;
  at::Tensor a = sampleDiffusionX(s, denoiser, initial, noise, opts);
  // T + M calls: 50, 49, ..., 1, then 1 twice more; noise drawn for steps 50..2 only.
  ASSERT_EQ(taus.size(), 52u);
  EXPECT_EQ(taus.front(), 50);
  EXPECT_EQ(taus[49], 1);
  EXPECT_EQ(taus[50], 1);
  EXPECT_EQ(taus[51], 1);
  ASSERT_EQ(noise_steps.size(), 49u);
  EXPECT_EQ(noise_steps.back(), 2);
  EXPECT_NEAR(a[0][0].item<float>(), 0.9737850531527723, 1e-5);

  // Plain DDPM (M = 0) of the second sample alone.
  opts.extra_steps = 0;
  StepNoise noise1 = [](int) { return torch::full({1, 1}, 0.1); };
  at::Tensor b = sampleDiffusionX(s, denoiser, torch::full({1, 1}, -2.0), noise1, opts);
  EXPECT_NEAR(b.item<float>(), -0.9124742401132571, 1e-5);
}

TEST(Sampler, AddNoiseUsesAlphaBarOfEachRow) {
  const NoiseSchedule s = NoiseSchedule::linear();
  at::Tensor a0 = torch::ones({2, 3});
  at::Tensor eps = torch::full({2, 3}, 2.0);
  at::Tensor t = torch::tensor({1, 50}, torch::kLong);
  at::Tensor x = addNoise(s, a0, eps, t);
  EXPECT_NEAR(x[0][0].item<float>(), std::sqrt(0.9999) + 2.0 * std::sqrt(1e-4), 1e-6);
  EXPECT_NEAR(x[1][2].item<float>(), std::sqrt(0.602951597329715) + 2.0 * std::sqrt(1 - 0.602951597329715), 1e-6);
  EXPECT_THROW(sampleDiffusionX(s, [](const at::Tensor& a, int) { return a; }, torch::ones({3}),
                                [](int) { return torch::zeros({3}); }),
               InputError);
}
