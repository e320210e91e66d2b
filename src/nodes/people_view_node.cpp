// Everyone the pipeline sees, as rviz markers and tf frames. See include/diffusion_facilitator/ros/people_view_node.h.
#include "ros/people_view_node.h"
#include "ros/node_main.h"

int main(int argc, char** argv) {
  return diffusion_facilitator::runNode<diffusion_facilitator::PeopleViewNode>(argc, argv, "people_view_node");
}
