// Publishes frames from a camera, a video file or an image folder. See
// include/diffusion_facilitator/ros/capture_node.h.
#include "ros/capture_node.h"
#include "ros/node_main.h"

int main(int argc, char** argv) {
  return diffusion_facilitator::runNode<diffusion_facilitator::CaptureNode>(argc, argv, "capture_node");
}
