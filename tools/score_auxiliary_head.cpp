// score_auxiliary_head: how well a checkpoint's auxiliary head (model.auxiliary_weight > 0) tells the speaking
// state of a dataset's frames: the area under the ROC curve of each label (silence; the facilitator's
// invitation within 1 s), with a 95% interval over the dataset's time blocks. On a held-out dataset it says
// whether the observation token the denoiser attends to carries the cue, apart from whether the policy acts
// on it. A checkpoint with the invitation decision (model.invitation_decision) has its decision head scored
// the same way, with its mean probability where an invitation is coming and where not (its calibration: the
// policy invites at that rate).
//   score_auxiliary_head --checkpoint DIR --dataset FILE.h5 [--split all|train|eval]
#include <cstdio>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/roc_auc.h"
#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/tool/libtorch_errors.h"
#include "diffusion_facilitator/learning/training/batch_tensors.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"
#include "diffusion_facilitator/learning/training/speaking_state_labels.h"

using namespace diffusion_facilitator;

namespace {

int scoreAuxiliaryHead(int argc, char** argv) {
  CommandLine cli(
      "score_auxiliary_head",
      "Prints the ROC AUC of a checkpoint's auxiliary head for each speaking-state label (silence,\n"
      "an invitation within 1 s) on a dataset of simulated sessions, with a 95% block-bootstrap\n"
      "interval; 0.5 is chance.",
      {{"checkpoint", "checkpoint folder trained with model.auxiliary_weight > 0 or model.invitation_decision", ""},
       {"dataset", "dataset file (.h5) of simulated sessions, e.g. a held-out one", ""},
       {"split", "all (every sample), train or eval", "all"}});
  cli.withoutConfig();
  if (!cli.parse(argc, argv)) return 0;
  const std::string folder = cli.require("checkpoint"), split_name = cli.get("split");
  if (split_name != "all" && split_name != "train" && split_name != "eval")
    throw UsageError("option --split: all, train or eval, given '" + split_name + "'");
  const CheckpointInfo info = readCheckpointInfo(folder);
  const bool auxiliary = info.model.auxiliary_weight > 0.0, decision = info.model.invitation_decision;
  if (!auxiliary && !decision)
    throw UsageError(folder +
                     " was trained without an auxiliary head (model.auxiliary_weight 0) and without the invitation "
                     "decision (model.invitation_decision false)");
  const DatasetReader dataset(cli.require("dataset"));
  if (dataset.spec().conditioning != info.spec.conditioning || dataset.spec().history != info.spec.history ||
      dataset.spec().history_stride != info.spec.history_stride)
    throw UsageError(dataset.path() + " observes otherwise than the checkpoint (conditioning, history)");
  torch::set_num_threads(1);
  PolicyNetwork network(info.model);
  loadCheckpointWeights(folder, info, network);
  network->eval();
  const torch::Tensor labels = speakingStateLabels(dataset, info.model.invitationLabelLead());
  const std::vector<std::int64_t> rows = dataset.samples(split_name == "all"     ? DatasetSplit::kAll
                                                         : split_name == "train" ? DatasetSplit::kTrain
                                                                                 : DatasetSplit::kEval);
  if (rows.empty()) throw InputError(dataset.path() + ": no samples in split " + split_name);
  const BatchNormalizer normalizer(info.normalization, info.spec, info.model.action_transform);
  torch::NoGradGuard no_grad;
  std::vector<std::vector<double>> scores(kSpeakingStateLabels);
  std::vector<double> decided;  // the decision head's probability, per row
  for (std::size_t begin = 0; begin < rows.size(); begin += 256) {
    const std::vector<std::int64_t> part(
        rows.begin() + static_cast<std::ptrdiff_t>(begin),
        rows.begin() + static_cast<std::ptrdiff_t>(std::min(rows.size(), begin + 256)));
    const DatasetBatch batch = dataset.read(part);
    const torch::Tensor observation =
        normalizer.observationTensor(batch.images, batch.features, static_cast<std::int64_t>(part.size()), torch::kCPU);
    if (auxiliary) {
      const torch::Tensor logits = network->auxiliaryLogits(observation).to(torch::kDouble).contiguous();
      for (std::int64_t k = 0; k < kSpeakingStateLabels; ++k)
        for (std::int64_t i = 0; i < logits.size(0); ++i) scores[k].push_back(logits[i][k].item<double>());
    }
    if (decision) {
      const torch::Tensor p = network->invitationProbability(observation).to(torch::kDouble).contiguous();
      for (std::int64_t i = 0; i < p.size(0); ++i) decided.push_back(p[i].item<double>());
    }
  }
  std::vector<std::int64_t> blocks;
  for (std::int64_t r : rows) blocks.push_back(dataset.frames().block[static_cast<std::size_t>(r)]);
  const auto truthOf = [&](std::int64_t label, std::int64_t* positives) {
    std::vector<bool> truth;
    *positives = 0;
    for (std::int64_t r : rows) {
      truth.push_back(labels[r][label].item<float>() > 0.5f);
      *positives += truth.back() ? 1 : 0;
    }
    return truth;
  };
  std::printf("%s on %s (%zu samples, split %s): ROC AUC, 95%% interval over time blocks\n", folder.c_str(),
              dataset.path().c_str(), rows.size(), split_name.c_str());
  // The invitation label's name says its lead (model.invitation_decision_lead_s; 1 s by default).
  const auto nameOf = [&](std::int64_t k) {
    if (k != kInvitationComingLabel) return std::string(kSpeakingStateLabelNames[k]);
    char name[48];
    std::snprintf(name, sizeof(name), "invitation within %g s", info.model.invitationLabelLead());
    return std::string(name);
  };
  for (std::int64_t k = 0; auxiliary && k < kSpeakingStateLabels; ++k) {
    std::int64_t positives = 0;
    const std::vector<bool> truth = truthOf(k, &positives);
    const Interval auc = blockBootstrapAuc(scores[k], truth, blocks);
    std::printf("  auxiliary head, %-22s positives %5.1f%%  AUC %s\n", nameOf(k).c_str(),
                100.0 * static_cast<double>(positives) / rows.size(), formatInterval(auc, 2).c_str());
  }
  if (decision) {
    std::int64_t positives = 0;
    const std::vector<bool> truth = truthOf(kInvitationComingLabel, &positives);
    double at_positives = 0.0, elsewhere = 0.0;
    for (std::size_t i = 0; i < truth.size(); ++i) (truth[i] ? at_positives : elsewhere) += decided[i];
    const Interval auc = blockBootstrapAuc(decided, truth, blocks);
    std::printf(
        "  invitation decision, %-17s positives %5.1f%%  AUC %s  mean probability %.3f where coming, %.3f "
        "elsewhere\n",
        nameOf(kInvitationComingLabel).c_str(), 100.0 * static_cast<double>(positives) / rows.size(),
        formatInterval(auc, 2).c_str(), positives > 0 ? at_positives / static_cast<double>(positives) : 0.0,
        static_cast<double>(truth.size()) > positives
            ? elsewhere / static_cast<double>(static_cast<std::int64_t>(truth.size()) - positives)
            : 0.0);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return runTool("score_auxiliary_head", withLibtorchErrors<scoreAuxiliaryHead>, argc, argv);
}
