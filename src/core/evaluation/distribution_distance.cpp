#include "diffusion_facilitator/core/evaluation/distribution_distance.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "core/evaluation/bootstrap_sampling.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

std::vector<double> finiteSorted(const std::vector<double>& values, const char* which) {
  std::vector<double> out;
  out.reserve(values.size());
  for (double v : values)
    if (std::isfinite(v)) out.push_back(v);
  if (out.empty()) throw InputError(std::string("Wasserstein distance: sample ") + which + " has no finite value");
  std::sort(out.begin(), out.end());
  return out;
}

// W1 of two sorted samples: the integral of |F_a - F_b| over the merged breakpoints.
double sortedWasserstein1(const std::vector<double>& a, const std::vector<double>& b) {
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double x = std::min(a.front(), b.front()), distance = 0.0;
  while (i < a.size() || j < b.size()) {
    const double next = j == b.size() || (i < a.size() && a[i] <= b[j]) ? a[i] : b[j];
    distance += std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb) * (next - x);
    x = next;
    while (i < a.size() && a[i] == x) ++i;
    while (j < b.size() && b[j] == x) ++j;
  }
  return distance;
}

// The finite values of a sample grouped by block, for redrawing whole blocks.
std::vector<std::vector<double>> byBlock(const std::vector<double>& values, const std::vector<std::int64_t>& blocks,
                                         const char* which) {
  if (values.size() != blocks.size())
    throw InputError(std::string("Wasserstein interval: sample ") + which + " has " + std::to_string(values.size()) +
                     " values but " + std::to_string(blocks.size()) + " block ids");
  std::map<std::int64_t, std::vector<double>> grouped;  // sorted ids: the draw does not depend on row order
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::isfinite(values[i])) grouped[blocks[i]].push_back(values[i]);
  std::vector<std::vector<double>> out;
  out.reserve(grouped.size());
  for (auto& entry : grouped) out.push_back(std::move(entry.second));
  if (out.empty()) throw InputError(std::string("Wasserstein interval: sample ") + which + " has no finite value");
  return out;
}

std::vector<double> redraw(const std::vector<std::vector<double>>& blocks, std::mt19937_64& rng) {
  std::vector<double> out;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const auto& block = blocks[bootstrap::uniformIndex(rng, blocks.size())];
    out.insert(out.end(), block.begin(), block.end());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

double wasserstein1(const std::vector<double>& a, const std::vector<double>& b) {
  return sortedWasserstein1(finiteSorted(a, "a"), finiteSorted(b, "b"));
}

Interval wasserstein1Interval(const std::vector<double>& a, const std::vector<std::int64_t>& blocks_a,
                              const std::vector<double>& b, const std::vector<std::int64_t>& blocks_b, int resamples,
                              std::uint64_t seed, double level) {
  bootstrap::checkOptions(resamples, level);
  const std::vector<std::vector<double>> grouped_a = byBlock(a, blocks_a, "a"), grouped_b = byBlock(b, blocks_b, "b");
  Interval result;
  result.mean = wasserstein1(a, b);
  result.count = static_cast<std::int64_t>(finiteSorted(a, "a").size() + finiteSorted(b, "b").size());
  std::mt19937_64 rng(seed);
  std::vector<double> distances(static_cast<std::size_t>(resamples));
  for (double& d : distances) d = sortedWasserstein1(redraw(grouped_a, rng), redraw(grouped_b, rng));
  std::sort(distances.begin(), distances.end());
  result.low = bootstrap::quantile(distances, (1.0 - level) / 2.0);
  result.high = bootstrap::quantile(distances, (1.0 + level) / 2.0);
  return result;
}

}  // namespace diffusion_facilitator
