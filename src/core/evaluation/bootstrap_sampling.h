// What the bootstrap intervals of block_bootstrap.h and distribution_distance.h share: the platform-independent
// draw of a block, the percentile of the resampled statistics, and the options' checks.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator::bootstrap {

// Uniform integer in [0, n), n >= 1, unbiased, identical on every platform: rejects the lowest
// 2^64 mod n outputs so that the remaining range is a whole multiple of n, then reduces modulo n.
inline std::uint64_t uniformIndex(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t threshold = (0 - n) % n;  // = 2^64 mod n
  for (;;) {
    const std::uint64_t x = rng();
    if (x >= threshold) return x % n;
  }
}

// Quantile of sorted values by linear interpolation between order statistics (R's type 7).
inline double quantile(const std::vector<double>& sorted, double q) {
  const double position = q * static_cast<double>(sorted.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  const double weight = position - static_cast<double>(below);
  return sorted[below] + weight * (sorted[above] - sorted[below]);
}

inline void checkOptions(int resamples, double level) {
  if (resamples < 1) throw ConfigError("bootstrap resamples must be >= 1, got " + std::to_string(resamples));
  if (!(level > 0.0 && level < 1.0))
    throw ConfigError("bootstrap confidence level must be in (0, 1), got " + std::to_string(level));
}

}  // namespace diffusion_facilitator::bootstrap
