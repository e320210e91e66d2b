#include "diffusion_facilitator/learning/training/validation_loss.h"

#include <torch/torch.h>

#include "diffusion_facilitator/core/dataset/facilitator_lag.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/training/batch_tensors.h"
#include "diffusion_facilitator/learning/training/speaking_state_labels.h"

namespace diffusion_facilitator {

LossProbe::LossProbe(const DatasetReader& dataset, const std::vector<std::int64_t>& rows, std::size_t max_rows,
                     const ProbeLag& lag, bool labels, std::uint64_t seed, double invitation_lead_s)
    : dataset_(&dataset), mean_on_lagged_rows_(lag.mean_on_lagged_rows), seed_(seed) {
  if (rows.empty() || max_rows == 0)
    throw InputError(dataset.path() + ": a loss probe needs rows (" + std::to_string(rows.size()) + " given, at most " +
                     std::to_string(max_rows) + ")");
  const std::size_t n = std::min(rows.size(), max_rows);
  rows_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) rows_.push_back(rows[i * rows.size() / n]);
  std::mt19937_64 rng(seed);
  lags_ = drawFacilitatorLags(n, lag.share, lag.max_frames, rng);
  if (lag.share > 0.0) segment_start_ = segmentStarts(dataset.frames());
  if (labels) labels_ = speakingStateLabels(dataset, invitation_lead_s);
}

LossParts LossProbe::measure(PolicyNetwork& network, const BatchNormalizer& normalizer, int batch_size,
                             const torch::Device& device) const {
  torch::NoGradGuard no_grad;
  network->eval();
  torch::manual_seed(seed_);
  LossParts sum;
  const std::size_t batch = static_cast<std::size_t>(batch_size);
  for (std::size_t begin = 0; begin < rows_.size(); begin += batch) {
    const std::size_t end = std::min(rows_.size(), begin + batch);
    const std::vector<std::int64_t> rows(rows_.begin() + static_cast<std::ptrdiff_t>(begin),
                                         rows_.begin() + static_cast<std::ptrdiff_t>(end));
    DatasetBatch read = dataset_->read(rows);
    torch::Tensor mean_rows;
    if (!segment_start_.empty()) {
      const std::vector<int> lags(lags_.begin() + static_cast<std::ptrdiff_t>(begin),
                                  lags_.begin() + static_cast<std::ptrdiff_t>(end));
      const std::vector<int> applied = lagFacilitator(read, dataset_->frames(), segment_start_, dataset_->spec(), lags);
      if (mean_on_lagged_rows_) mean_rows = torch::tensor(laggedRowFlags(applied)).to(device);
    }
    const BatchTensors t = normalizer.toTensors(read, device);
    const torch::Tensor labels =
        labels_.defined() ? labels_.index_select(0, torch::tensor(rows, torch::kLong)).to(device) : torch::Tensor();
    LossParts parts;
    network->loss(t.observation, t.actions, t.mask, labels, {}, mean_rows, &parts);
    const double weight = static_cast<double>(end - begin) / static_cast<double>(rows_.size());
    sum.chunk += weight * parts.chunk;
    sum.mean_head += weight * parts.mean_head;
    sum.auxiliary += weight * parts.auxiliary;
    sum.decision += weight * parts.decision;
  }
  return sum;
}

}  // namespace diffusion_facilitator
