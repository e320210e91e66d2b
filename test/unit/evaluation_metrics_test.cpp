#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/evaluation/displacement_metrics.h"

namespace diffusion_facilitator {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

Chunk makeChunk(Eigen::Index rows, Eigen::Index cols, float value = 0.0f) {
  return Chunk{Eigen::MatrixXf::Constant(rows, cols, value), Eigen::MatrixXf::Constant(rows, cols, value)};
}

// 3 steps x 2 joints. The prediction's errors (ex, ey) are 3-4-5-like so that every Euclidean error is exact:
//   step 1: joint 0 (3, 4) -> 5,   joint 1 (0, 1) -> 1
//   step 2: joint 0 (6, 8) -> 10,  joint 1 (30, 40) -> 50 but MASKED
//   step 3: joint 0 (0, 2) -> 2,   joint 1 (5, 12) -> 13
struct Example {
  Chunk truth, predicted;
  ChunkMask mask;
  Example() {
    truth.dx.resize(3, 2);
    truth.dy.resize(3, 2);
    truth.dx << 1, 2, 2, 4, 3, 6;
    truth.dy << 0, 0, 1, 1, 2, 2;
    Eigen::MatrixXf ex(3, 2), ey(3, 2);
    ex << 3, 0, 6, 30, 0, 5;
    ey << 4, 1, 8, 40, 2, 12;
    predicted.dx = truth.dx + ex;
    predicted.dy = truth.dy + ey;
    mask = ChunkMask::Ones(3, 2);
    mask(1, 1) = 0;
  }
};

TEST(DisplacementMetrics, HandComputedAdeFdeAndNextFrameSkipMaskedEntries) {
  const Example e;
  // Valid errors 5, 1, 10, 2, 13: the masked 50 neither counts nor counts as 0 (that would give 31 / 6).
  EXPECT_DOUBLE_EQ(averageDisplacementError(e.predicted, e.truth, e.mask, 3), 31.0 / 5.0);
  EXPECT_DOUBLE_EQ(averageDisplacementError(e.predicted, e.truth, e.mask, 2), 16.0 / 3.0);
  EXPECT_DOUBLE_EQ(averageDisplacementError(e.predicted, e.truth, e.mask, 1), 3.0);
  EXPECT_DOUBLE_EQ(finalDisplacementError(e.predicted, e.truth, e.mask, 3), 7.5);
  EXPECT_DOUBLE_EQ(finalDisplacementError(e.predicted, e.truth, e.mask, 2), 10.0);  // not 5 (zero) nor 30
  EXPECT_DOUBLE_EQ(finalDisplacementError(e.predicted, e.truth, e.mask, 1), 3.0);
  EXPECT_DOUBLE_EQ(nextFrameError(e.predicted, e.truth, e.mask), 3.0);
  // Without the mask the masked entry would count.
  const ChunkMask all = ChunkMask::Ones(3, 2);
  EXPECT_DOUBLE_EQ(finalDisplacementError(e.predicted, e.truth, all, 2), 30.0);
  EXPECT_DOUBLE_EQ(averageDisplacementError(e.predicted, e.truth, all, 3), 81.0 / 6.0);
}

TEST(DisplacementMetrics, NaNWhenNothingIsValid) {
  const Example e;
  const ChunkMask none = ChunkMask::Zero(3, 2);
  EXPECT_TRUE(std::isnan(averageDisplacementError(e.predicted, e.truth, none, 3)));
  EXPECT_TRUE(std::isnan(finalDisplacementError(e.predicted, e.truth, none, 2)));
  EXPECT_TRUE(std::isnan(nextFrameError(e.predicted, e.truth, none)));
  EXPECT_TRUE(std::isnan(bestOfKAde({e.predicted, e.truth}, e.truth, none, 3)));
  EXPECT_TRUE(std::isnan(bestOfKFde({e.predicted, e.truth}, e.truth, none, 3)));
  // Only the last step's row masked: FDE there is NaN while the ADE still has values.
  ChunkMask last_missing = ChunkMask::Ones(3, 2);
  last_missing.row(2).setZero();
  EXPECT_TRUE(std::isnan(finalDisplacementError(e.predicted, e.truth, last_missing, 3)));
  EXPECT_DOUBLE_EQ(averageDisplacementError(e.predicted, e.truth, last_missing, 3), 66.0 / 4.0);
}

TEST(DisplacementMetrics, NonFiniteTruthMustBeMaskedAndNonFinitePredictionPropagates) {
  Example e;
  e.truth.dx(1, 1) = std::numeric_limits<float>::quiet_NaN();  // masked: ignored
  EXPECT_DOUBLE_EQ(averageDisplacementError(e.predicted, e.truth, e.mask, 3), 31.0 / 5.0);
  e.truth.dy(0, 0) = std::numeric_limits<float>::quiet_NaN();  // valid: a caller error
  EXPECT_THROW(averageDisplacementError(e.predicted, e.truth, e.mask, 3), InputError);
  Example d;
  d.predicted.dx(0, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isnan(nextFrameError(d.predicted, d.truth, d.mask)));
  EXPECT_TRUE(std::isnan(bestOfKFde({d.truth, d.predicted}, d.truth, d.mask, 1)));
}

TEST(DisplacementMetrics, BestOfKPicksTheClosestSample) {
  const Example e;
  Chunk far = e.truth;
  far.dx.array() += 100.0f;
  Chunk close = e.truth;
  close.dx.array() += 1.0f;    // error 1 everywhere
  Chunk late_close = e.truth;  // far early, exact at step 3: the best FDE at step 3, not the best ADE
  late_close.dy.topRows(2).array() += 40.0f;
  const std::vector<Chunk> samples = {e.predicted, far, close, late_close};
  EXPECT_DOUBLE_EQ(bestOfKAde(samples, e.truth, e.mask, 3), 1.0);
  EXPECT_DOUBLE_EQ(bestOfKFde(samples, e.truth, e.mask, 1), 1.0);
  EXPECT_DOUBLE_EQ(bestOfKFde(samples, e.truth, e.mask, 3), 0.0);
  EXPECT_DOUBLE_EQ(bestOfKAde({far, e.predicted}, e.truth, e.mask, 3), 31.0 / 5.0);
  EXPECT_DOUBLE_EQ(bestOfKAde({e.predicted}, e.truth, e.mask, 2), 16.0 / 3.0);
  EXPECT_THROW(bestOfKAde({}, e.truth, e.mask, 3), InputError);
  EXPECT_THROW(bestOfKFde({e.predicted, makeChunk(3, 3)}, e.truth, e.mask, 3), InputError);
}

TEST(DisplacementMetrics, AveragePairwiseDistanceByHand) {
  const Chunk zero = makeChunk(3, 2);
  Chunk other = makeChunk(3, 2);
  // Distances to `zero`: step 1: 5, 0; step 2: 10, 1; step 3: 13, 0.
  other.dx << 3, 0, 6, 1, 5, 0;
  other.dy << 4, 0, 8, 0, 12, 0;
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({zero, other}, 2), 16.0 / 4.0);
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({zero, other}, 3), 29.0 / 6.0);
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({other, zero}, 3), 29.0 / 6.0);
  // Three samples: pairs (zero, other) = 4, (zero, zero) = 0, (other, zero) = 4.
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({zero, other, zero}, 2), 8.0 / 3.0);
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({other}, 3), 0.0);
  EXPECT_THROW(averagePairwiseDistance({}, 1), InputError);
  EXPECT_THROW(averagePairwiseDistance({zero, makeChunk(2, 2)}, 1), InputError);
  EXPECT_THROW(averagePairwiseDistance({zero, other}, 4), InputError);
  EXPECT_THROW(averagePairwiseDistance({zero}, 0), InputError);
}

TEST(DisplacementMetrics, MeanChunkIsElementWise) {
  Chunk a = makeChunk(2, 3), b = makeChunk(2, 3), c = makeChunk(2, 3);
  a.dx << 1, 2, 3, 4, 5, 6;
  b.dx << 3, 2, 1, 0, -1, -2;
  c.dx << 2, 2, 2, 2, 2, 8;
  a.dy.setConstant(1.0f);
  b.dy.setConstant(2.0f);
  c.dy.setConstant(6.0f);
  const Chunk m = meanChunk({a, b, c});
  ASSERT_EQ(m.dx.rows(), 2);
  ASSERT_EQ(m.dx.cols(), 3);
  Eigen::MatrixXf expected_dx(2, 3);
  expected_dx << 2, 2, 2, 2, 2, 4;
  EXPECT_TRUE(m.dx.isApprox(expected_dx)) << m.dx;
  EXPECT_TRUE(m.dy.isApprox(Eigen::MatrixXf::Constant(2, 3, 3.0f))) << m.dy;
  const Chunk single = meanChunk({a});
  EXPECT_EQ(single.dx, a.dx);
  EXPECT_THROW(meanChunk({}), InputError);
  EXPECT_THROW(meanChunk({a, makeChunk(3, 2)}), InputError);
}

TEST(DisplacementMetrics, ShapeAndStepErrors) {
  const Example e;
  EXPECT_THROW(averageDisplacementError(makeChunk(3, 3), e.truth, e.mask, 1), InputError);
  EXPECT_THROW(averageDisplacementError(makeChunk(2, 2), e.truth, e.mask, 1), InputError);
  EXPECT_THROW(finalDisplacementError(e.predicted, e.truth, ChunkMask::Ones(3, 1), 1), InputError);
  EXPECT_THROW(finalDisplacementError(e.predicted, e.truth, ChunkMask::Ones(2, 2), 1), InputError);
  Chunk ragged = e.predicted;
  ragged.dy.resize(3, 1);
  EXPECT_THROW(nextFrameError(ragged, e.truth, e.mask), InputError);
  EXPECT_THROW(nextFrameError(e.predicted, ragged, e.mask), InputError);
  EXPECT_THROW(averageDisplacementError(e.predicted, e.truth, e.mask, 0), InputError);
  EXPECT_THROW(averageDisplacementError(e.predicted, e.truth, e.mask, 4), InputError);
  EXPECT_THROW(finalDisplacementError(e.predicted, e.truth, e.mask, -1), InputError);
  EXPECT_THROW(finalDisplacementError(e.predicted, e.truth, e.mask, 4), InputError);
  EXPECT_THROW(bestOfKAde({e.predicted}, e.truth, e.mask, 4), InputError);
  EXPECT_THROW(nextFrameError(makeChunk(0, 2), makeChunk(0, 2), ChunkMask(0, 2)), InputError);  // no step 1
}

// ---- Block bootstrap -------------------------------------------------------------------------------------

// Standard normal draws that are the same on every platform (std::normal_distribution is not).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : rng_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;          // [0, 1)
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

std::vector<std::int64_t> blocksOf(std::size_t rows, std::size_t block_rows) {
  std::vector<std::int64_t> blocks(rows);
  for (std::size_t i = 0; i < rows; ++i) blocks[i] = static_cast<std::int64_t>(i / block_rows);
  return blocks;
}

std::vector<std::int64_t> rowIndex(std::size_t rows) { return blocksOf(rows, 1); }

TEST(BlockBootstrap, ConstantGivesZeroWidthInterval) {
  const std::vector<double> values(57, 0.1);
  const Interval interval = blockBootstrapMean(values, blocksOf(values.size(), 5));
  EXPECT_EQ(interval.mean, 0.1);
  EXPECT_EQ(interval.low, 0.1);
  EXPECT_EQ(interval.high, 0.1);
  EXPECT_EQ(interval.count, 57);
}

TEST(BlockBootstrap, IidNormalCoverageAndWidth) {
  const double mu = 3.0, sigma = 2.0;
  const std::size_t n = 200;
  const int experiments = 200;
  const std::vector<std::int64_t> blocks = blocksOf(n, 4);  // 50 blocks
  int covered = 0;
  double width_sum = 0.0;
  for (int e = 0; e < experiments; ++e) {
    Normal normal(1000 + static_cast<std::uint64_t>(e));
    std::vector<double> values(n);
    for (double& v : values) v = mu + sigma * normal();
    const Interval interval = blockBootstrapMean(values, blocks, 2000, static_cast<std::uint64_t>(e));
    ASSERT_EQ(interval.count, static_cast<std::int64_t>(n));
    ASSERT_LE(interval.low, interval.mean);
    ASSERT_GE(interval.high, interval.mean);
    if (interval.low <= mu && mu <= interval.high) ++covered;
    width_sum += interval.high - interval.low;
  }
  const double coverage = static_cast<double>(covered) / experiments;
  const double expected_width = 2.0 * 1.96 * sigma / std::sqrt(static_cast<double>(n));
  RecordProperty("coverage", std::to_string(coverage));
  RecordProperty("width_ratio", std::to_string(width_sum / experiments / expected_width));
  EXPECT_GE(coverage, 0.88);
  EXPECT_LE(coverage, 0.99);
  // The mean width over 200 experiments varies by well under 1%; a 90% interval would be 16% narrower.
  EXPECT_NEAR(width_sum / experiments, expected_width, 0.05 * expected_width);
}

TEST(BlockBootstrap, CorrelatedRowsGiveMuchWiderBlockIntervalThanPerRow) {
  // 10 blocks of 30 rows; each block a constant (sd 1) plus tiny noise: about 10 independent values, not 300.
  Normal normal(7);
  std::vector<double> values;
  for (int b = 0; b < 10; ++b) {
    const double level = normal();
    for (int r = 0; r < 30; ++r) values.push_back(level + 0.01 * normal());
  }
  const Interval block = blockBootstrapMean(values, blocksOf(values.size(), 30), 2000, 1);
  const Interval naive = blockBootstrapMean(values, rowIndex(values.size()), 2000, 1);
  EXPECT_DOUBLE_EQ(block.mean, naive.mean);
  const double block_width = block.high - block.low, naive_width = naive.high - naive.low;
  EXPECT_GT(block_width, 3.0 * naive_width) << "block " << block_width << ", per row " << naive_width;
}

TEST(BlockBootstrap, UnequalBlocksWeighRowsNotBlocks) {
  // Block 0: one row of 0; block 1: nine rows of 10. Resamples: {0,0} -> 0, {1,1} -> 10, {0,1} -> 90 / 10 = 9
  // (a mean of block means would give 5). Half of the resamples are {0,1}, so the central 2% is exactly 9.
  std::vector<double> values = {0.0};
  std::vector<std::int64_t> blocks = {0};
  for (int i = 0; i < 9; ++i) {
    values.push_back(10.0);
    blocks.push_back(1);
  }
  const Interval central = blockBootstrapMean(values, blocks, 2000, 3, 0.02);
  EXPECT_DOUBLE_EQ(central.mean, 9.0);
  EXPECT_DOUBLE_EQ(central.low, 9.0);
  EXPECT_DOUBLE_EQ(central.high, 9.0);
  const Interval wide = blockBootstrapMean(values, blocks, 2000, 3, 0.95);
  EXPECT_DOUBLE_EQ(wide.low, 0.0);
  EXPECT_DOUBLE_EQ(wide.high, 10.0);
}

TEST(BlockBootstrap, OneBlockIsDegenerate) {
  const std::vector<double> values = {1.0, 2.0, 6.0};
  const Interval interval = blockBootstrapMean(values, {4, 4, 4});
  EXPECT_DOUBLE_EQ(interval.mean, 3.0);
  EXPECT_EQ(interval.low, interval.mean);
  EXPECT_EQ(interval.high, interval.mean);
  EXPECT_EQ(interval.count, 3);
}

TEST(BlockBootstrap, NonFiniteValuesAreSkipped) {
  const std::vector<double> clean = {1.0, 2.0, 4.0, 3.0, 7.0, 5.0};
  const std::vector<std::int64_t> clean_blocks = {0, 0, 1, 1, 2, 2};
  const double inf = std::numeric_limits<double>::infinity();
  // The same rows with NaN / inf rows mixed in, and a block (id 9) that has nothing finite.
  const std::vector<double> dirty = {kNaN, 1.0, 2.0, 4.0, inf, 3.0, kNaN, -inf, 7.0, 5.0};
  const std::vector<std::int64_t> dirty_blocks = {0, 0, 0, 1, 1, 1, 9, 9, 2, 2};
  const Interval a = blockBootstrapMean(clean, clean_blocks, 500, 11);
  const Interval b = blockBootstrapMean(dirty, dirty_blocks, 500, 11);
  EXPECT_DOUBLE_EQ(a.mean, 22.0 / 6.0);
  EXPECT_EQ(b.count, 6);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  EXPECT_LT(b.low, b.high);
  const Interval none = blockBootstrapMean({kNaN, inf}, {0, 1});
  EXPECT_TRUE(std::isnan(none.mean));
  EXPECT_TRUE(std::isnan(none.low));
  EXPECT_TRUE(std::isnan(none.high));
  EXPECT_EQ(none.count, 0);
  const Interval empty = blockBootstrapMean({}, {});
  EXPECT_TRUE(std::isnan(empty.mean));
  EXPECT_EQ(empty.count, 0);
}

TEST(BlockBootstrap, SameSeedSameResultAndPinnedDraws) {
  Normal normal(5);
  std::vector<double> values(120);
  for (double& v : values) v = normal();
  const std::vector<std::int64_t> blocks = blocksOf(values.size(), 7);
  const Interval a = blockBootstrapMean(values, blocks, 300, 42);
  const Interval b = blockBootstrapMean(values, blocks, 300, 42);
  const Interval c = blockBootstrapMean(values, blocks, 300, 43);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  EXPECT_EQ(a.mean, c.mean);
  EXPECT_TRUE(a.low != c.low || a.high != c.high);
  // Block ids are only labels: renaming them (order preserved) changes nothing.
  std::vector<std::int64_t> renamed = blocks;
  for (auto& id : renamed) id = id * 1000 - 77;
  const Interval d = blockBootstrapMean(values, renamed, 300, 42);
  EXPECT_EQ(a.low, d.low);
  EXPECT_EQ(a.high, d.high);
  // Pinned result: std::mt19937_64's stream is fixed by the standard and the index mapping is our own, so
  // this must hold on every platform. Values 0..9, one block each, 3 resamples, level 0.5: the resample means
  // are 3.6, 3.8 and 4.6 (checked against an independent implementation of the standard's mt19937_64 and the
  // header's mapping), so the 25% and 75% quantiles are 3.7 and 4.2.
  std::vector<double> ramp(10);
  for (int i = 0; i < 10; ++i) ramp[static_cast<std::size_t>(i)] = i;
  const Interval pinned = blockBootstrapMean(ramp, rowIndex(ramp.size()), 3, 2024, 0.5);
  EXPECT_DOUBLE_EQ(pinned.mean, 4.5);
  EXPECT_DOUBLE_EQ(pinned.low, 3.7);
  EXPECT_DOUBLE_EQ(pinned.high, 4.2);
}

TEST(BlockBootstrap, PairedDifference) {
  Normal normal(9);
  std::vector<double> a(150);
  for (double& v : a) v = 5.0 + normal();
  const std::vector<std::int64_t> blocks = blocksOf(a.size(), 10);
  const Interval same = pairedBlockBootstrapDifference(a, a, blocks);
  EXPECT_EQ(same.mean, 0.0);
  EXPECT_EQ(same.low, 0.0);
  EXPECT_EQ(same.high, 0.0);
  EXPECT_EQ(same.count, 150);

  // b = a - 0.5 + small noise: a's row-to-row spread (sd 1) is shared and cancels in the pairing.
  // The noise is centred so that the sample's mean difference is 0.5 and the interval must bracket it.
  std::vector<double> noise(a.size());
  double noise_mean = 0.0;
  for (double& v : noise) noise_mean += (v = 0.05 * normal()) / static_cast<double>(noise.size());
  std::vector<double> b(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) b[i] = a[i] - 0.5 + (noise[i] - noise_mean);
  const Interval diff = pairedBlockBootstrapDifference(a, b, blocks);
  EXPECT_NEAR(diff.mean, 0.5, 1e-9);
  EXPECT_LT(diff.low, 0.5);
  EXPECT_GT(diff.high, 0.5);
  const Interval alone = blockBootstrapMean(a, blocks);
  EXPECT_LT(diff.high - diff.low, 0.2 * (alone.high - alone.low));

  // Rows where either side is not finite are dropped from both.
  std::vector<double> a2 = a, b2 = b;
  a2[3] = kNaN;
  b2[40] = std::numeric_limits<double>::infinity();
  const Interval dropped = pairedBlockBootstrapDifference(a2, b2, blocks);
  EXPECT_EQ(dropped.count, 148);
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (i != 3 && i != 40) sum += a[i] - b[i];
  EXPECT_NEAR(dropped.mean, sum / 148.0, 1e-12);
}

TEST(BlockBootstrap, IndependentDifferenceCoverageAndWidth) {
  // Two samples that share no rows (the invitations and the control moments of invitation_reach.h): each is
  // resampled on its own, so the interval's width is that of the difference of two independent means,
  // 2 x 1.96 x sqrt(sa^2 / na + sb^2 / nb).
  const double mu_a = 1.0, mu_b = 0.4, sigma_a = 1.0, sigma_b = 2.0;
  const std::size_t na = 60, nb = 240;
  const int experiments = 150;
  int covered = 0;
  double width_sum = 0.0;
  for (int e = 0; e < experiments; ++e) {
    Normal normal(7000 + static_cast<std::uint64_t>(e));
    std::vector<double> a(na), b(nb);
    for (double& v : a) v = mu_a + sigma_a * normal();
    for (double& v : b) v = mu_b + sigma_b * normal();
    const Interval d =
        independentBlockBootstrapDifference(a, rowIndex(na), b, rowIndex(nb), 2000, static_cast<std::uint64_t>(e));
    ASSERT_EQ(d.count, static_cast<std::int64_t>(na + nb));
    ASSERT_NEAR(d.mean, blockBootstrapMean(a, rowIndex(na)).mean - blockBootstrapMean(b, rowIndex(nb)).mean, 1e-12);
    ASSERT_LE(d.low, d.mean);
    ASSERT_GE(d.high, d.mean);
    if (d.low <= mu_a - mu_b && mu_a - mu_b <= d.high) ++covered;
    width_sum += d.high - d.low;
  }
  const double coverage = static_cast<double>(covered) / experiments;
  const double expected_width = 2.0 * 1.96 * std::sqrt(sigma_a * sigma_a / na + sigma_b * sigma_b / nb);
  EXPECT_GE(coverage, 0.87);
  EXPECT_LE(coverage, 0.99);
  EXPECT_NEAR(width_sum / experiments, expected_width, 0.06 * expected_width);
  // Constant samples: the exact difference, zero width; an empty sample: nothing to compare.
  const Interval constant = independentBlockBootstrapDifference({1.0, 1.0, 1.0}, {0, 1, 2}, {0.0, 0.0}, {0, 1});
  EXPECT_EQ(constant.mean, 1.0);
  EXPECT_EQ(constant.low, 1.0);
  EXPECT_EQ(constant.high, 1.0);
  const Interval empty = independentBlockBootstrapDifference({1.0, kNaN}, {0, 1}, {}, {});
  EXPECT_EQ(empty.count, 0);
  EXPECT_TRUE(std::isnan(empty.mean) && std::isnan(empty.low) && std::isnan(empty.high));
  // Non-finite values are dropped from their own sample only.
  const Interval skipped = independentBlockBootstrapDifference({2.0, kNaN, 4.0}, {0, 1, 2}, {1.0}, {0});
  EXPECT_EQ(skipped.count, 3);
  EXPECT_DOUBLE_EQ(skipped.mean, 2.0);
  EXPECT_THROW(independentBlockBootstrapDifference({1.0, 2.0}, {0}, {1.0}, {0}), InputError);
  EXPECT_THROW(independentBlockBootstrapDifference({1.0}, {0}, {1.0}, {0, 1}), InputError);
  EXPECT_THROW(independentBlockBootstrapDifference({1.0}, {0}, {1.0}, {0}, 0), ConfigError);
}

TEST(BlockBootstrap, InputAndOptionErrors) {
  EXPECT_THROW(blockBootstrapMean({1.0, 2.0}, {0}), InputError);
  EXPECT_THROW(pairedBlockBootstrapDifference({1.0, 2.0}, {1.0}, {0, 1}), InputError);
  EXPECT_THROW(pairedBlockBootstrapDifference({1.0, 2.0}, {1.0, 2.0}, {0}), InputError);
  EXPECT_THROW(blockBootstrapMean({1.0, 2.0}, {0, 1}, 0), ConfigError);
  EXPECT_THROW(blockBootstrapMean({1.0, 2.0}, {0, 1}, 100, 0, 1.0), ConfigError);
  EXPECT_THROW(blockBootstrapMean({1.0, 2.0}, {0, 1}, 100, 0, 0.0), ConfigError);
  EXPECT_THROW(pairedBlockBootstrapDifference({1.0}, {1.0}, {0}, 100, 0, kNaN), ConfigError);
}

TEST(BlockBootstrap, FormatInterval) {
  Interval interval;
  interval.mean = 2.3814;
  interval.low = 2.2501;
  interval.high = 2.5119;
  interval.count = 10;
  EXPECT_EQ(formatInterval(interval, 3), "2.381 [2.250, 2.512]");
  EXPECT_EQ(formatInterval(interval, 1), "2.4 [2.3, 2.5]");
  EXPECT_EQ(formatInterval(interval, 0), "2 [2, 3]");
  interval.mean = -0.0001;
  interval.low = -1.26;
  interval.high = 0.0004;
  EXPECT_EQ(formatInterval(interval, 3), "0.000 [-1.260, 0.000]");
  EXPECT_EQ(formatInterval(Interval{}, 2), "nan [nan, nan]");
  interval.high = std::numeric_limits<double>::infinity();
  EXPECT_EQ(formatInterval(interval, 1), "0.0 [-1.3, inf]");
  EXPECT_THROW(formatInterval(interval, -1), ConfigError);
}

}  // namespace
}  // namespace diffusion_facilitator
