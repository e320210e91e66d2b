// capture_node and pose_node as nodelets (diffusion_facilitator/capture, diffusion_facilitator/pose): loaded
// into one nodelet manager (robot.launch does so by default), a frame passes from capture to pose as a shared
// pointer, without the serialisation, socket copy and deserialisation of a 5.5 MB image that two processes
// need per frame. Each nodelet is the node's own class, built from the nodelet's handles; its callbacks run
// one at a time on the nodelet's queue, as in the node.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "ros/capture_node.h"
#include "ros/pose_node.h"

namespace diffusion_facilitator {

template <typename Node>
class NodeNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      node_ = std::make_unique<Node>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const Error& e) {
      // As a node would exit: a launch that requires the manager stops, with the reason on screen.
      NODELET_FATAL("%s: %s", getName().c_str(), e.what());
      ros::shutdown();
    }
  }
  std::unique_ptr<Node> node_;
};

class CaptureNodelet : public NodeNodelet<CaptureNode> {};
class PoseNodelet : public NodeNodelet<PoseNode> {};

}  // namespace diffusion_facilitator

PLUGINLIB_EXPORT_CLASS(diffusion_facilitator::CaptureNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(diffusion_facilitator::PoseNodelet, nodelet::Nodelet)
