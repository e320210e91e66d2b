// Median and 95th percentile of a set of latencies, as the latency tool and policy_node report them.
#pragma once

#include <cstddef>
#include <vector>

namespace diffusion_facilitator {

struct LatencySummary {
  std::size_t count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p95 = 0.0;
  double max = 0.0;
};

// Percentiles by linear interpolation between the order statistics (numpy's default). Empty input gives
// a zero summary.
LatencySummary summarizeLatencies(std::vector<double> values);

}  // namespace diffusion_facilitator
