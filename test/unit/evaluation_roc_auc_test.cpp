// The ROC AUC with its block-bootstrap interval: exact on hand-made cases and against counting every pair,
// ties counted half, its interval covering the known AUC of simulated scores, and its input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/roc_auc.h"

using namespace diffusion_facilitator;

namespace {
// Every positive-negative pair: 1 when the positive scores higher, 1/2 when tied.
double pairCount(const std::vector<double>& s, const std::vector<bool>& y) {
  double pairs = 0.0, n = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = 0; j < s.size(); ++j)
      if (y[i] && !y[j]) {
        pairs += s[i] > s[j] ? 1.0 : (s[i] == s[j] ? 0.5 : 0.0);
        n += 1.0;
      }
  return pairs / n;
}
}  // namespace

TEST(RocAuc, HandMadeCases) {
  const std::vector<std::int64_t> blocks = {0, 0, 1, 1};
  EXPECT_DOUBLE_EQ(blockBootstrapAuc({0.1, 0.4, 0.35, 0.8}, {false, false, true, true}, blocks).mean, 0.75);
  EXPECT_DOUBLE_EQ(blockBootstrapAuc({0.1, 0.2, 0.3, 0.4}, {false, false, true, true}, blocks).mean, 1.0);
  EXPECT_DOUBLE_EQ(blockBootstrapAuc({0.4, 0.3, 0.2, 0.1}, {false, false, true, true}, blocks).mean, 0.0);
  EXPECT_DOUBLE_EQ(blockBootstrapAuc({1.0, 1.0, 1.0, 1.0}, {false, true, false, true}, blocks).mean, 0.5);
  // A non-finite score is left out; no positive at all gives NaN.
  const Interval skipped = blockBootstrapAuc({0.1, NAN, 0.35, 0.8}, {false, false, true, true}, blocks);
  EXPECT_DOUBLE_EQ(skipped.mean, 1.0);
  EXPECT_EQ(skipped.count, 3);
  EXPECT_TRUE(std::isnan(blockBootstrapAuc({0.1, 0.2}, {false, false}, {0, 1}).mean));
}

TEST(RocAuc, EqualsCountingEveryPairWithTies) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  std::vector<double> s;
  std::vector<bool> y;
  std::vector<std::int64_t> blocks;
  for (int i = 0; i < 400; ++i) {
    y.push_back(i % 5 == 0);
    s.push_back(std::round(4.0 * (normal(rng) + (y.back() ? 0.8 : 0.0))) / 4.0);  // rounded: many ties
    blocks.push_back(i / 20);
  }
  const Interval auc = blockBootstrapAuc(s, y, blocks, 500, 3);
  EXPECT_NEAR(auc.mean, pairCount(s, y), 1e-12);
  EXPECT_LT(auc.low, auc.mean);
  EXPECT_GT(auc.high, auc.mean);
}

TEST(RocAuc, IntervalCoversTheKnownAuc) {
  // Scores N(d, 1) for positives and N(0, 1) for negatives have AUC Phi(d / sqrt 2); rows come in blocks of 10
  // that share a block effect, which a row-by-row bootstrap would ignore.
  const double d = 1.0, truth = 0.5 * std::erfc(-d / 2.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  int covered = 0;
  double width = 0.0;
  const int trials = 150;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> s;
    std::vector<bool> y;
    std::vector<std::int64_t> blocks;
    for (int b = 0; b < 40; ++b) {
      const double shared = 0.7 * normal(rng);
      for (int i = 0; i < 10; ++i) {
        y.push_back((b * 10 + i) % 4 == 0);
        s.push_back(shared + std::sqrt(1.0 - 0.49) * normal(rng) + (y.back() ? d : 0.0));
        blocks.push_back(b);
      }
    }
    const Interval auc = blockBootstrapAuc(s, y, blocks, 400, static_cast<std::uint64_t>(t));
    covered += (auc.low <= truth && truth <= auc.high) ? 1 : 0;
    width += (auc.high - auc.low) / trials;
  }
  // Not a trivially wide interval: 400 rows, 100 of them positive, give a standard error near 0.03 row by
  // row, more with the block effect.
  EXPECT_GT(width, 0.06);  // measured 0.094, 140 of 150 covered
  EXPECT_LT(width, 0.2);
  EXPECT_GE(covered, static_cast<int>(0.85 * trials));
  EXPECT_LE(covered, trials);
}

TEST(RocAuc, InputErrors) {
  EXPECT_THROW(blockBootstrapAuc({0.1, 0.2}, {true}, {0, 1}), InputError);
  EXPECT_THROW(blockBootstrapAuc({0.1, 0.2}, {true, false}, {0}), InputError);
  EXPECT_THROW(blockBootstrapAuc({0.1, 0.2}, {true, false}, {0, 1}, 0), ConfigError);
}
