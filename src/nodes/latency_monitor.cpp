// Image-to-joint_states latency of the running pipeline: median and 95th percentile.
// See include/diffusion_facilitator/ros/latency_monitor.h.
#include "ros/latency_monitor.h"
#include "ros/node_main.h"

int main(int argc, char** argv) {
  using diffusion_facilitator::LatencyMonitor;
  return diffusion_facilitator::runNode<LatencyMonitor>(argc, argv, "latency_monitor",
                                                        [](LatencyMonitor& monitor) { return monitor.finish(); });
}
