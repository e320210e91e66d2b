// The policy's speed at the default observation spec (history 2, horizon 30, 12 joints) for each
// conditioning: one Diffusion-X decision (T = 50, M = 8: 58 denoiser calls, observation encoded once, batch
// 1, from the stored-form observation to a normalised chunk) and one training step (batch 32: forward,
// backward, Adam). The compact denoiser (attention 128 x 4 heads, feed-forward 128) is the size meant for
// a 2-core CPU; the reference size of Pearce et al. (attention 1024 x 16 heads) is measured beside it.
// Image conditionings use the default encoder (64x64, channels [16, 32, 64], flatten).
// Threads: libtorch's default (OMP_NUM_THREADS; scripts/env.sh sets it to the core count).
#include <ATen/CPUGeneratorImpl.h>
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "benchmark_models.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/learning/model/policy_network.h"

using namespace diffusion_facilitator;

namespace {

ObservationSpec specFor(Conditioning conditioning) {
  ObservationSpec s;  // the defaults of config/learning.yaml
  s.conditioning = conditioning;
  return s;
}

torch::Tensor observationBatch(const ObservationSpec& spec, int64_t batch) {
  if (spec.conditioning == Conditioning::kKeypoints) return torch::randn({batch, keypointFeatureDim(spec)});
  return PolicyNetworkImpl::prepareImages(
      torch::randint(0, 256, {batch, spec.history, spec.image_size, spec.image_size, 3}, torch::kUInt8));
}

void decision(benchmark::State& state, Conditioning conditioning, bool compact,
              PolicyKind kind = PolicyKind::kDiffusion) {
  torch::manual_seed(0);
  const ObservationSpec spec = specFor(conditioning);
  const PolicyNetworkConfig c = bench::benchmarkModel(spec, compact, kind);
  PolicyNetwork net(c);
  net->eval();
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  torch::InferenceMode inference;
  const torch::Tensor stored =
      spec.conditioning == Conditioning::kKeypoints
          ? torch::randn({1, keypointFeatureDim(spec)})
          : torch::randint(0, 256, {1, spec.history, spec.image_size, spec.image_size, 3}, torch::kUInt8);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(42);
  for (auto _ : state) {
    torch::Tensor obs =
        spec.conditioning == Conditioning::kKeypoints ? stored : PolicyNetworkImpl::prepareImages(stored);
    torch::Tensor initial = torch::randn({1, c.action_dim}, gen);
    torch::Tensor action = net->predict(obs, initial, [&](int) { return torch::randn({1, c.action_dim}, gen); });
    benchmark::DoNotOptimize(action.data_ptr<float>());
  }
  state.counters["params_M"] = static_cast<double>(params) / 1e6;
  state.counters["calls"] = net->networkCalls();
  state.counters["threads"] = torch::get_num_threads();
}

void trainingStep(benchmark::State& state, Conditioning conditioning, bool compact) {
  torch::manual_seed(0);
  const ObservationSpec spec = specFor(conditioning);
  PolicyNetwork net(bench::benchmarkModel(spec, compact));
  net->train();
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(1e-3));
  const int64_t batch = 32;
  const torch::Tensor obs = observationBatch(spec, batch);
  const torch::Tensor actions = torch::randn({batch, spec.actionDim()});
  const torch::Tensor mask = torch::ones_like(actions);
  for (auto _ : state) {
    optimizer.zero_grad();
    torch::Tensor loss = net->loss(obs, actions, mask);
    loss.backward();
    optimizer.step();
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = torch::get_num_threads();
}

void BM_Decision_Keypoints_Compact(benchmark::State& s) { decision(s, Conditioning::kKeypoints, true); }
void BM_Decision_Plotted_Compact(benchmark::State& s) { decision(s, Conditioning::kPlotted, true); }
void BM_Decision_Raw_Compact(benchmark::State& s) { decision(s, Conditioning::kRaw, true); }
void BM_Decision_Keypoints_Reference(benchmark::State& s) { decision(s, Conditioning::kKeypoints, false); }
// The MSE baseline: one backbone call instead of 58.
void BM_MseDecision_Keypoints_Compact(benchmark::State& s) {
  decision(s, Conditioning::kKeypoints, true, PolicyKind::kMse);
}
void BM_TrainStep_Keypoints_Compact(benchmark::State& s) { trainingStep(s, Conditioning::kKeypoints, true); }
void BM_TrainStep_Plotted_Compact(benchmark::State& s) { trainingStep(s, Conditioning::kPlotted, true); }
void BM_TrainStep_Raw_Compact(benchmark::State& s) { trainingStep(s, Conditioning::kRaw, true); }

}  // namespace

BENCHMARK(BM_Decision_Keypoints_Compact)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Decision_Plotted_Compact)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Decision_Raw_Compact)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Decision_Keypoints_Reference)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_MseDecision_Keypoints_Compact)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_TrainStep_Keypoints_Compact)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TrainStep_Plotted_Compact)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TrainStep_Raw_Compact)->Unit(benchmark::kMillisecond)->MinTime(2.0);
