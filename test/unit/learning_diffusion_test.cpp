// Noise schedules (linear, squared cosine) and samplers (Diffusion-X, DDPM, DDIM) against numbers computed by
// hand (and, for the long loops, by an independent scalar re-implementation in Python whose results are pasted
// here), against each other, and against Gaussian data whose exact denoiser is known.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <ATen/CPUGeneratorImpl.h>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/diffusion/noise_schedule.h"
#include "diffusion_facilitator/learning/diffusion/sampler.h"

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
  EXPECT_THROW(
      sampleDiffusionX(
          s, [](const at::Tensor& a, int) { return a; }, torch::ones({3}), [](int) { return torch::zeros({3}); }),
      InputError);
}

// ---- Squared-cosine schedule ----

TEST(NoiseSchedule, SquaredCosineEndsNearZeroAlphaBar) {
  const NoiseSchedule s = NoiseSchedule::squaredCosine(50);
  EXPECT_EQ(s.name(), "squared_cosine");
  EXPECT_EQ(NoiseSchedule::linear().name(), "linear");
  EXPECT_EQ(s.steps(), 50);
  // Values from an independent scalar Python computation of the same formula.
  EXPECT_NEAR(s.alphaBar(1), 0.9982524864661346, 1e-12);  // close to 1: step 1 barely noises
  EXPECT_NEAR(s.beta(1), 0.0017475135338653747, 1e-12);
  EXPECT_NEAR(s.alphaBar(25), 0.4938435904406377, 1e-12);
  EXPECT_NEAR(s.alphaBar(49), 0.0009711930298712562, 1e-14);
  EXPECT_LT(s.alphaBar(50), 1e-3);  // ~9.7e-7: x_T is practically N(0, I), unlike linear's 0.603
  EXPECT_GT(s.alphaBar(50), 0.0);
  EXPECT_DOUBLE_EQ(s.beta(50), 0.999);  // the cap acts at t = T only
  for (int t = 2; t <= 50; ++t) {
    EXPECT_GT(s.beta(t), s.beta(t - 1)) << "t = " << t;
    EXPECT_LE(s.beta(t), 0.999) << "t = " << t;
    EXPECT_LT(s.alphaBar(t), s.alphaBar(t - 1)) << "t = " << t;
  }
  // Nothing divides by zero at t = T, where beta is near 1.
  EXPECT_NEAR(s.alpha(50), 0.001, 1e-12);
  EXPECT_TRUE(std::isfinite(s.epsilonCoefficient(50)));
  at::Tensor a = ddpmReverseStep(s, torch::ones({1, 2}), torch::ones({1, 2}), 50, torch::zeros({1, 2}));
  EXPECT_TRUE(torch::isfinite(a).all().item<bool>());
  // A smaller cap bounds every beta.
  const NoiseSchedule capped = NoiseSchedule::squaredCosine(50, 0.5);
  for (int t = 1; t <= 50; ++t) EXPECT_LE(capped.beta(t), 0.5);
  EXPECT_DOUBLE_EQ(capped.beta(50), 0.5);
}

TEST(NoiseSchedule, SquaredCosineRejectsBadSettings) {
  EXPECT_THROW(NoiseSchedule::squaredCosine(0), ConfigError);
  EXPECT_THROW(NoiseSchedule::squaredCosine(50, 0.0), ConfigError);
  EXPECT_THROW(NoiseSchedule::squaredCosine(50, 1.0), ConfigError);
  EXPECT_THROW(NoiseSchedule::squaredCosine(50, 0.999, -0.5), ConfigError);
  const NoiseSchedule s = NoiseSchedule::squaredCosine(10);
  EXPECT_THROW(s.beta(0), InputError);
  EXPECT_THROW(s.alphaBar(11), InputError);
}

// ---- General sampler entry point ----

namespace {

// A denoiser with some non-linearity and dependence on t, for comparisons between code paths.
at::Tensor wobblyEps(const at::Tensor& a, int t) { return 0.7 * torch::tanh(a) + 0.01 * t; }

// Noise for step t from a table drawn once, so two runs see the same noise whatever they call.
struct NoiseTable {
  NoiseTable(int steps, int64_t rows, int64_t cols, uint64_t seed) {
    at::Generator gen = at::detail::createCPUGenerator(seed);
    for (int t = 0; t <= steps; ++t) z.push_back(torch::randn({rows, cols}, gen));
  }
  StepNoise fn() const {
    return [this](int t) { return z.at(static_cast<std::size_t>(t)); };
  }
  std::vector<at::Tensor> z;
};

SamplerOptions optionsFor(SamplerKind kind, int extra_steps = 0, double clip = 0.0) {
  SamplerOptions o;
  o.kind = kind;
  o.extra_steps = extra_steps;
  o.clip_sample = clip;
  return o;
}

float maxAbs(const at::Tensor& t) { return t.abs().max().item<float>(); }

}  // namespace

TEST(Sampler, KindNamesRoundTripAndUnknownNamesAreRejected) {
  for (SamplerKind k : {SamplerKind::kDiffusionX, SamplerKind::kDdpm, SamplerKind::kDdim})
    EXPECT_EQ(parseSamplerKind(samplerKindName(k)), k);
  EXPECT_EQ(samplerKindName(SamplerKind::kDiffusionX), "diffusion_x");
  EXPECT_EQ(samplerKindName(SamplerKind::kDdpm), "ddpm");
  EXPECT_EQ(samplerKindName(SamplerKind::kDdim), "ddim");
  try {
    parseSamplerKind("dpm_solver");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("dpm_solver"), std::string::npos) << msg;
    EXPECT_NE(msg.find("diffusion_x, ddpm, ddim"), std::string::npos) << msg;
  }
}

TEST(Sampler, DdimTimestepsRunFromTDownToOne) {
  EXPECT_EQ(ddimTimesteps(50, 5), (std::vector<int>{50, 38, 26, 14, 1}));
  EXPECT_EQ(ddimTimesteps(50, 10), (std::vector<int>{50, 45, 40, 34, 29, 23, 18, 12, 7, 1}));
  EXPECT_EQ(ddimTimesteps(50, 2), (std::vector<int>{50, 1}));
  EXPECT_EQ(ddimTimesteps(50, 1), (std::vector<int>{50}));
  std::vector<int> all = ddimTimesteps(50, 50);
  ASSERT_EQ(all.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(all[i], 50 - i);
  EXPECT_THROW(ddimTimesteps(50, 0), ConfigError);
  EXPECT_THROW(ddimTimesteps(50, 51), ConfigError);
}

TEST(Sampler, DenoiserCallsMatchWhatEachSamplerDoes) {
  const NoiseSchedule s = NoiseSchedule::squaredCosine(20);
  NoiseTable noise(20, 2, 3, 1);
  for (SamplerKind kind : {SamplerKind::kDiffusionX, SamplerKind::kDdpm, SamplerKind::kDdim}) {
    SamplerOptions o = optionsFor(kind, 3);
    o.ddim_steps = 7;
    o.ddim_eta = 0.5;
    std::vector<int> taus;
    sample(
        s,
        [&](const at::Tensor& a, int t) {
          taus.push_back(t);
          return wobblyEps(a, t);
        },
        torch::zeros({2, 3}), noise.fn(), o);
    EXPECT_EQ(static_cast<int>(taus.size()), denoiserCalls(s, o)) << samplerKindName(kind);
    if (kind == SamplerKind::kDdim) {
      // The 7 strided steps, then M = 3 steps at t = 1.
      EXPECT_EQ(taus, (std::vector<int>{20, 17, 14, 11, 8, 5, 1, 1, 1, 1}));
    }
  }
  SamplerOptions o = optionsFor(SamplerKind::kDiffusionX, 3);
  EXPECT_EQ(denoiserCalls(s, o), 23);  // T + M
  o.kind = SamplerKind::kDdpm;
  EXPECT_EQ(denoiserCalls(s, o), 20);  // T; M ignored
  o.kind = SamplerKind::kDdim;
  o.ddim_steps = 7;
  EXPECT_EQ(denoiserCalls(s, o), 10);  // S + M
  o.ddim_steps = 21;
  EXPECT_THROW(denoiserCalls(s, o), ConfigError);
}

TEST(Sampler, DiffusionXKindIsSampleDiffusionXBitForBit) {
  for (const NoiseSchedule& s : {NoiseSchedule::linear(), NoiseSchedule::squaredCosine()}) {
    NoiseTable noise(s.steps(), 16, 5, 7);
    at::Tensor initial = torch::randn({16, 5}, at::detail::createCPUGenerator(3));
    DiffusionXOptions dx;
    dx.extra_steps = 4;
    at::Tensor expected = sampleDiffusionX(s, wobblyEps, initial, noise.fn(), dx);
    at::Tensor got = sample(s, wobblyEps, initial, noise.fn(), optionsFor(SamplerKind::kDiffusionX, 4));
    EXPECT_TRUE(torch::equal(got, expected)) << s.name();
    // ddpm is the same loop with M = 0, whatever extra_steps says.
    dx.extra_steps = 0;
    expected = sampleDiffusionX(s, wobblyEps, initial, noise.fn(), dx);
    got = sample(s, wobblyEps, initial, noise.fn(), optionsFor(SamplerKind::kDdpm, 4));
    EXPECT_TRUE(torch::equal(got, expected)) << s.name();
  }
}

TEST(Sampler, PosteriorStepEqualsEpsFormUnclipped) {
  for (const NoiseSchedule& s : {NoiseSchedule::linear(), NoiseSchedule::squaredCosine()}) {
    at::Generator gen = at::detail::createCPUGenerator(11);
    for (int t = 1; t <= s.steps(); ++t) {
      at::Tensor a = torch::randn({8, 4}, gen);
      at::Tensor eps = torch::randn({8, 4}, gen);
      at::Tensor z = torch::randn({8, 4}, gen);
      at::Tensor eps_form = ddpmReverseStep(s, a, eps, t, z);
      at::Tensor x0_form = ddpmPosteriorStep(s, a, eps, t, z, 0.0);
      EXPECT_LT(maxAbs(x0_form - eps_form), 2e-5) << s.name() << " t = " << t;
      // A clip range no value reaches changes nothing.
      EXPECT_TRUE(torch::equal(ddpmPosteriorStep(s, a, eps, t, z, 1e6), x0_form)) << s.name() << " t = " << t;
    }
    // Whole runs: clipped with a range no x0 estimate reaches against the unclipped eps-form run. (1e3 would not
    // do: under the squared-cosine schedule x0_hat at t = T is (a_T - eps) / 1e-3, in the thousands here.)
    NoiseTable noise(s.steps(), 32, 3, 5);
    at::Tensor initial = torch::randn({32, 3}, at::detail::createCPUGenerator(9));
    for (SamplerKind kind : {SamplerKind::kDdpm, SamplerKind::kDiffusionX}) {
      at::Tensor plain = sample(s, wobblyEps, initial, noise.fn(), optionsFor(kind, 8, 0.0));
      at::Tensor clipped = sample(s, wobblyEps, initial, noise.fn(), optionsFor(kind, 8, 1e6));
      // Relative: this made-up denoiser drives the squared-cosine runs to values in the thousands.
      EXPECT_LT(maxAbs(clipped - plain), 1e-5 * (1.0 + maxAbs(plain))) << s.name() << " " << samplerKindName(kind);
    }
  }
  // At t = 1 (alphabar_0 = 1) the x0 form returns the clipped x0 estimate itself, by hand:
  // x0_hat = (a - sqrt(1 - 0.9999) eps) / sqrt(0.9999) with a = 3, eps = 0.5 is about 2.995, clipped to 2.
  const NoiseSchedule lin = NoiseSchedule::linear();
  at::Tensor a = torch::full({1, 1}, 3.0);
  at::Tensor eps = torch::full({1, 1}, 0.5);
  EXPECT_NEAR(ddpmPosteriorStep(lin, a, eps, 1, at::Tensor(), 0.0).item<float>(), 2.995 / std::sqrt(0.9999), 1e-5);
  EXPECT_FLOAT_EQ(ddpmPosteriorStep(lin, a, eps, 1, at::Tensor(), 2.0).item<float>(), 2.0f);
  EXPECT_THROW(ddpmPosteriorStep(lin, a, eps, 1, at::Tensor(), -1.0), ConfigError);
}

TEST(Sampler, ClippedRunsStayInsideTheClipRange) {
  const NoiseSchedule s = NoiseSchedule::squaredCosine();
  // eps = -(2 a + 1) makes x0_hat = (a + sqrt(1 - ab) (2 a + 1)) / sqrt(ab): far out, and ever further.
  Denoiser push_out = [](const at::Tensor& a, int) { return -(2.0 * a + 1.0); };
  NoiseTable noise(s.steps(), 64, 3, 21);
  at::Tensor initial = torch::randn({64, 3}, at::detail::createCPUGenerator(4));
  SamplerOptions ddim = optionsFor(SamplerKind::kDdim, 2);
  ddim.ddim_eta = 0.5;
  for (SamplerOptions o : {optionsFor(SamplerKind::kDdpm), optionsFor(SamplerKind::kDiffusionX, 3), ddim}) {
    const at::Tensor unclipped = sample(s, push_out, initial, noise.fn(), o);
    EXPECT_GT(maxAbs(unclipped), 2.0f) << samplerKindName(o.kind);  // the test denoiser does push out
    o.clip_sample = 1.0;
    const at::Tensor clipped = sample(s, push_out, initial, noise.fn(), o);
    EXPECT_LE(maxAbs(clipped), 1.0f) << samplerKindName(o.kind);
  }
}

TEST(Sampler, DdimStepsByHand) {
  const NoiseSchedule s = NoiseSchedule::linear(4, 0.1, 0.4);
  Denoiser half = [](const at::Tensor&, int) { return torch::full({1, 1}, 0.5); };
  std::vector<int> noise_steps;
  StepNoise noise = [&](int t) {
    noise_steps.push_back(t);
    return torch::full({1, 1}, 0.2);
  };
  SamplerOptions o = optionsFor(SamplerKind::kDdim);
  // S = 1: one step from T straight to x0_hat = (x - sqrt(1 - ab_4) eps) / sqrt(ab_4); eta 0 draws no noise.
  o.ddim_steps = 1;
  const double ab4 = s.alphaBar(4);
  at::Tensor one = sample(s, half, torch::full({1, 1}, 1.5), noise, o);
  EXPECT_NEAR(one.item<float>(), (1.5 - std::sqrt(1 - ab4) * 0.5) / std::sqrt(ab4), 1e-5);
  EXPECT_TRUE(noise_steps.empty());
  // S = 2 (timesteps 4, 1) with eta = 1: noise only for the step leaving 4.
  o.ddim_steps = 2;
  o.ddim_eta = 1.0;
  const double ab1 = s.alphaBar(1);
  const double x0 = (1.5 - std::sqrt(1 - ab4) * 0.5) / std::sqrt(ab4);
  const double sigma = std::sqrt((1 - ab1) / (1 - ab4) * (1 - ab4 / ab1));
  const double x1 = std::sqrt(ab1) * x0 + std::sqrt(1 - ab1 - sigma * sigma) * 0.5 + sigma * 0.2;
  const double expected = (x1 - std::sqrt(1 - ab1) * 0.5) / std::sqrt(ab1);
  at::Tensor two = sample(s, half, torch::full({1, 1}, 1.5), noise, o);
  EXPECT_NEAR(two.item<float>(), expected, 1e-5);
  EXPECT_EQ(noise_steps, (std::vector<int>{4}));
  // Then M extra steps are Diffusion-X's noise-free step at t = 1.
  o.extra_steps = 2;
  noise_steps.clear();
  at::Tensor more = sample(s, half, torch::full({1, 1}, 1.5), noise, o);
  at::Tensor e = torch::full({1, 1}, 0.5);
  at::Tensor ref = ddpmReverseStep(s, ddpmReverseStep(s, two, e, 1, at::Tensor()), e, 1, at::Tensor());
  EXPECT_NEAR(more.item<float>(), ref.item<float>(), 1e-6);
  EXPECT_EQ(noise_steps, (std::vector<int>{4}));
}

TEST(Sampler, RejectsBadShapesAndOptions) {
  const NoiseSchedule s = NoiseSchedule::squaredCosine(10);
  StepNoise noise = [](int) { return torch::zeros({2, 3}); };
  const at::Tensor x = torch::zeros({2, 3});
  for (SamplerKind kind : {SamplerKind::kDiffusionX, SamplerKind::kDdpm, SamplerKind::kDdim})
    EXPECT_THROW(sample(s, wobblyEps, torch::zeros({3}), noise, optionsFor(kind)), InputError);
  SamplerOptions o = optionsFor(SamplerKind::kDdim);
  o.ddim_steps = 0;
  EXPECT_THROW(sample(s, wobblyEps, x, noise, o), ConfigError);
  o.ddim_steps = 11;
  EXPECT_THROW(sample(s, wobblyEps, x, noise, o), ConfigError);
  o.ddim_steps = 5;
  o.ddim_eta = -0.1;
  EXPECT_THROW(sample(s, wobblyEps, x, noise, o), ConfigError);
  o.ddim_eta = 0.0;
  o.extra_steps = -1;
  EXPECT_THROW(sample(s, wobblyEps, x, noise, o), ConfigError);
  EXPECT_THROW(sample(s, wobblyEps, x, noise, optionsFor(SamplerKind::kDiffusionX, -1)), ConfigError);
  EXPECT_THROW(sample(s, wobblyEps, x, noise, optionsFor(SamplerKind::kDdpm, 0, -1.0)), ConfigError);
  // A denoiser or noise of the wrong shape is named.
  Denoiser wrong = [](const at::Tensor&, int) { return torch::zeros({2, 4}); };
  EXPECT_THROW(sample(s, wrong, x, noise, optionsFor(SamplerKind::kDdim)), InputError);
  o = optionsFor(SamplerKind::kDdim);
  o.ddim_eta = 1.0;
  EXPECT_THROW(sample(
                   s, wobblyEps, x,
                   [](int) {
                     return torch::zeros({1, 3});
                   },
                   o),
               InputError);
}

// ---- Samplers against data whose exact denoiser is known ----
//
// x0 ~ N(mu, s^2) independently per dimension. Then x_t = sqrt(ab) x0 + sqrt(1 - ab) eps is Gaussian and the
// exact noise prediction E[eps | x_t] is sqrt(1 - ab) (x_t - sqrt(ab) mu) / (ab s^2 + 1 - ab): a perfectly
// trained network. Any remaining error in the samples comes from the sampler and the schedule alone.
// With this denoiser every sampler step is affine in x, so the exact mean and std of the output follow from a
// scalar recursion; the "exact" numbers below come from an independent Python implementation of it.
namespace {

constexpr double kMu = 0.5;
constexpr double kStd = 0.3;
constexpr int64_t kRows = 16384;  // x 4 dimensions: 65536 values, standard errors ~0.0012 (mean), ~0.0008 (std)
constexpr int64_t kDims = 4;
constexpr double kMonteCarloTol = 0.005;  // sample moments against the exact ones: ~4 standard errors

Denoiser exactGaussianDenoiser(const NoiseSchedule& s) {
  return [&s](const at::Tensor& x, int t) {
    const double ab = s.alphaBar(t);
    return std::sqrt(1.0 - ab) * (x - std::sqrt(ab) * kMu) / (ab * kStd * kStd + 1.0 - ab);
  };
}

struct Moments {
  double mean;
  double std;
};

Moments samplesFrom(const NoiseSchedule& s, const SamplerOptions& o, uint64_t seed) {
  at::Generator gen = at::detail::createCPUGenerator(seed);
  at::Tensor initial = torch::randn({kRows, kDims}, gen);  // N(0, I), as at deployment
  StepNoise noise = [gen](int) mutable { return torch::randn({kRows, kDims}, gen); };
  at::Tensor x = sample(s, exactGaussianDenoiser(s), initial, noise, o).to(torch::kDouble);
  return {x.mean().item<double>(), x.std().item<double>()};
}

void expectMoments(const Moments& got, const Moments& exact, const char* what) {
  std::printf("[ gaussian ] %-38s sample mean %.4f std %.4f (exact %.4f / %.4f)\n", what, got.mean, got.std, exact.mean,
              exact.std);
  EXPECT_NEAR(got.mean, exact.mean, kMonteCarloTol) << what;
  EXPECT_NEAR(got.std, exact.std, kMonteCarloTol) << what;
}

}  // namespace

// Under the squared-cosine schedule (alphaBar(T) ~ 1e-6) starting from N(0, I) is right, and the samplers land
// on the target N(0.5, 0.3^2) up to their own discretisation error. That error is worth knowing: deterministic
// DDIM shrinks the spread of this narrow distribution, more so with fewer steps (exact std: 0.286 at S = 50,
// 0.239 at S = 10, i.e. -20%), while DDPM with Pearce's sigma_t = sqrt(beta_t) slightly widens it (0.309).
TEST(Sampler, SamplersRecoverGaussianDataUnderSquaredCosine) {
  const NoiseSchedule s = NoiseSchedule::squaredCosine(50);
  SamplerOptions ddpm = optionsFor(SamplerKind::kDdpm);
  SamplerOptions ddim_full = optionsFor(SamplerKind::kDdim);  // M = 0 for both DDIM runs
  ddim_full.ddim_steps = 50;
  SamplerOptions ddim_10 = optionsFor(SamplerKind::kDdim);
  ddim_10.ddim_steps = 10;
  const Moments m_ddpm = samplesFrom(s, ddpm, 101);
  const Moments m_full = samplesFrom(s, ddim_full, 102);
  const Moments m_10 = samplesFrom(s, ddim_10, 103);
  expectMoments(m_ddpm, {0.49999996, 0.30857725}, "squared cosine, ddpm (M = 0)");
  expectMoments(m_full, {0.49985899, 0.28617139}, "squared cosine, ddim S = 50, eta 0");
  expectMoments(m_10, {0.49988247, 0.23851889}, "squared cosine, ddim S = 10, eta 0");
  // Against the target: every mean within 0.01 of mu; the std within 0.015 (ddpm), 0.02 (ddim S = T) and
  // 0.07 (ddim S = 10, the discretisation error above).
  for (const Moments& m : {m_ddpm, m_full, m_10}) EXPECT_NEAR(m.mean, kMu, 0.01);
  EXPECT_NEAR(m_ddpm.std, kStd, 0.015);
  EXPECT_NEAR(m_full.std, kStd, 0.02);
  EXPECT_NEAR(m_10.std, kStd, 0.07);
  // DDIM on all T steps is the deterministic counterpart of DDPM: means within 0.01, stds within 0.03.
  EXPECT_NEAR(m_full.mean, m_ddpm.mean, 0.01);
  EXPECT_NEAR(m_full.std, m_ddpm.std, 0.03);
}

// The paper's linear schedule (alphaBar(50) = 0.603) starts sampling from N(0, I) although x_50 really is
// N(sqrt(0.603) mu, 0.603 s^2 + 0.397) = N(0.388, 0.672^2) here. Even the perfect denoiser then lands off the
// target N(0.5, 0.3^2): exact mean 0.440 (-0.06, a fifth of the target std) and std 0.325 (+8%) for DDPM,
// 0.441 / 0.323 for Diffusion-X with M = 8; the squared-cosine DDPM run above has mean 0.500 and std 0.309.
// The gap is per dimension; for a D-dimensional action chunk the start distribution's mismatch (KL) grows
// with D. These are the numbers the docs quote for offering the squared-cosine schedule.
TEST(Sampler, LinearScheduleFromStandardNormalMissesTarget) {
  const NoiseSchedule s = NoiseSchedule::linear(50, 1e-4, 0.02);
  const Moments ddpm = samplesFrom(s, optionsFor(SamplerKind::kDdpm), 201);
  const Moments dx = samplesFrom(s, optionsFor(SamplerKind::kDiffusionX, 8), 202);
  expectMoments(ddpm, {0.43988040, 0.32539448}, "linear, ddpm (M = 0)");
  expectMoments(dx, {0.44058740, 0.32264524}, "linear, diffusion_x (M = 8)");
  EXPECT_LT(ddpm.mean, kMu - 0.05);
  EXPECT_GT(ddpm.std, kStd + 0.02);
  EXPECT_LT(dx.mean, kMu - 0.05);
}
