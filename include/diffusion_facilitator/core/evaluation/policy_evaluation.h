// The evaluation loop shared by evaluate_policy and the tests: every policy gets, for every evaluated
// sample, the observation history a node would have had (the session's frames or keypoints), and is
// scored on the same samples against the dataset's target chunk:
//   next_frame          the paper's next-frame MPJPE (pixels), one sample
//   ade@Hs, fde@Hs      average / final displacement error over the first H seconds, one sample
//   mean_ade@Hs, mean_fde@Hs   the same for the mean of K samples (the conditional mean's error)
//   best_ade@Hs, best_fde@Hs   the best of K samples (coverage; read beside a random-chunk control)
//   apd@Hs              average pairwise distance of the K samples (diversity)
// Each metric is a per-sample vector (NaN where nothing is valid) with the sample's time block, so the
// caller can report block-bootstrap intervals (block_bootstrap.h), paired across policies.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

class Session;

struct EvaluationOptions {
  DatasetSplit split = DatasetSplit::kEval;     // kAll for a dataset of a held-out session
  std::int64_t max_samples = 0;                 // 0: all; else an even spread over the split
  int samples = 20;                             // K
  std::vector<double> horizons_s = {0.5, 1.0};  // horizons longer than the chunk are left out
  // A control for whether a policy uses what it sees: every policy is given the observation of the sample
  // half the evaluated rows away (another moment of the session, another time block) and scored against
  // the row's own future. A policy that ignores its observation scores as it does on its own; the
  // policies are named "shuffled:<name>". Needs two or more time blocks (InputError otherwise).
  bool shuffled_observations = false;
  // > 0: every row is scored as a robot that lags behind the scene sees it, the training augmentation of
  // facilitator_lag.h at a fixed lag: the participants of each history frame f with the facilitator of
  // frame f - lag, and the target the human's future from that lagged pose (to t + 1 .. t + H). The lag is
  // shortened at the dataset's segment start, as in training. Why: open loop on the human's own rows the
  // facilitator is never behind, so a policy's catch-up, what the closed-loop robot needs, is never scored
  // there (docs/experiment.md, "The head's mean on its own encoder"). Keypoints conditioning only, and not
  // with shuffled_observations (ConfigError).
  int facilitator_lag_frames = 0;
};

struct PolicyScores {
  std::string name;
  int network_calls = 0;
  std::vector<std::vector<double>> metrics;  // [metric][sample]
  std::vector<double> ms;                    // time of one decision (observation through chunk), per sample
};

struct EvaluationResult {
  std::vector<std::string> metric_names;
  std::vector<std::int64_t> frames;  // current frame of each evaluated sample
  std::vector<std::int64_t> blocks;  // its time block
  std::vector<PolicyScores> policies;
  int metricIndex(const std::string& name) const;  // throws InputError for an unknown name
};

using EvaluationProgress = std::function<void(std::size_t done, std::size_t total)>;

// Throws ConfigError when a policy's spec differs from the dataset's (requireSame), InputError when the
// split has no sample or the session does not match the dataset's frame size.
EvaluationResult evaluatePolicies(const std::vector<FacilitatorPolicy*>& policies, const DatasetReader& dataset,
                                  const Session& session, const EvaluationOptions& options,
                                  const EvaluationProgress& progress = {});

}  // namespace diffusion_facilitator
