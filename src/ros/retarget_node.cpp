#include "diffusion_facilitator/ros/retarget_node.h"

#include <cmath>

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/JointState.h>
#include <tf2/LinearMath/Quaternion.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/ros/action_conversions.h"
#include "diffusion_facilitator/ros/people_conversions.h"

namespace diffusion_facilitator {
namespace {

geometry_msgs::TransformStamped makeTransform(const ros::Time& stamp, const std::string& parent, const std::string& child,
                                              double x, double y, double z, double roll, double pitch, double yaw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.translation.z = z;
  tf2::Quaternion q;
  q.setRPY(roll, pitch, yaw);
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

// Where a person is seen: the neck, else the mean of their valid head and shoulder points.
bool personPixel(const Person& p, double& x, double& y, const EquirectGeometry& frame) {
  if (p.keypoints[kNeck].valid()) {
    x = p.keypoints[kNeck].x;
    y = p.keypoints[kNeck].y;
    return true;
  }
  const int candidates[] = {kNose, kRShoulder, kLShoulder, kREye, kLEye, kREar, kLEar};
  int n = 0;
  double sx = 0.0, sy = 0.0, ref = 0.0;
  for (int k : candidates) {
    const Keypoint& kp = p.keypoints[k];
    if (!kp.valid()) continue;
    if (n == 0) ref = kp.x;
    sx += ref + frame.wrappedDx(ref, kp.x);  // average across the seam
    sy += kp.y;
    ++n;
  }
  if (n == 0) return false;
  x = frame.wrapX(sx / n);
  y = sy / n;
  return true;
}

}  // namespace

RetargetNode::RetargetNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const std::string description_param = private_nh.param<std::string>("robot_description_param", "robot_description");
  std::string urdf_xml;
  if (!nh.getParam(description_param, urdf_xml))
    throw ConfigError("parameter " + nh.resolveName(description_param) +
                      " (the robot's URDF) is not set; load urdf/facilitator_robot.urdf into it");
  RobotJointLimits limits = RobotJointLimits::fromUrdfString(urdf_xml, nh.resolveName(description_param));
  if (limits.joints().empty()) throw FormatError(nh.resolveName(description_param) + ": the robot has no movable joints");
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
    throw ConfigError("parameter ~facilitator_azimuth is gone: set facilitator_seat_azimuth (shared by pose_node, "
                      "policy_node and retarget_node) instead");
  const double facilitator_azimuth = nh.param("facilitator_seat_azimuth", 0.0);
  person_distance_ = private_nh.param("person_distance", 1.2);
  if (!(person_distance_ > 0.0)) throw ConfigError("parameter ~person_distance must be positive");
  const double hold_rate = private_nh.param("hold_rate", 10.0);
  if (hold_rate < 0.0) throw ConfigError("parameter ~hold_rate must be >= 0");
  hold_timeout_ = private_nh.param("hold_timeout", 0.5);
  if (!(hold_timeout_ > 0.0)) throw ConfigError("parameter ~hold_timeout must be positive");

  // The camera sees the robot's seat at facilitator_azimuth, and the robot faces the camera: rotating the
  // camera's direction of that azimuth by the camera's yaw must give the robot's -x.
  static_broadcaster_.sendTransform(makeTransform(ros::Time::now(), robot_frame_, camera_frame_, camera_xyz[0],
                                                  camera_xyz[1], camera_xyz[2], 0.0, 0.0, M_PI + facilitator_azimuth));

  joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  action_sub_ = nh.subscribe("facilitator_action", 10, &RetargetNode::onAction, this);
  people_sub_ = nh.subscribe("people", 10, &RetargetNode::onPeople, this);
  if (hold_rate > 0.0) hold_timer_ = nh.createTimer(ros::Duration(1.0 / hold_rate), &RetargetNode::onHoldTimer, this);
  ROS_INFO("retarget_node: robot '%s', %zu movable joints, config %s", retargeter_->limits().robotName().c_str(),
           joint_names_.size(), config_file.empty() ? "(defaults)" : config_file.c_str());
}

void RetargetNode::publish(const ros::Time& stamp, const std::vector<double>& positions, bool from_action) {
  sensor_msgs::JointState js;
  js.header.stamp = stamp;
  js.name = joint_names_;
  js.position = positions;
  joint_pub_.publish(js);
  if (from_action) last_action_ = ros::WallTime::now();
  acted_ = acted_ || from_action;
}

void RetargetNode::onAction(const FacilitatorActionConstPtr& msg) {
  try {
    RetargetInput in = fromActionMsg(*msg);
    // The velocity limit must hold on the robot, which follows each message as it arrives: a backlog or a
    // bag replayed fast brings stamps 0.1 s apart within milliseconds.
    in.wall_time = ros::SteadyTime::now().toSec();
    const RetargetOutput out = retargeter_->update(in);
    // A generated facilitator (closed loop) is always whole; only an observed one can be out of view.
    if (!out.facilitator_seen)
      ROS_WARN_THROTTLE(5.0, "retarget_node: %s facilitator not seen at %.3f: holding the last pose",
                        msg->source == "generated" ? "generated" : "observed", msg->header.stamp.toSec());
    publish(msg->header.stamp, out.positions, true);
  } catch (const Error& e) {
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

void RetargetNode::onPeople(const PeopleConstPtr& msg) {
  try {
    const PeopleFrame frame = fromPeopleMsg(*msg);
    if (frame.image_width <= 0 || frame.image_height <= 0) throw InputError("people message has no image size");
    const EquirectGeometry geometry(frame.image_width, frame.image_height);
    std::vector<geometry_msgs::TransformStamped> transforms;
    int untracked = 0;
    for (const Person& p : frame.people) {
      double x = 0.0, y = 0.0;
      if (!personPixel(p, x, y, geometry)) continue;
      const SphericalDirection d = geometry.pixelToSpherical(x, y);
      const Eigen::Vector3d v = geometry.pixelToDirection(x, y) * person_distance_;
      std::string name;
      if (p.role == Role::kFacilitator) name = "facilitator_seen";
      else if (p.id >= 0) name = "participant_" + std::to_string(p.id);
      else name = "untracked_" + std::to_string(untracked++);
      // x of the person frame points from the camera towards the person.
      transforms.push_back(makeTransform(msg->header.stamp, camera_frame_, name, v.x(), v.y(), v.z(), 0.0, -d.elevation,
                                         -d.azimuth));
    }
    if (!transforms.empty()) broadcaster_.sendTransform(transforms);
  } catch (const Error& e) {
    ROS_WARN_THROTTLE(2.0, "retarget_node: people message %u skipped: %s", msg->header.seq, e.what());
  }
}

}  // namespace diffusion_facilitator
