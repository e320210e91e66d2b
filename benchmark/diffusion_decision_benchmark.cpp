// One Diffusion-X decision (T = 50, M = 8: 58 denoiser calls, observation encoded once), batch 1, from a
// 128x128 uint8 observation to a normalised action, at the reference size of Pearce et al. (attention width
// 1024, 16 heads, ~18 M parameters) and at a compact size meant for a 2-core CPU. Threads: libtorch's
// default (OMP_NUM_THREADS; scripts/env.sh sets it to the core count).
#include <benchmark/benchmark.h>
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/learning/model/policy_network.h"

using namespace diffusion_facilitator;

namespace {

PolicyNetworkConfig referenceConfig() {
  PolicyNetworkConfig c;  // the defaults are the reference sizes
  c.action_dim = 24;      // 12 default joints x (dx, dy)
  return c;
}

PolicyNetworkConfig compactConfig() {
  PolicyNetworkConfig c = referenceConfig();
  c.attention_dim = 128;
  c.heads = 4;
  c.feedforward_dim = 128;
  c.encoder.stem_channels(16).channels({32, 64, 128});
  return c;
}

void runDecision(benchmark::State& state, const PolicyNetworkConfig& config, bool mse = false) {
  torch::manual_seed(0);
  PolicyNetworkConfig c = config;
  if (mse) c.kind = PolicyKind::kMse;
  PolicyNetwork net(c);
  net->eval();
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  torch::InferenceMode inference;
  torch::Tensor image = torch::randint(0, 256, {1, 128, 128, 3}, torch::kUInt8);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(42);
  for (auto _ : state) {
    torch::Tensor images = PolicyNetworkImpl::prepareImages(image);
    torch::Tensor initial = torch::randn({1, c.action_dim}, gen);
    torch::Tensor action =
        net->predict(images, initial, [&](int) { return torch::randn({1, c.action_dim}, gen); });
    benchmark::DoNotOptimize(action.data_ptr<float>());
  }
  state.counters["params_M"] = static_cast<double>(params) / 1e6;
  state.counters["threads"] = torch::get_num_threads();
}

void BM_DiffusionXDecision_Reference(benchmark::State& state) { runDecision(state, referenceConfig()); }
void BM_DiffusionXDecision_Compact(benchmark::State& state) { runDecision(state, compactConfig()); }
// The MSE baseline: one backbone call instead of 58.
void BM_MseDecision_Compact(benchmark::State& state) { runDecision(state, compactConfig(), true); }

}  // namespace

BENCHMARK(BM_DiffusionXDecision_Reference)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DiffusionXDecision_Compact)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_MseDecision_Compact)->Unit(benchmark::kMillisecond)->MinTime(1.0);
