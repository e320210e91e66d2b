// Publishes frames from a camera, a video file or an image folder. See include/diffusion_facilitator/ros/capture_node.h.
#include <ros/ros.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/capture_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "capture_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    diffusion_facilitator::CaptureNode node(nh, private_nh);
    ros::spin();
  } catch (const diffusion_facilitator::Error& e) {
    ROS_FATAL("capture_node: %s", e.what());
    return 1;
  }
  return 0;
}
