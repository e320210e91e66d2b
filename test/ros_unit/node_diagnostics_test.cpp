// The counters behind the nodes' diagnostics that need no roscore (node_diagnostics.h).
#include <gtest/gtest.h>

#include "diffusion_facilitator/ros/node_diagnostics.h"

namespace diffusion_facilitator {
namespace {

TEST(SequenceGaps, CountsMissingMessagesNotRestarts) {
  SequenceGaps gaps;
  for (std::uint32_t s : {10u, 11u, 12u, 15u, 16u}) gaps.observe(s);
  EXPECT_EQ(gaps.missing(), 2u);  // 13 and 14
  EXPECT_EQ(gaps.seen(), 5u);
  gaps.observe(0);  // a restarted publisher or a looped bag
  gaps.observe(1);
  EXPECT_EQ(gaps.missing(), 2u);
}

TEST(RecentLatencies, KeepsTheLastValues) {
  RecentLatencies recent(3);
  EXPECT_TRUE(recent.empty());
  for (double ms : {100.0, 1.0, 2.0, 3.0}) recent.add(ms);
  EXPECT_LE(recent.p95(), 3.0);  // the 100 ms outlier has left the window
  diagnostic_updater::DiagnosticStatusWrapper status;
  recent.report(status, "latency");
  ASSERT_EQ(status.values.size(), 3u);
  EXPECT_EQ(status.values[0].key, "latency median ms");
  EXPECT_EQ(status.values[0].value, "2.00");
}

}  // namespace
}  // namespace diffusion_facilitator
