// Keypoints of everyone in each frame. See include/diffusion_facilitator/ros/pose_node.h.
#include "ros/pose_node.h"
#include "ros/node_main.h"

int main(int argc, char** argv) {
  return diffusion_facilitator::runNode<diffusion_facilitator::PoseNode>(argc, argv, "pose_node");
}
