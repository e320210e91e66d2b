#include "diffusion_facilitator/core/evaluation/roc_auc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <string>

#include "core/evaluation/bootstrap_sampling.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The AUC with each row counted `weight` times (a resample's multiplicities), rows given in ascending score:
// every positive gains the weight of the negatives below it, and half that of the negatives tied with it.
double weightedAuc(const std::vector<double>& sorted_scores, const std::vector<bool>& sorted_labels,
                   const std::vector<double>& weight) {
  double negatives_below = 0.0, pairs = 0.0, positives = 0.0, negatives = 0.0;
  for (std::size_t i = 0; i < sorted_scores.size();) {
    std::size_t j = i;
    double tied_positives = 0.0, tied_negatives = 0.0;
    for (; j < sorted_scores.size() && sorted_scores[j] == sorted_scores[i]; ++j)
      (sorted_labels[j] ? tied_positives : tied_negatives) += weight[j];
    pairs += tied_positives * (negatives_below + 0.5 * tied_negatives);
    negatives_below += tied_negatives;
    positives += tied_positives;
    negatives += tied_negatives;
    i = j;
  }
  return positives > 0.0 && negatives > 0.0 ? pairs / (positives * negatives) : kNaN;
}

}  // namespace

Interval blockBootstrapAuc(const std::vector<double>& scores, const std::vector<bool>& labels,
                           const std::vector<std::int64_t>& blocks, int resamples, std::uint64_t seed, double level) {
  if (scores.size() != labels.size() || scores.size() != blocks.size())
    throw InputError("ROC AUC: " + std::to_string(scores.size()) + " scores, " + std::to_string(labels.size()) +
                     " labels and " + std::to_string(blocks.size()) + " block ids (one each per row expected)");
  bootstrap::checkOptions(resamples, level);
  // The finite rows in ascending score, and the block (numbered 0..B-1 by sorted id) of each.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (std::isfinite(scores[i])) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
  std::map<std::int64_t, std::size_t> block_index;
  for (std::size_t i : order) block_index.emplace(blocks[i], 0);
  std::size_t next = 0;
  for (auto& entry : block_index) entry.second = next++;
  std::vector<double> sorted_scores, ones(order.size(), 1.0);
  std::vector<bool> sorted_labels;
  std::vector<std::size_t> row_block;
  for (std::size_t i : order) {
    sorted_scores.push_back(scores[i]);
    sorted_labels.push_back(labels[i]);
    row_block.push_back(block_index[blocks[i]]);
  }
  Interval result;
  result.count = static_cast<std::int64_t>(order.size());
  result.mean = weightedAuc(sorted_scores, sorted_labels, ones);
  if (std::isnan(result.mean)) return result;
  if (block_index.size() == 1) {
    result.low = result.high = result.mean;
    return result;
  }
  std::mt19937_64 rng(seed);
  std::vector<double> drawn_blocks(block_index.size()), weight(order.size()), statistics;
  statistics.reserve(static_cast<std::size_t>(resamples));
  for (int r = 0; r < resamples; ++r) {
    double auc = kNaN;
    for (int attempt = 0; attempt < 100 && std::isnan(auc); ++attempt) {
      std::fill(drawn_blocks.begin(), drawn_blocks.end(), 0.0);
      for (std::size_t k = 0; k < drawn_blocks.size(); ++k)
        drawn_blocks[bootstrap::uniformIndex(rng, drawn_blocks.size())] += 1.0;
      for (std::size_t i = 0; i < weight.size(); ++i) weight[i] = drawn_blocks[row_block[i]];
      auc = weightedAuc(sorted_scores, sorted_labels, weight);
    }
    if (std::isnan(auc)) return result;  // positives too rare to resample: no interval
    statistics.push_back(auc);
  }
  std::sort(statistics.begin(), statistics.end());
  result.low = bootstrap::quantile(statistics, (1.0 - level) / 2.0);
  result.high = bootstrap::quantile(statistics, (1.0 + level) / 2.0);
  return result;
}

}  // namespace diffusion_facilitator
