// The facilitator's next movements from each observation. See include/diffusion_facilitator/ros/policy_node.h.
#include "ros/policy_node.h"
#include "ros/node_main.h"

int main(int argc, char** argv) {
  return diffusion_facilitator::runNode<diffusion_facilitator::PolicyNode>(argc, argv, "policy_node");
}
