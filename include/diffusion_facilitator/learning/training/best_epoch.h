// training.best_epoch: the weights a checkpoint serves come from the epoch whose held-out loss probe
// (validation_loss.h) was lowest, instead of from the last epoch; the last epoch's weights are saved beside
// them for resuming. Why: on three training sessions the head's mean had its lowest held-out loss after
// epoch 1 and rose to three times it by epoch 16 while its training loss fell (docs/experiment.md, "More
// training sessions"); the last epoch served the most overfitted mean.
//   network    the whole network of the epoch with the lowest held-out total loss (early stopping).
//   mean_head  the mean head of the epoch with the lowest held-out mean-head loss, the rest of the network
//              from the last epoch. Only for a mean head with its own encoder of the keypoints
//              (model.mean_input features): nothing else trains its weights and it reads nothing another
//              part learns, so its best epoch can be taken apart from the diffusion's.
#pragma once

#include <string>

#include <torch/types.h>

#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"

namespace diffusion_facilitator {

struct DatasetMetadata;

enum class BestEpoch { kNone, kNetwork, kMeanHead };

// "none" | "network" | "mean_head"; anything else is a ConfigError.
BestEpoch bestEpochNamed(const std::string& name);

// The probe's loss that selects for `part`: the held-out total (network) or the mean head's term.
double selectingLoss(BestEpoch part, const EpochValidation& probe);

// Throws ConfigError, naming the setting, where `part` cannot select for this network (mean_head without a
// mean head that reads the keypoints itself).
void requireSelectable(BestEpoch part, const PolicyNetworkConfig& model);

// Non-empty where `checkpoint`'s served weights were selected (training.best_epoch) on the rows of the dataset
// `scored` describes (the same session, seed and frames): a sentence saying that its scores there are not
// held out. Why: a validation set that is also the test set flatters the selected epoch.
std::string selectedOnTheseRows(const CheckpointInfo& checkpoint, const DatasetMetadata& scored);

// The served weights while training: after every probed epoch, update() takes what the epoch improved.
class BestEpochWeights {
 public:
  BestEpochWeights(BestEpoch part, const PolicyNetworkConfig& model, const torch::Device& device);

  // On resume: the served weights as saved, and the epoch they were selected at with its probe.
  void restore(const PolicyNetwork& served, const EpochValidation& selected);

  // After an epoch: `epoch_weights` are this epoch's weights and `probe` their probe. The served weights take
  // every part from it that it selects; the rest of the network (mean_head) always comes from it. Returns
  // whether this epoch became the selected one.
  bool update(const PolicyNetwork& epoch_weights, const EpochValidation& probe);

  PolicyNetwork& served() { return served_; }
  int epoch() const { return epoch_; }  // the selected epoch (1-based); 0 before the first update
  double loss() const { return loss_; }

 private:
  BestEpoch part_;
  PolicyNetwork served_;
  int epoch_ = 0;
  double loss_ = 0.0;
};

}  // namespace diffusion_facilitator
