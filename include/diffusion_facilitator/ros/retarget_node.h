// retarget_node: FacilitatorAction (`facilitator_action`) -> sensor_msgs/JointState (`joint_states`) for
// every movable joint of the URDF in `robot_description`, stamped with the action's (= the frame's) stamp,
// for robot_state_publisher; every step stays within the URDF's velocity limit both in the actions' stamps
// and in the (steady) wall-clock time at which the messages are published. It follows the action's current
// pose plus its first steps, whichever the source:
// the observed facilitator, or (closed loop) the robot's generated one, which is never out of view. Also broadcasts tf2 frames: the camera (static, in the robot's base frame)
// and, from `people`, one frame per seated person in the direction the camera sees them.
#pragma once

#include <memory>
#include <string>

#include <diffusion_facilitator/FacilitatorAction.h>
#include <diffusion_facilitator/People.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include "diffusion_facilitator/core/retarget/facilitator_retargeter.h"

namespace diffusion_facilitator {

class RetargetNode {
 public:
  // Parameters (private, read once):
  //   ~robot_description_param  name of the URDF parameter ("robot_description", resolved like a topic).
  //   ~config          retarget YAML (config/retarget.yaml); "" = the built-in defaults.
  //   ~robot_frame     ("base_link")  ~camera_frame ("camera")
  //   ~camera_xyz      camera position in the robot frame, metres ([1.0, 0.0, 0.35]: on the table in front)
  //   facilitator_seat_azimuth  (shared with pose_node and policy_node, not private) azimuth (rad, camera
  //                    convention) at which the camera sees the robot's seat (0); sets the camera's yaw so
  //                    that tf directions agree with the image.
  //   ~person_distance distance (m) from the camera at which person frames are placed (1.2).
  //   ~hold_rate       Hz at which the last pose is republished, stamped now, once actions have stopped
  //                    for ~hold_timeout seconds (10 Hz, 0.5 s; hold_rate 0 = never). Nothing is published
  //                    before the first action.
  // Throws diffusion_facilitator::Error when the URDF or the configuration is missing or invalid.
  RetargetNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

 private:
  void onAction(const FacilitatorActionConstPtr& msg);
  void onPeople(const PeopleConstPtr& msg);
  void onHoldTimer(const ros::TimerEvent& event);
  void publish(const ros::Time& stamp, const std::vector<double>& positions, bool from_action);

  std::unique_ptr<FacilitatorRetargeter> retargeter_;
  std::vector<std::string> joint_names_;
  std::string robot_frame_;
  std::string camera_frame_;
  double person_distance_ = 1.2;
  double hold_timeout_ = 0.5;
  ros::WallTime last_action_;
  bool acted_ = false;
  ros::Subscriber action_sub_;
  ros::Subscriber people_sub_;
  ros::Publisher joint_pub_;
  ros::Timer hold_timer_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  tf2_ros::TransformBroadcaster broadcaster_;
};

}  // namespace diffusion_facilitator
