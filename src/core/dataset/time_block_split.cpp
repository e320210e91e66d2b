#include "diffusion_facilitator/core/dataset/time_block_split.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

std::vector<std::uint8_t> timeBlockSplit(std::int64_t count, const TimeBlockSplitOptions& options) {
  if (options.block_frames < 1)
    throw ConfigError("dataset.block_frames must be >= 1, got " + std::to_string(options.block_frames));
  if (!(options.eval_fraction >= 0.0 && options.eval_fraction < 1.0))
    throw ConfigError("dataset.eval_fraction must be in [0, 1), got " + std::to_string(options.eval_fraction));
  std::vector<std::uint8_t> split(static_cast<std::size_t>(std::max<std::int64_t>(count, 0)), 0);
  if (count <= 0) return split;
  const std::int64_t blocks = (count + options.block_frames - 1) / options.block_frames;
  std::int64_t eval_blocks = std::llround(static_cast<double>(blocks) * options.eval_fraction);
  if (options.eval_fraction > 0.0 && blocks >= 2) eval_blocks = std::max<std::int64_t>(eval_blocks, 1);
  eval_blocks = std::min(eval_blocks, blocks - 1);
  std::vector<std::int64_t> order(static_cast<std::size_t>(blocks));
  std::iota(order.begin(), order.end(), 0);
  // Own Fisher-Yates: std::shuffle's result is not specified across standard libraries.
  std::mt19937_64 rng(options.seed);
  for (std::int64_t i = blocks - 1; i > 0; --i) {
    const std::int64_t j = static_cast<std::int64_t>(rng() % static_cast<std::uint64_t>(i + 1));
    std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
  }
  std::vector<std::uint8_t> block_is_eval(static_cast<std::size_t>(blocks), 0);
  for (std::int64_t k = 0; k < eval_blocks; ++k)
    block_is_eval[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = 1;
  for (std::int64_t i = 0; i < count; ++i)
    split[static_cast<std::size_t>(i)] = block_is_eval[static_cast<std::size_t>(i / options.block_frames)];
  return split;
}

}  // namespace diffusion_facilitator
