// Facilitator actions to robot joint states. See include/diffusion_facilitator/ros/retarget_node.h.
#include "ros/retarget_node.h"
#include "ros/node_main.h"

int main(int argc, char** argv) {
  return diffusion_facilitator::runNode<diffusion_facilitator::RetargetNode>(argc, argv, "retarget_node");
}
