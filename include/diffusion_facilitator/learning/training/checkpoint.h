// A checkpoint folder: everything a node or the evaluator needs, in one place.
//   checkpoint.yaml          the manifest: the observation spec (conditioning, joints, history, horizon, sizes),
//                            model settings, normalisation statistics, the rest pose, resolved configuration, training
//                            progress, the dataset's identity, and the names, sizes and sha256 of the two
//                            files below. Written last, atomically: it always names a complete set; any
//                            other model_e*/optimizer_e* file in the folder is a leftover of an interrupted
//                            save, never read, and removed by the next successful save.
//   model_e<epoch>.pt        weights (torch::save of the PolicyNetwork)
//   optimizer_e<epoch>.pt    Adam state, for resuming
//   training_e<epoch>.pt     with training.ema_decay or training.best_epoch only: the optimised weights of the
//                            last epoch, for resuming (model_e* then holds their moving average, or the best
//                            epoch's weights: the weights a policy uses)
// Files of older epochs are removed only after the new manifest is in place, so an interruption at any
// moment leaves the previous checkpoint usable.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/optim/optimizer.h>

#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/core/policy/rest_pose.h"
#include "diffusion_facilitator/learning/model/policy_network.h"

namespace diffusion_facilitator {

// Version 2: action chunks, observation histories and the keypoints conditioning (ObservationSpec).
constexpr std::int64_t kCheckpointFormatVersion = 2;

// One epoch's loss probes (validation_loss.h): on held-out rows and on as many training rows, the total and
// the mean head's term (0 without one). Their gap is how much the network fits what it will not see again.
struct EpochValidation {
  int epoch = 0;  // 1-based
  double held_out = 0.0;
  double held_out_mean_head = 0.0;
  double training = 0.0;
  double training_mean_head = 0.0;
};

struct CheckpointInfo {
  std::int64_t format_version = kCheckpointFormatVersion;
  std::string software_version;
  ObservationSpec spec;
  PolicyNetworkConfig model;  // configured for `spec`
  ActionNormalization normalization;
  // The training facilitator's typical pose relative to their seat, where a robot's generated facilitator
  // starts (closed loop). Empty in checkpoints made before it was stored: they serve the observed mode only.
  RestPose rest_pose;
  // Training progress.
  int epochs_done = 0;
  int epochs_total = 0;
  std::int64_t steps = 0;
  double training_seconds = 0.0;
  std::vector<double> epoch_losses;
  // The epochs that were probed (training.validation_rows > 0 and rows to probe); empty in checkpoints made
  // before the probe existed.
  std::vector<EpochValidation> validation;
  // With training.best_epoch (best_epoch.h): which part the weights file holds from an earlier epoch than
  // the last ("network" or "mean_head"), and that epoch (1-based); then the training weights file holds the
  // last epoch's weights. Empty / 0: the weights file is the last epoch's.
  std::string best_epoch_part;
  int best_epoch = 0;
  // The dataset whose rows selected it (the held-out dataset, or the training dataset's eval split): scores
  // on those rows are not held out (evaluate_policy says so).
  std::string best_epoch_dataset;
  std::string best_epoch_session;
  std::uint64_t best_epoch_seed = 0;
  std::int64_t best_epoch_frames = 0;
  std::uint64_t seed = 0;
  std::string dataset;
  // The dataset's identity (its metadata), compared on --resume. Empty/0 in checkpoints made before it was
  // recorded: the comparison is then skipped (the spec and normalisation checks still apply).
  std::string dataset_session;
  std::uint64_t dataset_seed = 0;
  std::int64_t dataset_frames = 0;
  std::string resolved_config;  // the YAML the run was configured with (after --set overrides)
  // Files (names relative to the folder), their sizes and sha256 (lower-case hex), to detect truncation and
  // corruption before torch reads them. An empty sha256 (checkpoints made before it was recorded) skips that check.
  std::string weights_file;
  std::uint64_t weights_bytes = 0;
  std::string weights_sha256;
  std::string optimizer_file;
  std::uint64_t optimizer_bytes = 0;
  std::string optimizer_sha256;
  // With a weight average (training.ema_decay > 0) the weights file holds the average and this one the
  // optimised weights that training continues from; empty otherwise (the weights file is both).
  std::string training_weights_file;
  std::uint64_t training_weights_bytes = 0;
  std::string training_weights_sha256;
};

bool hasCheckpoint(const std::string& folder);
// Throws FormatError naming the folder and what is wrong (missing, malformed, truncated files).
CheckpointInfo readCheckpointInfo(const std::string& folder);
// Saves weights, (if given) optimiser state and (if given) the optimised weights of a run that keeps a weight
// average in `network`, then the manifest; fills the file fields of `info`. A failure
// (disk full, permissions, a failed rename) removes this call's temporaries and files, leaves the previous
// checkpoint as it was, and throws FormatError naming the folder.
void writeCheckpoint(const std::string& folder, CheckpointInfo& info, PolicyNetwork& network,
                     torch::optim::Optimizer* optimizer, PolicyNetwork* training_network = nullptr);
// Loads the weights (and optimiser state, if given) named by `info`, after checking their sha256 against the
// manifest. Throws FormatError naming the file for a corrupt file or weights that do not fit the network.
void loadCheckpointWeights(const std::string& folder, const CheckpointInfo& info, PolicyNetwork& network,
                           torch::optim::Optimizer* optimizer = nullptr);
// Loads the weights training continues from: the manifest's training weights where it names them, else the
// weights file. Checked as loadCheckpointWeights checks.
void loadTrainingWeights(const std::string& folder, const CheckpointInfo& info, PolicyNetwork& network);

}  // namespace diffusion_facilitator
