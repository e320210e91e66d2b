#include "ros/people_view_node.h"

#include <cmath>
#include <set>
#include <vector>

#include <geometry_msgs/Point.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"
#include "diffusion_facilitator/ros/action_conversions.h"
#include "diffusion_facilitator/ros/people_conversions.h"
#include "ros/transform_stamped.h"

namespace diffusion_facilitator {
namespace {

// Every shown person is three markers, one per namespace, all with the person's key as id.
const char* const kBones = "bones";
const char* const kJoints = "joints";
const char* const kLabels = "labels";

geometry_msgs::Point toPoint(const Eigen::Vector3d& v) {
  geometry_msgs::Point p;
  p.x = v.x();
  p.y = v.y();
  p.z = v.z();
  return p;
}

visualization_msgs::Marker baseMarker(const std_msgs::Header& header, const char* ns, int id, ShownKind kind) {
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = ns;
  m.id = id;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  const std::array<float, 3> rgb = shownColour(kind);
  m.color.r = rgb[0];
  m.color.g = rgb[1];
  m.color.b = rgb[2];
  m.color.a = 1.0f;
  // Refreshed every frame; a viewer that stops hearing from us clears them by itself.
  m.lifetime = ros::Duration(2.0);
  return m;
}

}  // namespace

PeopleViewNode::PeopleViewNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  camera_frame_ = private_nh.param<std::string>("camera_frame", "camera");
  radius_ = private_nh.param("radius", 1.2);
  if (!(radius_ > 0.0)) throw ConfigError("parameter ~radius must be positive");
  generated_timeout_ = private_nh.param("generated_timeout", 1.0);
  if (!(generated_timeout_ > 0.0)) throw ConfigError("parameter ~generated_timeout must be positive");
  const double expected_rate = private_nh.param("expected_rate", 29.97);
  if (!(expected_rate > 0.0)) throw ConfigError("parameter ~expected_rate must be positive");
  marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("people_markers", 2);
  people_sub_ = nh.subscribe("people", 10, &PeopleViewNode::onPeople, this);
  action_sub_ = nh.subscribe("facilitator_action", 10, &PeopleViewNode::onAction, this);
  diagnostics_ = std::make_unique<NodeDiagnostics>(nh, private_nh, "rviz");
  people_in_ = &diagnostics_->addRate("people in", 0.95 * expected_rate, 1.05 * expected_rate);
  diagnostics_->add("people shown", [this](diagnostic_updater::DiagnosticStatusWrapper& st) {
    st.summary(diagnostic_msgs::DiagnosticStatus::OK, std::to_string(shown_) + " people shown");
    st.add("people shown", shown_);
    st.add("generated facilitator shown", generated_ ? "yes" : "no");
  });
}

void PeopleViewNode::onAction(const FacilitatorActionConstPtr& msg) {
  if (msg->source != "generated") return;  // an observed facilitator is in `people` already
  try {
    const RetargetInput in = fromActionMsg(*msg);
    Person p;
    p.role = Role::kFacilitator;
    for (std::size_t i = 0; i < in.joints.size(); ++i)
      p.keypoints[static_cast<std::size_t>(in.joints[i])] = in.current[i];
    generated_ = p;
    generated_stamp_ = msg->header.stamp;
  } catch (const Error& e) {
    ROS_WARN_THROTTLE(5.0, "people_view_node: action %u not shown: %s", msg->header.seq, e.what());
  }
}

void PeopleViewNode::onPeople(const PeopleConstPtr& msg) {
  people_in_->tick();
  try {
    const PeopleFrame frame = fromPeopleMsg(*msg);
    if (frame.image_width <= 0 || frame.image_height <= 0) throw InputError("people message has no image size");
    marker_pub_.publish(markersFor(frame, msg->header));

    // One tf frame per tracked person, pointing from the camera towards them.
    const EquirectGeometry geometry(frame.image_width, frame.image_height);
    std::vector<geometry_msgs::TransformStamped> transforms;
    for (const Person& p : frame.people) {
      if (p.id < 0) continue;
      const auto direction = personCentre(geometry, p.keypoints);
      if (!direction) continue;
      const Eigen::Vector3d v = *direction * radius_;
      const std::string name =
          p.role == Role::kFacilitator ? "facilitator_seen" : "participant_" + std::to_string(p.id);
      transforms.push_back(makeTransform(msg->header.stamp, camera_frame_, name, v.x(), v.y(), v.z(), 0.0,
                                         -std::atan2(v.z(), std::hypot(v.x(), v.y())), std::atan2(v.y(), v.x())));
    }
    if (!transforms.empty()) broadcaster_.sendTransform(transforms);
  } catch (const Error& e) {
    ROS_WARN_THROTTLE(2.0, "people_view_node: people message %u not shown: %s", msg->header.seq, e.what());
  }
}

visualization_msgs::MarkerArray PeopleViewNode::markersFor(const PeopleFrame& frame, const std_msgs::Header& header) {
  std_msgs::Header marker_header = header;
  marker_header.frame_id = camera_frame_;
  const EquirectGeometry geometry(frame.image_width, frame.image_height);
  std::vector<std::pair<Person, ShownKind>> shown;
  for (const Person& p : frame.people) shown.emplace_back(p, shownKind(p));
  if (generated_ && std::abs((header.stamp - generated_stamp_).toSec()) <= generated_timeout_)
    shown.emplace_back(*generated_, ShownKind::kGeneratedFacilitator);

  visualization_msgs::MarkerArray array;
  std::set<int> keys;
  int untracked = 0;
  for (const auto& [person, kind] : shown) {
    const SphereSkeleton skeleton = skeletonOnSphere(person, geometry, radius_);
    if (skeleton.joints.empty()) continue;
    const int key = shownKey(person, kind, person.id < 0 && kind != ShownKind::kGeneratedFacilitator ? untracked++ : 0);
    keys.insert(key);
    visualization_msgs::Marker bones = baseMarker(marker_header, kBones, key, kind);
    bones.type = visualization_msgs::Marker::LINE_LIST;
    bones.scale.x = 0.01 * radius_;
    for (const auto& [a, b] : skeleton.bones) {
      bones.points.push_back(toPoint(skeleton.joints[static_cast<std::size_t>(a)]));
      bones.points.push_back(toPoint(skeleton.joints[static_cast<std::size_t>(b)]));
    }
    visualization_msgs::Marker joints = baseMarker(marker_header, kJoints, key, kind);
    joints.type = visualization_msgs::Marker::SPHERE_LIST;
    joints.scale.x = joints.scale.y = joints.scale.z = 0.02 * radius_;
    for (const Eigen::Vector3d& j : skeleton.joints) joints.points.push_back(toPoint(j));
    visualization_msgs::Marker label = baseMarker(marker_header, kLabels, key, kind);
    label.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    label.scale.z = 0.06 * radius_;
    label.text = shownLabel(person, kind);
    label.pose.position = toPoint(skeleton.label_position);
    // A LINE_LIST with no points is an error in rviz: a person with no drawable bone shows joints only.
    if (!bones.points.empty()) array.markers.push_back(bones);
    array.markers.push_back(joints);
    array.markers.push_back(label);
  }
  for (int gone : ledger_.update(keys)) {
    for (const char* ns : {kBones, kJoints, kLabels}) {
      visualization_msgs::Marker m;
      m.header = marker_header;
      m.ns = ns;
      m.id = gone;
      m.action = visualization_msgs::Marker::DELETE;
      array.markers.push_back(m);
    }
  }
  shown_ = keys.size();
  return array;
}

}  // namespace diffusion_facilitator
