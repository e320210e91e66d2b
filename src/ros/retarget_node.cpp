#include "ros/retarget_node.h"

#include <cmath>

#include <sensor_msgs/JointState.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/action_conversions.h"
#include "diffusion_facilitator/ros/latency_stats.h"
#include "ros/transform_stamped.h"

namespace diffusion_facilitator {

RetargetNode::RetargetNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const std::string description_param = private_nh.param<std::string>("robot_description_param", "robot_description");
  std::string urdf_xml;
  if (!nh.getParam(description_param, urdf_xml))
    throw ConfigError("parameter " + nh.resolveName(description_param) +
                      " (the robot's URDF) is not set; load urdf/facilitator_robot.urdf into it");
  RobotJointLimits limits = RobotJointLimits::fromUrdfString(urdf_xml, nh.resolveName(description_param));
  if (limits.joints().empty())
    throw FormatError(nh.resolveName(description_param) + ": the robot has no movable joints");
  const std::string config_file = private_nh.param<std::string>("config", "");
  const RetargetConfig config =
      config_file.empty() ? RetargetConfig::defaults() : RetargetConfig::fromConfig(ConfigNode::loadFile(config_file));
  retargeter_ = std::make_unique<FacilitatorRetargeter>(config, std::move(limits));
  joint_names_ = retargeter_->limits().jointNames();
  if (!retargeter_->defaultVelocityJoints().empty()) {
    std::string names;
    for (const std::string& n : retargeter_->defaultVelocityJoints()) names += (names.empty() ? "" : ", ") + n;
    ROS_WARN("retarget_node: the URDF gives no velocity limit for %s; limiting %s to default_velocity %.3f rad/s",
             names.c_str(), retargeter_->defaultVelocityJoints().size() == 1 ? "it" : "them", config.default_velocity);
  }

  robot_frame_ = private_nh.param<std::string>("robot_frame", "base_link");
  camera_frame_ = private_nh.param<std::string>("camera_frame", "camera");
  std::vector<double> camera_xyz = {1.0, 0.0, 0.35};
  private_nh.getParam("camera_xyz", camera_xyz);
  if (camera_xyz.size() != 3) throw ConfigError("parameter ~camera_xyz must be a list of 3 numbers");
  if (private_nh.hasParam("facilitator_azimuth"))
    throw ConfigError(
        "parameter ~facilitator_azimuth is gone: set facilitator_seat_azimuth (shared by pose_node, "
        "policy_node and retarget_node) instead");
  const double facilitator_azimuth = nh.param("facilitator_seat_azimuth", 0.0);
  if (private_nh.hasParam("person_distance"))
    throw ConfigError("parameter ~person_distance moved to people_view_node (~radius)");
  simulate_robot_ = private_nh.param("simulate_robot", true);
  command_time_ = private_nh.param("command_time", 0.1);
  if (!(command_time_ > 0.0)) throw ConfigError("parameter ~command_time must be positive");
  const double expected_rate = private_nh.param("expected_rate", 29.97);
  if (!(expected_rate > 0.0)) throw ConfigError("parameter ~expected_rate must be positive");
  const double hold_rate = private_nh.param("hold_rate", 10.0);
  if (hold_rate < 0.0) throw ConfigError("parameter ~hold_rate must be >= 0");
  hold_timeout_ = private_nh.param("hold_timeout", 0.5);
  if (!(hold_timeout_ > 0.0)) throw ConfigError("parameter ~hold_timeout must be positive");

  // The camera sees the robot's seat at facilitator_azimuth, and the robot faces the camera: rotating the
  // camera's direction of that azimuth by the camera's yaw must give the robot's -x.
  static_broadcaster_.sendTransform(makeTransform(ros::Time::now(), robot_frame_, camera_frame_, camera_xyz[0],
                                                  camera_xyz[1], camera_xyz[2], 0.0, 0.0, M_PI + facilitator_azimuth));

  command_pub_ = nh.advertise<trajectory_msgs::JointTrajectory>("joint_command", 10);
  if (simulate_robot_) joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  action_sub_ = nh.subscribe("facilitator_action", 10, &RetargetNode::onAction, this);
  // The held pose keeps a simulated robot's tf alive; a real robot's controller holds its own last command.
  if (hold_rate > 0.0 && simulate_robot_)
    hold_timer_ = nh.createTimer(ros::Duration(1.0 / hold_rate), &RetargetNode::onHoldTimer, this);
  diagnostics_ = std::make_unique<NodeDiagnostics>(nh, private_nh, retargeter_->limits().robotName());
  commands_out_ = &diagnostics_->addRate("commands out", 0.95 * expected_rate, 1.05 * expected_rate);
  diagnostics_->add("robot", [this](diagnostic_updater::DiagnosticStatusWrapper& st) { status(st); });
  const double report_period = private_nh.param("report_period", 10.0);
  if (report_period > 0.0)
    report_timer_ = nh.createWallTimer(ros::WallDuration(report_period), &RetargetNode::report, this);
  ROS_INFO("retarget_node: robot '%s', %zu movable joints, config %s, %s", retargeter_->limits().robotName().c_str(),
           joint_names_.size(), config_file.empty() ? "(defaults)" : config_file.c_str(),
           simulate_robot_ ? "simulated robot (joint_states published)" : "commands only (joint_command)");
}

void RetargetNode::publish(const ros::Time& stamp, const std::vector<double>& positions, bool from_action) {
  if (from_action) {
    // Stamp zero: a controller starts the trajectory on receipt (a replay's stamps are a bag's clock).
    trajectory_msgs::JointTrajectory command;
    command.joint_names = joint_names_;
    trajectory_msgs::JointTrajectoryPoint point;
    point.positions = positions;
    point.time_from_start = ros::Duration(command_time_);
    command.points.push_back(point);
    command_pub_.publish(command);
    commands_out_->tick();
  }
  if (simulate_robot_) {
    sensor_msgs::JointState js;
    js.header.stamp = stamp;
    js.name = joint_names_;
    js.position = positions;
    joint_pub_.publish(js);
  }
  if (from_action) last_action_ = ros::WallTime::now();
  acted_ = acted_ || from_action;
}

void RetargetNode::status(diagnostic_updater::DiagnosticStatusWrapper& st) {
  using diagnostic_msgs::DiagnosticStatus;
  const std::uint64_t dropped = skipped_ + action_gaps_.missing();
  if (actions_ == 0)
    st.summary(DiagnosticStatus::WARN, "no action received yet");
  else if (dropped > 0)
    st.summary(DiagnosticStatus::WARN, "actions dropped");
  else if (facilitator_seen_ < actions_)
    st.summary(DiagnosticStatus::WARN, "the facilitator was out of view: pose held");
  else
    st.summary(DiagnosticStatus::OK, "following the facilitator");
  st.add("robot", retargeter_->limits().robotName());
  st.add("mode", simulate_robot_ ? "simulated robot" : "commands only");
  st.add("actions", actions_);
  st.addf("share with the facilitator in view", "%.3f",
          actions_ > 0 ? static_cast<double>(facilitator_seen_) / static_cast<double>(actions_) : 0.0);
  st.add("actions dropped before retarget_node (header.seq gaps)", action_gaps_.missing());
  st.add("actions skipped here (not retargetable)", skipped_);
  lag_ms_.report(st, "lag behind the clock");
  retarget_recent_ms_.report(st, "retarget time");
}

void RetargetNode::report(const ros::WallTimerEvent&) {
  if (retarget_ms_.empty()) return;
  const LatencySummary s = summarizeLatencies(retarget_ms_);
  ROS_INFO("retarget_node: %zu actions, retarget median %.3f ms (p95 %.3f)", s.count, s.median, s.p95);
  retarget_ms_.clear();
}

void RetargetNode::onAction(const FacilitatorActionConstPtr& msg) {
  const ros::WallTime received = ros::WallTime::now();
  action_gaps_.observe(msg->header.seq);
  ++actions_;
  const ros::Time now = ros::Time::now();
  if (!now.isZero()) lag_ms_.add((now - msg->header.stamp).toSec() * 1e3);
  try {
    RetargetInput in = fromActionMsg(*msg);
    // The velocity limit must hold on the robot, which follows each message as it arrives: a backlog or a
    // bag replayed fast brings stamps 0.1 s apart within milliseconds.
    in.wall_time = ros::SteadyTime::now().toSec();
    const RetargetOutput out = retargeter_->update(in);
    // A generated facilitator (closed loop) is always whole; only an observed one can be out of view.
    if (out.facilitator_seen) ++facilitator_seen_;
    if (!out.facilitator_seen)
      ROS_WARN_THROTTLE(5.0, "retarget_node: %s facilitator not seen at %.3f: holding the last pose",
                        msg->source == "generated" ? "generated" : "observed", msg->header.stamp.toSec());
    publish(msg->header.stamp, out.positions, true);
    const double ms = (ros::WallTime::now() - received).toSec() * 1e3;
    retarget_ms_.push_back(ms);
    retarget_recent_ms_.add(ms);
  } catch (const Error& e) {
    ++skipped_;
    ROS_WARN_THROTTLE(2.0, "retarget_node: action %u skipped: %s", msg->header.seq, e.what());
  }
}

void RetargetNode::onHoldTimer(const ros::TimerEvent&) {
  // Keeps robot_state_publisher's tf alive while actions stop coming (a stalled pipeline, the end of the
  // input). Only after hold_timeout, so that a slow policy's actions are not interleaved with newer stamps,
  // and only once there has been an action: before it, "now" may equal the first frame's stamp (a bag's
  // clock stands at its start while it waits), and the robot has not been commanded yet. The retargeter's
  // state is not touched, so the next action continues from the held pose.
  if (!acted_ || (ros::WallTime::now() - last_action_).toSec() < hold_timeout_) return;
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // simulated time not running yet
  // Only the wall time is recorded: the next action must not move faster than the limit from this
  // republication either, and its stamp is still compared with the last action's.
  retargeter_->notePublished(ros::SteadyTime::now().toSec());
  publish(now, retargeter_->positions(), false);
}

}  // namespace diffusion_facilitator
