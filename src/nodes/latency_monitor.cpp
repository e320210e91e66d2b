// Image-to-joint_states latency of the running pipeline: median and 95th percentile.
// See include/diffusion_facilitator/ros/latency_monitor.h.
#include <ros/ros.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/latency_monitor.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "latency_monitor");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    diffusion_facilitator::LatencyMonitor monitor(nh, private_nh);
    ros::spin();
    return monitor.finish();
  } catch (const diffusion_facilitator::Error& e) {
    ROS_FATAL("latency_monitor: %s", e.what());
    return 2;
  }
}
