// The simulator's facilitator matches Table II of the paper: right-wrist per-frame displacement (pixels of a
// 1920x960 frame) on the estimator-like keypoints of a 5-minute session per style.
#include <gtest/gtest.h>

#include <cstdio>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {
namespace {

struct PaperRow {
  const char* style;
  double mean, stddev, range;
};

// Table II, as printed.
const PaperRow kPaper[] = {
    {"teacher", 1.71, 3.24, 176.67}, {"musician", 2.11, 3.45, 91.24}, {"music_teacher", 3.18, 5.52, 114.21}};

DisplacementStats simulate(const std::string& style, std::uint64_t seed, DisplacementStats* truth = nullptr) {
  ConfigNode cfg = ConfigNode::loadFile(std::string(DF_SOURCE_DIR) + "/config/simulator.yaml");
  cfg.set("style", style);
  cfg.set("duration_s", "300");
  cfg.set("render", "false");
  cfg.set("seed", std::to_string(seed));
  Simulator sim(loadSimulatorConfig(cfg));
  DisplacementAccumulator acc(1920), gt(1920);
  while (!sim.done()) {
    const SimFrame& f = sim.step();
    acc.add(f.keypoints);
    gt.add(f.truth);
  }
  if (truth) *truth = gt.stats();
  return acc.stats();
}

class CalibrationTest : public ::testing::TestWithParam<PaperRow> {};

TEST_P(CalibrationTest, RightWristDisplacementMatchesTableII) {
  const PaperRow row = GetParam();
  DisplacementStats gt;
  const DisplacementStats s = simulate(row.style, 1, &gt);
  std::printf(
      "[calibration] %-13s sim mean %.2f std %.2f range %.2f (pairs %lld) | paper %.2f / %.2f / %.2f | "
      "clean %.2f / %.2f / %.2f\n",
      row.style, s.mean, s.stddev, s.range(), static_cast<long long>(s.pairs), row.mean, row.stddev, row.range, gt.mean,
      gt.stddev, gt.range());
  EXPECT_GE(s.pairs, 8000);  // >= 5 minutes at 29.97 fps, most frames with the wrist seen
  EXPECT_NEAR(s.mean, row.mean, 0.15 * row.mean);
  EXPECT_NEAR(s.stddev, row.stddev, 0.15 * row.stddev);
  EXPECT_NEAR(s.max, row.range, 0.30 * row.range);
  // The heavy tail is the estimator's: the clean motion has no such jumps.
  EXPECT_LT(gt.max, s.max);
  EXPECT_LT(gt.mean, s.mean);
}

INSTANTIATE_TEST_SUITE_P(Styles, CalibrationTest, ::testing::ValuesIn(kPaper),
                         [](const ::testing::TestParamInfo<PaperRow>& info) { return std::string(info.param.style); });

TEST(Calibration, StylesAreOrderedLikeThePaper) {
  // Gesture size and frequency: teacher < musician < music teacher in mean displacement.
  const double t = simulate("teacher", 2).mean, m = simulate("musician", 2).mean,
               mt = simulate("music_teacher", 2).mean;
  EXPECT_LT(t, m);
  EXPECT_LT(m, mt);
}

}  // namespace
}  // namespace diffusion_facilitator
