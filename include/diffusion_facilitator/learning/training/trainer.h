// Training of a PolicyNetwork on a dataset file: Adam, cosine learning-rate decay per epoch, batches read
// from the file (bounded memory), a live progress line, and an atomic checkpoint after every epoch so an
// interrupted run resumes from the last finished epoch.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"

namespace diffusion_facilitator {

class ConfigNode;
class DatasetReader;

struct TrainerOptions {
  int epochs = 100;
  int batch_size = 32;
  double learning_rate = 1e-4;
  bool cosine_decay = true;
  std::uint64_t seed = 0;
  std::string device = "cpu";            // "cpu", "cuda", "cuda:N"
  int threads = 0;                       // 0: libtorch's default (OMP_NUM_THREADS)
  std::int64_t max_steps_per_epoch = 0;  // 0: the whole training split every epoch
  int epochs_this_run = 0;               // stop after this many epochs (0: run to `epochs`); resume later
  // > 0: each step's gradient is scaled down to at most this L2 norm over all parameters (0: off). A rare
  // huge gradient then cannot throw the network into a state it does not leave (measured: a diffusion
  // policy whose loss rose from 0.25 to the trivial 1.0 in its fourth epoch and stayed there).
  double max_grad_norm = 0.0;
  // > 0: a moving average of the weights is kept, with this decay at most (weight_average.h), and saved as
  // the checkpoint's weights; the optimised weights are saved beside it for resuming (0: off).
  double ema_decay = 0.0;
  // > 0: this fraction of the training rows, those whose action chunk travels farthest (motion_oversampling.h),
  // is listed `oversample_moving_repeats` times in every epoch (0: off). The rare fast strokes (a reach)
  // then weigh more in the loss; the policy's motion distribution is biased toward them by as much.
  double oversample_moving_fraction = 0.0;
  int oversample_moving_repeats = 4;
  // What "travels farthest" means: "travel" (from the current position) or "unexplained_travel" (from where
  // constant velocity would be: the onsets and stops of strokes rather than strokes under way; on the
  // teacher the stops rank highest, 184 px or more for the top 5%).
  std::string oversample_moving_by = "travel";
  // > 1: the training rows whose next second holds the start of the facilitator's invitation (the simulator's
  // `invitations`; a real recording has none and is refused) are listed this many times in every epoch,
  // beside any moving-row oversampling: the reach follows the invitation, not the travel ranking (1: off).
  int oversample_invitation_repeats = 1;
  // > 0: this share of each batch's rows sees the facilitator still in its history (own_motion_dropout.h):
  // its head turn toward a speaker must be read from the participants, not carried on. Keypoints
  // conditioning with a history of 2 or more only.
  double own_motion_dropout = 0.0;
  // > 0: this share of each batch's rows shows the facilitator 1 to facilitator_max_lag_frames frames late
  // (drawn uniformly), its target the human's future from the lagged pose (core/dataset/facilitator_lag.h):
  // the policy learns to catch up with a turn it has not begun, as a robot must. Keypoints conditioning only.
  double facilitator_lag_share = 0.0;
  int facilitator_max_lag_frames = 9;
  // Which rows train a model.mean_residual network's mean head: "all", or "lagged" (only the rows the
  // facilitator lag drew late). On the unlagged rows the human's head is already on the speaker, and a mean
  // regressed there is mostly noise it fits; on the lagged rows it is the catch-up a robot needs. "lagged"
  // needs facilitator_lag_share > 0 and model.mean_residual.
  std::string mean_loss_rows = "all";
  // > 0: after every epoch the loss is probed (validation_loss.h) on at most this many held-out rows (the
  // held-out dataset's, or the dataset's eval split) and on as many training rows, printed and kept in the
  // checkpoint; 0: off. 512 rows took 0.3-0.4 s an epoch beside 13-15 s of training (the compact
  // keypoints model of docs/experiment.md, one thread; image conditionings not measured). The training
  // does not depend on it.
  std::int64_t validation_rows = 512;
  // "none": the checkpoint serves the last epoch's weights. "network" / "mean_head": the weights of the epoch
  // with the lowest held-out probe loss, of the whole network or of the mean head alone (best_epoch.h); the
  // last epoch's are kept for resuming. Needs the probe (validation_rows > 0 and rows to probe) and no
  // ema_decay (the checkpoint keeps one set of weights beside those it serves).
  std::string best_epoch = "none";
  double progress_interval_s = 0.5;

  // Reads the `training:` section; unknown keys are errors.
  static TrainerOptions fromConfig(const ConfigNode& section);
};

struct TrainingResult {
  int epochs_done = 0;
  std::int64_t steps = 0;
  double training_seconds = 0.0;  // summed over all runs of this checkpoint (resumes included)
  std::vector<double> epoch_losses;
  std::vector<EpochValidation> validation;
};

// Learning rate of epoch `epoch` (0-based) of `epochs`: lr * (1 + cos(pi * epoch / epochs)) / 2.
double cosineLearningRate(double base, int epoch, int epochs);

class Trainer {
 public:
  // `resolved_config` is stored in the checkpoint as given. `held_out` (may be null): a dataset of other
  // sessions whose rows (all of them) the validation probe scores instead of `dataset`'s eval split; it must
  // have the same observation spec.
  Trainer(const DatasetReader& dataset, const PolicyNetworkConfig& model, const TrainerOptions& options,
          std::string checkpoint_folder, std::string resolved_config, const DatasetReader* held_out = nullptr);

  // Without `resume` an existing checkpoint in the folder is an error (nothing is overwritten); with it,
  // training continues from the saved epoch (the checkpoint must match the dataset and model sizes).
  // `progress` (may be null) receives the live line.
  TrainingResult run(bool resume, std::ostream* progress);

 private:
  const DatasetReader& dataset_;
  const DatasetReader* held_out_;
  PolicyNetworkConfig model_;
  TrainerOptions options_;
  std::string folder_;
  std::string resolved_config_;
};

}  // namespace diffusion_facilitator
