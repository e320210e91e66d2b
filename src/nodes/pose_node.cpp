// Keypoints of everyone in each frame. See include/diffusion_facilitator/ros/pose_node.h.
#include <ros/ros.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/pose_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "pose_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    diffusion_facilitator::PoseNode node(nh, private_nh);
    ros::spin();
  } catch (const diffusion_facilitator::Error& e) {
    ROS_FATAL("pose_node: %s", e.what());
    return 1;
  }
  return 0;
}
