// Facilitator actions to robot joint states. See include/diffusion_facilitator/ros/retarget_node.h.
#include <ros/ros.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/retarget_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "retarget_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    diffusion_facilitator::RetargetNode node(nh, private_nh);
    ros::spin();
  } catch (const diffusion_facilitator::Error& e) {
    ROS_FATAL("retarget_node: %s", e.what());
    return 1;
  }
  return 0;
}
