// retarget_node: FacilitatorAction (`facilitator_action`) -> the robot's joint targets for every movable joint
// of the URDF in `robot_description`; every step stays within the URDF's velocity limit both in the actions'
// stamps and in the (steady) wall-clock time at which they are sent. It follows the action's current pose
// plus its first steps, whichever the source: the observed facilitator, or (closed loop) the robot's
// generated one, which is never out of view.
// The targets go out as a command, trajectory_msgs/JointTrajectory on `joint_command` (one point, reached in
// ~command_time; remap it to a ros_control JointTrajectoryController's `command`). Only in the simulated-robot
// mode (~simulate_robot, the default for replays and rviz) are they also published as the robot's state,
// sensor_msgs/JointState on `joint_states`, stamped with the action's (= the frame's) stamp, for
// robot_state_publisher: on a real robot its driver owns `joint_states`.
// Also broadcasts the camera's static tf frame in the robot's base frame (people_view_node places people).
// Diagnostics: commands per second, the lag of each action behind the clock, the time to retarget and
// publish an action, whether the facilitator is in view, and actions dropped (header.seq gaps, actions that
// could not be retargeted). Every ~report_period seconds the log gets the retargeting time's median / p95.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <diffusion_facilitator/FacilitatorAction.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "diffusion_facilitator/ros/node_diagnostics.h"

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
  //   ~simulate_robot  publish `joint_states` too (true; false on a robot whose driver publishes them).
  //   ~command_time    seconds in which the robot is to reach each command (0.1).
  //   ~expected_rate   Hz of the actions (29.97): the rate the diagnostics hold the node to.
  //   ~hold_rate       Hz at which the last pose is republished, stamped now, once actions have stopped
  //                    for ~hold_timeout seconds (10 Hz, 0.5 s; hold_rate 0 = never). Nothing is published
  //                    before the first action.
  //   ~report_period   seconds between log summaries of the retargeting time (10; 0 = none).
  // Throws diffusion_facilitator::Error when the URDF or the configuration is missing or invalid.
  RetargetNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

 private:
  void onAction(const FacilitatorActionConstPtr& msg);
  void status(diagnostic_updater::DiagnosticStatusWrapper& status);
  void onHoldTimer(const ros::TimerEvent& event);
  void report(const ros::WallTimerEvent& event);
  void publish(const ros::Time& stamp, const std::vector<double>& positions, bool from_action);

  std::unique_ptr<FacilitatorRetargeter> retargeter_;
  std::vector<std::string> joint_names_;
  std::string robot_frame_;
  std::string camera_frame_;
  bool simulate_robot_ = true;
  double command_time_ = 0.1;
  double hold_timeout_ = 0.5;
  ros::WallTime last_action_;
  bool acted_ = false;
  ros::Subscriber action_sub_;
  ros::Publisher joint_pub_;
  ros::Publisher command_pub_;
  ros::Timer hold_timer_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;
  std::unique_ptr<NodeDiagnostics> diagnostics_;
  diagnostic_updater::HeaderlessTopicDiagnostic* commands_out_ = nullptr;
  SequenceGaps action_gaps_;
  RecentLatencies lag_ms_;
  RecentLatencies retarget_recent_ms_;
  std::vector<double> retarget_ms_;  // since the last report: action received to joint targets published
  ros::WallTimer report_timer_;
  std::uint64_t actions_ = 0;
  std::uint64_t facilitator_seen_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace diffusion_facilitator
