// The facilitator's next movements from each observation. See include/diffusion_facilitator/ros/policy_node.h.
#include <ros/ros.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/policy_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "policy_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    diffusion_facilitator::PolicyNode node(nh, private_nh);
    ros::spin();
  } catch (const diffusion_facilitator::Error& e) {
    ROS_FATAL("policy_node: %s", e.what());
    return 1;
  }
  return 0;
}
