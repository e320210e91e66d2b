#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <locale>
#include <map>
#include <random>
#include <sstream>

#include "core/evaluation/bootstrap_sampling.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

using bootstrap::checkOptions;
using bootstrap::quantile;
using bootstrap::uniformIndex;

// Finite values summed per block, the form every resample draws from.
struct BlockTable {
  double shift = 0.0;  // sums are of deviations from the first value: better conditioned, exact for a constant
  std::vector<double> sum;
  std::vector<std::int64_t> count;
  double mean = std::numeric_limits<double>::quiet_NaN();
};

BlockTable tabulate(const std::vector<double>& values, const std::vector<std::int64_t>& blocks) {
  BlockTable t;
  if (values.empty()) return t;
  t.shift = values.front();
  std::map<std::int64_t, std::size_t> block_index;  // sorted ids: the draw does not depend on row order
  for (std::int64_t id : blocks) block_index.emplace(id, 0);
  std::size_t next = 0;
  for (auto& entry : block_index) entry.second = next++;
  t.sum.assign(block_index.size(), 0.0);
  t.count.assign(block_index.size(), 0);
  double total = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::size_t b = block_index[blocks[i]];
    t.sum[b] += values[i] - t.shift;
    ++t.count[b];
    total += values[i] - t.shift;
  }
  t.mean = t.shift + total / static_cast<double>(values.size());
  return t;
}

// The mean of one resample: as many blocks as there are, drawn with replacement.
double resampledMean(const BlockTable& t, std::mt19937_64& rng) {
  const std::uint64_t block_total = t.sum.size();
  double sum = 0.0;
  std::int64_t count = 0;
  for (std::uint64_t k = 0; k < block_total; ++k) {
    const std::uint64_t b = uniformIndex(rng, block_total);
    sum += t.sum[b];
    count += t.count[b];
  }
  return t.shift + sum / static_cast<double>(count);
}

void setPercentiles(std::vector<double>& statistics, double level, Interval& result) {
  std::sort(statistics.begin(), statistics.end());
  result.low = quantile(statistics, (1.0 - level) / 2.0);
  result.high = quantile(statistics, (1.0 + level) / 2.0);
}

// The bootstrap proper, on values already known to be finite.
Interval bootstrapFinite(const std::vector<double>& values, const std::vector<std::int64_t>& blocks, int resamples,
                         std::uint64_t seed, double level) {
  Interval result;
  result.count = static_cast<std::int64_t>(values.size());
  if (values.empty()) return result;
  const BlockTable table = tabulate(values, blocks);
  result.mean = table.mean;
  if (table.sum.size() == 1) {  // every resample is the one block: degenerate interval
    result.low = result.high = result.mean;
    return result;
  }
  std::mt19937_64 rng(seed);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& mean : means) mean = resampledMean(table, rng);
  setPercentiles(means, level, result);
  return result;
}

// Drops the non-finite values (and their block ids) after checking that there is one id per value.
void keepFinite(const std::vector<double>& values, const std::vector<std::int64_t>& blocks, const std::string& what,
                std::vector<double>& finite_values, std::vector<std::int64_t>& finite_blocks) {
  if (values.size() != blocks.size())
    throw InputError(what + ": " + std::to_string(values.size()) + " values but " + std::to_string(blocks.size()) +
                     " block ids (one per value expected)");
  finite_values.reserve(values.size());
  finite_blocks.reserve(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) continue;
    finite_values.push_back(values[i]);
    finite_blocks.push_back(blocks[i]);
  }
}

std::string formatNumber(double value, int decimals) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out.setf(std::ios::fixed);
  out.precision(decimals);
  out << value;
  std::string text = out.str();
  if (!text.empty() && text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

}  // namespace

Interval blockBootstrapMean(const std::vector<double>& values, const std::vector<std::int64_t>& blocks, int resamples,
                            std::uint64_t seed, double level) {
  std::vector<double> finite_values;
  std::vector<std::int64_t> finite_blocks;
  keepFinite(values, blocks, "block bootstrap", finite_values, finite_blocks);
  checkOptions(resamples, level);
  return bootstrapFinite(finite_values, finite_blocks, resamples, seed, level);
}

Interval pairedBlockBootstrapDifference(const std::vector<double>& a, const std::vector<double>& b,
                                        const std::vector<std::int64_t>& blocks, int resamples, std::uint64_t seed,
                                        double level) {
  if (a.size() != b.size() || a.size() != blocks.size())
    throw InputError("paired block bootstrap: " + std::to_string(a.size()) + " values of a, " +
                     std::to_string(b.size()) + " of b and " + std::to_string(blocks.size()) +
                     " block ids (one each per row expected)");
  checkOptions(resamples, level);
  std::vector<double> differences;
  std::vector<std::int64_t> difference_blocks;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i])) continue;
    const double d = a[i] - b[i];
    if (!std::isfinite(d)) continue;  // overflow of two huge finite values
    differences.push_back(d);
    difference_blocks.push_back(blocks[i]);
  }
  return bootstrapFinite(differences, difference_blocks, resamples, seed, level);
}

Interval independentBlockBootstrapDifference(const std::vector<double>& a, const std::vector<std::int64_t>& blocks_a,
                                             const std::vector<double>& b, const std::vector<std::int64_t>& blocks_b,
                                             int resamples, std::uint64_t seed, double level) {
  std::vector<double> finite_a, finite_b;
  std::vector<std::int64_t> finite_blocks_a, finite_blocks_b;
  keepFinite(a, blocks_a, "independent block bootstrap (a)", finite_a, finite_blocks_a);
  keepFinite(b, blocks_b, "independent block bootstrap (b)", finite_b, finite_blocks_b);
  checkOptions(resamples, level);
  Interval result;
  if (finite_a.empty() || finite_b.empty()) return result;
  result.count = static_cast<std::int64_t>(finite_a.size() + finite_b.size());
  const BlockTable table_a = tabulate(finite_a, finite_blocks_a), table_b = tabulate(finite_b, finite_blocks_b);
  result.mean = table_a.mean - table_b.mean;
  std::mt19937_64 rng(seed);
  std::vector<double> differences(static_cast<std::size_t>(resamples));
  for (double& d : differences) {
    const double mean_a = resampledMean(table_a, rng);
    d = mean_a - resampledMean(table_b, rng);
  }
  setPercentiles(differences, level, result);
  return result;
}

std::string formatInterval(const Interval& interval, int decimals) {
  if (decimals < 0 || decimals > 17)
    throw ConfigError("formatInterval: decimals must be in 0..17, got " + std::to_string(decimals));
  return formatNumber(interval.mean, decimals) + " [" + formatNumber(interval.low, decimals) + ", " +
         formatNumber(interval.high, decimals) + "]";
}

}  // namespace diffusion_facilitator
