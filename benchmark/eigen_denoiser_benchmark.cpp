// The Eigen inference path's speed for one Diffusion-X decision (T = 50, M = 8: 58 denoiser calls) at the
// default observation spec (keypoints conditioning, history 2, horizon 30, 12 joints), from the observation
// features to a normalised chunk, with the noise drawn inside the loop as a node would. Batch 1 (one
// decision) and batch 4 (the closed loop's four samples per decision); the compact denoiser (attention
// 128 x 4 heads, feed-forward 128) and the reference size of Pearce et al. (attention 1024 x 16 heads,
// feed-forward 256), the same networks as diffusion_decision_benchmark's libtorch decisions; and the compact
// one guided (classifier-free guidance, twice the calls). One thread:
// Eigen runs its products on the calling thread unless built with OpenMP, which this package is not.
#include <random>

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "benchmark_models.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/learning/model/eigen_denoiser.h"
#include "diffusion_facilitator/learning/model/policy_network.h"

using namespace diffusion_facilitator;
using RowMatrix = EigenDenoiser::RowMatrix;

namespace {

RowMatrix normal(int64_t rows, int64_t cols, std::mt19937& rng) {
  std::normal_distribution<float> n;
  RowMatrix m(rows, cols);
  for (int64_t i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
  return m;
}

void decision(benchmark::State& state, bool compact, int64_t batch, PolicyKind kind = PolicyKind::kDiffusion,
              double guidance_scale = 1.0) {
  torch::manual_seed(0);
  torch::set_num_threads(1);   // libtorch only builds the network here
  const ObservationSpec spec;  // keypoints conditioning, the defaults of config/learning.yaml
  PolicyNetworkConfig config = bench::benchmarkModel(spec, compact, kind);
  if (guidance_scale != 1.0) {
    config.condition_dropout = 0.1;
    config.guidance_scale = guidance_scale;
  }
  PolicyNetwork net(config);
  net->eval();
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  const EigenDenoiser eigen(*net);
  std::mt19937 rng(42);
  const RowMatrix features = normal(batch, keypointFeatureDim(spec), rng);
  const int64_t D = eigen.actionDim();
  for (auto _ : state) {
    const RowMatrix initial = normal(batch, D, rng);
    const RowMatrix action = eigen.predict(features, initial, [&](int) { return normal(batch, D, rng); });
    benchmark::DoNotOptimize(action.data());
  }
  state.counters["params_M"] = static_cast<double>(params) / 1e6;
  state.counters["folded_M"] = static_cast<double>(eigen.storedValues()) / 1e6;
  state.counters["calls"] = eigen.networkCalls();
  state.counters["batch"] = static_cast<double>(batch);
  state.counters["threads"] = Eigen::nbThreads();
}

void BM_EigenDecision_Keypoints_Compact_B1(benchmark::State& s) { decision(s, true, 1); }
void BM_EigenDecision_Keypoints_Compact_B4(benchmark::State& s) { decision(s, true, 4); }
void BM_EigenDecision_Keypoints_Reference_B1(benchmark::State& s) { decision(s, false, 1); }
void BM_EigenDecision_Keypoints_Reference_B4(benchmark::State& s) { decision(s, false, 4); }
// Classifier-free guidance (model.guidance_scale): each of the 58 steps also calls the network on the null
// observation, 116 calls.
void BM_EigenGuidedDecision_Keypoints_Compact_B1(benchmark::State& s) {
  decision(s, true, 1, PolicyKind::kDiffusion, 3.0);
}
void BM_EigenGuidedDecision_Keypoints_Compact_B4(benchmark::State& s) {
  decision(s, true, 4, PolicyKind::kDiffusion, 3.0);
}
// The MSE baseline: one backbone call instead of 58, so about the cost of one denoiser call.
void BM_EigenMseDecision_Keypoints_Compact_B1(benchmark::State& s) { decision(s, true, 1, PolicyKind::kMse); }

}  // namespace

BENCHMARK(BM_EigenDecision_Keypoints_Compact_B1)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EigenDecision_Keypoints_Compact_B4)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EigenDecision_Keypoints_Reference_B1)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EigenDecision_Keypoints_Reference_B4)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EigenGuidedDecision_Keypoints_Compact_B1)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EigenGuidedDecision_Keypoints_Compact_B4)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_EigenMseDecision_Keypoints_Compact_B1)->Unit(benchmark::kMillisecond)->MinTime(1.0);
