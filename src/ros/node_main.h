// The main() of every node: ros::init, the node's class built from (nh, ~), spin. A core error while the
// node is built (a bad parameter, a missing model or checkpoint) is logged as FATAL with the node's name and
// exits non-zero, so that roslaunch's required="true" stops the launch with the reason on screen instead of
// leaving a pipeline that silently publishes nothing.
#pragma once

#include <ros/ros.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

// `after_spin(node)` gives the exit code once ros::spin() returns (default 0).
template <typename Node, typename AfterSpin>
int runNode(int argc, char** argv, const char* name, AfterSpin after_spin) {
  ros::init(argc, argv, name);
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    Node node(nh, private_nh);
    ros::spin();
    return after_spin(node);
  } catch (const Error& e) {
    ROS_FATAL("%s: %s", name, e.what());
    return 1;
  }
}

template <typename Node>
int runNode(int argc, char** argv, const char* name) {
  return runNode<Node>(argc, argv, name, [](Node&) { return 0; });
}

}  // namespace diffusion_facilitator
