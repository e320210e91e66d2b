// Confidence intervals for evaluation means by a block bootstrap.
//
// Evaluation rows are video frames, and adjacent frames are near-copies: resampling rows one by one would
// treat hundreds of near-duplicates as independent evidence and give intervals far too narrow. Rows are
// therefore resampled in whole contiguous time blocks (e.g. the blocks of timeBlockSplit): each resample
// draws, with replacement, as many blocks as there are, and takes the mean over all values in the drawn
// blocks (so blocks of unequal size are fine; a block drawn twice counts twice). The interval is the
// percentile interval of the resampled means; `mean` is the plain mean over all values, not the mean of
// the resamples.
//
// Non-finite values (e.g. a metric that was NaN because no joint was valid) are skipped, and a block whose
// values are all non-finite is no block at all (it would only make empty resamples). With a single block
// every resample is that block, so low = high = mean: a degenerate interval that says the data cannot
// measure its own uncertainty, not that it is exact. With no finite value everything is NaN, count 0.
//
// Results are deterministic for a seed and the same on every platform: the generator is std::mt19937_64
// (its output is fixed by the standard) and block indices come from an own unbiased integer-to-range
// mapping, not std::uniform_int_distribution, whose output differs between standard libraries.
//
// Throws InputError if values and blocks differ in length, ConfigError for resamples < 1 or a level
// outside (0, 1).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace diffusion_facilitator {

struct Interval {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
  std::int64_t count = 0;  // finite values (rows) used
};

// Mean of the finite values with a `level` percentile interval from `resamples` block-bootstrap
// resamples; blocks[i] is the time block of values[i] (any ids; only equality matters).
Interval blockBootstrapMean(const std::vector<double>& values, const std::vector<std::int64_t>& blocks,
                            int resamples = 2000, std::uint64_t seed = 0, double level = 0.95);

// Paired comparison of two policies on the same rows: the mean of a[i] - b[i] over the rows where both are
// finite, with the same block resampling (so the shared difficulty of a row cancels out). count = rows
// where both are finite. Throws InputError if a, b and blocks differ in length.
Interval pairedBlockBootstrapDifference(const std::vector<double>& a, const std::vector<double>& b,
                                        const std::vector<std::int64_t>& blocks, int resamples = 2000,
                                        std::uint64_t seed = 0, double level = 0.95);

// Two samples that share no rows (two sets of moments, two recordings): the difference of their means,
// mean(a) - mean(b), each sample's blocks resampled on their own in every round. count = the finite values
// of both; with either sample empty everything is NaN, count 0. Throws InputError if a sample's values and
// block ids differ in length.
Interval independentBlockBootstrapDifference(const std::vector<double>& a, const std::vector<std::int64_t>& blocks_a,
                                             const std::vector<double>& b, const std::vector<std::int64_t>& blocks_b,
                                             int resamples = 2000, std::uint64_t seed = 0, double level = 0.95);

// "mean [low, high]" with `decimals` digits after the point, e.g. "2.381 [2.250, 2.512]"; a non-finite
// number is written "nan", "inf" or "-inf", and a value that rounds to zero never shows as "-0.000".
// Throws ConfigError for decimals outside 0..17.
std::string formatInterval(const Interval& interval, int decimals);

}  // namespace diffusion_facilitator
