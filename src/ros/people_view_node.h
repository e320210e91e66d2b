// people_view_node: everyone the pipeline sees, for rviz. From `people` (and, in closed loop, the generated
// facilitator of `facilitator_action`) it publishes a visualization_msgs/MarkerArray on `people_markers`: per
// person a skeleton (bones and joints) on a sphere of ~radius metres around the camera and a text label
// (participant <id>, facilitator, generated facilitator, untracked person), in the camera's tf frame; the
// facilitator, observed or generated, in its own colour (core/pose/people_view.h). A person who leaves is
// deleted (DELETE markers for their keys). It also broadcasts one tf frame per tracked person
// (participant_<id>, facilitator_seen) in the direction the camera sees them; a person who leaves is no longer
// broadcast, and rviz's TF display drops the frame after its frame timeout. People without a track id get
// markers but no frame (their number would name a different person in the next frame).
// Diagnostics: people messages per second and how many people are shown.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <diffusion_facilitator/FacilitatorAction.h>
#include <diffusion_facilitator/People.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include "diffusion_facilitator/core/pose/people_view.h"
#include "diffusion_facilitator/ros/node_diagnostics.h"

namespace diffusion_facilitator {

class PeopleViewNode {
 public:
  // Parameters (private, read once):
  //   ~camera_frame  tf frame of the markers and the people frames ("camera", retarget_node's).
  //   ~radius        metres from the camera at which skeletons and frames are placed (1.2).
  //   ~generated_timeout  seconds after the last generated action in which the generated facilitator is
  //                  still shown (1.0).
  //   ~expected_rate Hz of the people messages (29.97) for the diagnostics.
  PeopleViewNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

  // The markers for one frame: what is shown now and DELETE markers for who left (core logic, for tests).
  visualization_msgs::MarkerArray markersFor(const PeopleFrame& frame, const std_msgs::Header& header);

 private:
  void onPeople(const PeopleConstPtr& msg);
  void onAction(const FacilitatorActionConstPtr& msg);

  std::string camera_frame_;
  double radius_ = 1.2;
  double generated_timeout_ = 1.0;
  std::optional<Person> generated_;  // the generated facilitator of the last action
  ros::Time generated_stamp_;
  ShownLedger ledger_;
  std::size_t shown_ = 0;
  ros::Subscriber people_sub_;
  ros::Subscriber action_sub_;
  ros::Publisher marker_pub_;
  tf2_ros::TransformBroadcaster broadcaster_;
  std::unique_ptr<NodeDiagnostics> diagnostics_;
  diagnostic_updater::HeaderlessTopicDiagnostic* people_in_ = nullptr;
};

}  // namespace diffusion_facilitator
