// Replays recorded keypoints as People messages. See include/diffusion_facilitator/ros/people_replay.h.
#include <ros/ros.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/people_replay.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "people_replay");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    diffusion_facilitator::PeopleReplay replay(nh, private_nh);
    ros::spin();
  } catch (const diffusion_facilitator::Error& e) {
    ROS_FATAL("people_replay: %s", e.what());
    return 1;
  }
  return 0;
}
