#include "diffusion_facilitator/learning/training/best_epoch.h"

#include <torch/torch.h>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/training/weight_average.h"

namespace diffusion_facilitator {
namespace {

// The mean head's parameters, as PolicyNetworkImpl registers them.
bool inMeanHead(const std::string& name) { return name.rfind("mean_head.", 0) == 0; }

}  // namespace

BestEpoch bestEpochNamed(const std::string& name) {
  if (name == "none") return BestEpoch::kNone;
  if (name == "network") return BestEpoch::kNetwork;
  if (name == "mean_head") return BestEpoch::kMeanHead;
  throw ConfigError("training.best_epoch: allowed values are none, network, mean_head; got '" + name + "'");
}

double selectingLoss(BestEpoch part, const EpochValidation& probe) {
  return part == BestEpoch::kMeanHead ? probe.held_out_mean_head : probe.held_out;
}

void requireSelectable(BestEpoch part, const PolicyNetworkConfig& model) {
  if (part != BestEpoch::kMeanHead) return;
  // An image conditioning's mean head reads the encoder's features, which the diffusion goes on shaping: a
  // head of an earlier epoch would read features it was not trained on.
  if (!model.meanReadsFeatures() || model.keypoint_features == 0)
    throw ConfigError(
        "training.best_epoch mean_head needs a mean head with its own encoder of the keypoints "
        "(model.mean_residual true, model.mean_input features, the keypoints conditioning)");
}

std::string selectedOnTheseRows(const CheckpointInfo& checkpoint, const DatasetMetadata& scored) {
  if (checkpoint.best_epoch == 0 || checkpoint.best_epoch_session != scored.session_name ||
      checkpoint.best_epoch_seed != scored.seed || checkpoint.best_epoch_frames != scored.frames)
    return "";
  return "The checkpoint's " + checkpoint.best_epoch_part + " is of epoch " + std::to_string(checkpoint.best_epoch) +
         ", selected on the rows of " + checkpoint.best_epoch_dataset +
         " (training.best_epoch), the session scored here: these scores are not held out.";
}

BestEpochWeights::BestEpochWeights(BestEpoch part, const PolicyNetworkConfig& model, const torch::Device& device)
    : part_(part), served_(model) {
  served_->to(device);
}

void BestEpochWeights::restore(const PolicyNetwork& served, const EpochValidation& selected) {
  copyWeights(served_, served);
  epoch_ = selected.epoch;
  loss_ = selectingLoss(part_, selected);
}

bool BestEpochWeights::update(const PolicyNetwork& epoch_weights, const EpochValidation& probe) {
  const double loss = selectingLoss(part_, probe);
  const bool better = epoch_ == 0 || loss < loss_;
  if (better) {
    epoch_ = probe.epoch;
    loss_ = loss;
  }
  if (part_ == BestEpoch::kMeanHead) {
    // The diffusion and the rest always from this epoch; the mean head only when its probe improved.
    copyWeightsWhere(served_, epoch_weights, [better](const std::string& name) { return better || !inMeanHead(name); });
  } else if (better) {
    copyWeights(served_, epoch_weights);
  }
  return better;
}

}  // namespace diffusion_facilitator
