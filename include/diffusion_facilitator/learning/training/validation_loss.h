// The loss a trainer reports after each epoch on rows it does not learn from, and on as many rows it learns
// from: the training loss of the network in eval mode and without gradient, split into its terms, with the
// diffusion's noise and the facilitator lags drawn the same way at every epoch, so two epochs differ only by
// the network. Why: the head's mean overfitted (docs/experiment.md, "The head's mean on its own encoder"),
// which only a separate evaluation of held-out rows against training rows showed; the gap between the two
// losses shows it at every epoch, for the epoch to stop at.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <torch/types.h>

#include "diffusion_facilitator/learning/model/policy_network.h"

namespace diffusion_facilitator {

class BatchNormalizer;
class DatasetReader;

// The facilitator lag as training draws it (TrainerOptions::facilitator_lag_share and _max_lag_frames), so
// the probe scores the rows as the network learns them; share 0: none.
struct ProbeLag {
  double share = 0.0;
  int max_frames = 0;
  bool mean_on_lagged_rows = false;  // TrainerOptions::mean_loss_rows "lagged": the mean head scores those only
};

class LossProbe {
 public:
  // At most `max_rows` of `rows` of `dataset` (evenly spaced, in order), each with a lag drawn once from
  // `seed`; with `labels` the speaking-state labels an auxiliary head needs (speaking_state_labels.h), the
  // invitation's of lead `invitation_lead_s`. Throws InputError when `rows` or `max_rows` is empty.
  LossProbe(const DatasetReader& dataset, const std::vector<std::int64_t>& rows, std::size_t max_rows,
            const ProbeLag& lag, bool labels, std::uint64_t seed, double invitation_lead_s = kInvitationLeadSeconds);

  std::size_t rows() const { return rows_.size(); }

  // The mean of each term over the rows (batches weighted by their rows); the auxiliary term is unweighted
  // by the labels' rarity. Leaves `network` in eval mode and seeds torch's generator (the trainer seeds it
  // again at every epoch, so training does not depend on whether a probe ran).
  LossParts measure(PolicyNetwork& network, const BatchNormalizer& normalizer, int batch_size,
                    const torch::Device& device) const;

 private:
  const DatasetReader* dataset_;
  std::vector<std::int64_t> rows_;
  std::vector<int> lags_;
  std::vector<std::int64_t> segment_start_;
  torch::Tensor labels_;  // undefined without an auxiliary head
  bool mean_on_lagged_rows_ = false;
  std::uint64_t seed_ = 0;
};

}  // namespace diffusion_facilitator
