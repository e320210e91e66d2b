// Test node of test/rostest/ros_interface.test: the package's ROS interface as a robot integrator meets it.
// Another driver (capture_node pushed into /theta, looping over the fixture's frames) is the camera; robot.launch runs
// without its own capture node, reads /theta/image_raw's compressed stream through one remap of the base topic, and
// commands a real robot (simulated_robot false) on a remapped command topic. Checked over 15 s from the first command:
//   camera_info   beside every frame, with the frame's stamp and size, "equirectangular";
//   remapping     pose_node subscribes /theta/image_raw/compressed (the master says so) and its people carry
//                 the camera's stamps; nothing is read from or published on the unremapped names;
//   command       JointTrajectory on /arm_controller/command: every movable URDF joint, one point, finite,
//                 within the limits; nobody publishes joint_states (the robot's driver owns it);
//   markers       per person one label and one joint set with the same id; tracked people keep their track
//                 id; a person who leaves is deleted in the same MarkerArray (the fixture's facilitator is
//                 away for one second);
//   diagnostics   every node reports, with the statuses the pipeline's operators read.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/JointState.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <diffusion_facilitator/People.h>

#include "checker_support.h"

using namespace diffusion_facilitator;

namespace {

struct Observed {
  RobotJointLimits limits;
  std::set<double> frame_stamps;
  std::string frame_id;
  std::vector<sensor_msgs::CameraInfo> infos;
  std::vector<ros::Time> people_stamps;
  std::vector<trajectory_msgs::JointTrajectory> commands;
  std::size_t joint_states = 0;
  std::vector<visualization_msgs::MarkerArray> markers;
  std::map<std::string, std::map<std::string, std::string>> statuses;  // name -> key -> value (last seen)
  std::map<std::string, std::set<std::string>> subscribers;            // topic -> nodes (master, at the end)
  std::map<std::string, std::set<std::string>> publishers;
};
Observed* g = nullptr;

// The master's view of who publishes and subscribes what (getSystemState).
void readSystemState() {
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", request, response, payload, true)) return;
  auto read = [](XmlRpc::XmlRpcValue& list, std::map<std::string, std::set<std::string>>& out) {
    for (int i = 0; i < list.size(); ++i) {
      const std::string topic = static_cast<std::string>(list[i][0]);
      for (int j = 0; j < list[i][1].size(); ++j) out[topic].insert(static_cast<std::string>(list[i][1][j]));
    }
  };
  read(payload[0], g->publishers);
  read(payload[1], g->subscribers);
}

TEST(RosInterface, CameraInfoBesideEveryFrame) {
  ASSERT_GE(g->infos.size(), 100u) << "camera_info messages on /theta/camera_info";
  std::size_t full_size = 0;
  for (const sensor_msgs::CameraInfo& ci : g->infos) {
    // The fixture's frames are 960x480 but for one 640x480 image: the info describes the frame it goes with.
    full_size += ci.width == 960u && ci.height == 480u ? 1 : 0;
    EXPECT_TRUE((ci.width == 960u || ci.width == 640u) && ci.height == 480u) << ci.width << "x" << ci.height;
    EXPECT_EQ(ci.distortion_model, "equirectangular");
    EXPECT_EQ(ci.header.frame_id, g->frame_id);
  }
  EXPECT_GE(full_size + 5, g->infos.size()) << "camera_info of another size than the frames'";
  // Every camera_info has its frame (a few at the start may precede this node's frame subscription).
  std::size_t unmatched = 0;
  for (const sensor_msgs::CameraInfo& ci : g->infos)
    unmatched += g->frame_stamps.count(ci.header.stamp.toSec()) ? 0 : 1;
  EXPECT_LE(unmatched, 5u) << "camera_info messages whose stamp no frame has";
}

TEST(RosInterface, OneRemapMovesTheCompressedStream) {
  EXPECT_TRUE(g->subscribers["/theta/image_raw/compressed"].count("/pose_node"))
      << "pose_node does not read /theta/image_raw/compressed";
  EXPECT_FALSE(g->subscribers["/image_raw/compressed"].count("/pose_node"));
  EXPECT_FALSE(g->subscribers["/image_raw"].count("/pose_node"));
  ASSERT_GE(g->people_stamps.size(), 100u) << "people from the remapped camera";
  std::size_t unmatched = 0;
  for (const ros::Time& t : g->people_stamps) unmatched += g->frame_stamps.count(t.toSec()) ? 0 : 1;
  EXPECT_LE(unmatched, 5u) << "people whose stamp is no frame of the remapped camera";
}

TEST(RosInterface, CommandsOnTheCommandTopicAndNoJointStates) {
  ASSERT_GE(g->commands.size(), 100u) << "JointTrajectory commands on /arm_controller/command";
  std::vector<std::string> names;
  for (const JointLimit& j : g->limits.joints()) names.push_back(j.name);
  for (const trajectory_msgs::JointTrajectory& c : g->commands) {
    ASSERT_EQ(c.joint_names, names);
    ASSERT_EQ(c.points.size(), 1u);
    ASSERT_EQ(c.points[0].positions.size(), names.size());
    EXPECT_GT(c.points[0].time_from_start.toSec(), 0.0);
    for (std::size_t i = 0; i < names.size(); ++i) {
      EXPECT_TRUE(std::isfinite(c.points[0].positions[i]));
      EXPECT_TRUE(g->limits.joints()[i].contains(c.points[0].positions[i], 1e-6)) << names[i];
    }
  }
  EXPECT_EQ(g->joint_states, 0u) << "joint_states published with simulated_robot false";
  EXPECT_TRUE(g->publishers["/joint_states"].empty());
}

TEST(RosInterface, MarkersPerPersonAndDeletedWhenTheyLeave) {
  ASSERT_GE(g->markers.size(), 100u);
  std::set<int> previous;
  int deletions = 0;
  for (const visualization_msgs::MarkerArray& array : g->markers) {
    std::map<std::string, std::set<int>> added, deleted;
    for (const visualization_msgs::Marker& m : array.markers) {
      EXPECT_EQ(m.header.frame_id, "camera");
      if (m.action == visualization_msgs::Marker::ADD) {
        EXPECT_TRUE(added[m.ns].insert(m.id).second) << "marker " << m.ns << "/" << m.id << " twice in one array";
        if (m.ns == "labels") {
          EXPECT_FALSE(m.text.empty());
        }
      } else if (m.action == visualization_msgs::Marker::DELETE) {
        deleted[m.ns].insert(m.id);
      }
    }
    EXPECT_EQ(added["labels"], added["joints"]) << "one label per joint set";
    for (int key : previous) {
      if (added["labels"].count(key)) continue;
      ++deletions;
      EXPECT_TRUE(deleted["labels"].count(key) && deleted["joints"].count(key) && deleted["bones"].count(key))
          << "person " << key << " left without being deleted";
    }
    previous = added["labels"];
  }
  std::map<std::size_t, int> shown_counts;  // how many people each array showed: said when the check fails
  for (const visualization_msgs::MarkerArray& array : g->markers) {
    std::size_t labels = 0;
    for (const visualization_msgs::Marker& m : array.markers) labels += m.ns == "labels" && m.action == 0 ? 1 : 0;
    ++shown_counts[labels];
  }
  std::string histogram;
  for (const auto& [n, count] : shown_counts)
    histogram += " " + std::to_string(n) + " people: " + std::to_string(count);
  EXPECT_GE(deletions, 1) << "the facilitator's second away deleted nobody;" << histogram;
}

TEST(RosInterface, EveryNodeReportsDiagnostics) {
  auto status_of = [](const std::string& prefix) -> const std::map<std::string, std::string>* {
    for (const auto& [name, values] : g->statuses)
      if (name.rfind(prefix, 0) == 0) return &values;
    return nullptr;
  };
  // diagnostic_updater names a status "<node name without the leading slash>: <task>".
  for (const char* node :
       {"theta/theta_driver: ", "pose_node: ", "policy_node: ", "retarget_node: ", "people_view_node: "}) {
    bool any = false;
    for (const auto& [name, values] : g->statuses) any = any || name.rfind(node, 0) == 0;
    EXPECT_TRUE(any) << "no diagnostics from " << node;
  }
  const auto* in_view = status_of("pose_node: facilitator in view");
  ASSERT_NE(in_view, nullptr);
  EXPECT_TRUE(in_view->count("share with a facilitator in view"));
  EXPECT_TRUE(in_view->count("frame median ms"));
  const auto* robot = status_of("retarget_node: robot");
  ASSERT_NE(robot, nullptr);
  EXPECT_EQ(robot->at("mode"), "commands only");
  const auto* rate = status_of("pose_node: frames in");
  ASSERT_NE(rate, nullptr);
  EXPECT_TRUE(rate->count("Actual frequency (Hz)") || rate->count("Events in window")) << "no rate in the rate status";
  const auto* source = status_of("theta/theta_driver: source");
  ASSERT_NE(source, nullptr);
  EXPECT_TRUE(source->count("frames published"));
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "ros_interface_checker");
  ros::NodeHandle nh;
  static Observed observed;
  g = &observed;
  if (!test::readRobotLimits(nh, g->limits, "ros_interface_checker")) return 1;
  std::mutex mutex;
  std::vector<ros::Subscriber> subs;
  subs.push_back(nh.subscribe<sensor_msgs::CompressedImage>("/theta/image_raw/compressed", 100,
                                                            [&](const sensor_msgs::CompressedImageConstPtr& m) {
                                                              std::lock_guard<std::mutex> lock(mutex);
                                                              g->frame_stamps.insert(m->header.stamp.toSec());
                                                              g->frame_id = m->header.frame_id;
                                                            }));
  subs.push_back(
      nh.subscribe<sensor_msgs::CameraInfo>("/theta/camera_info", 100, [&](const sensor_msgs::CameraInfoConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        g->infos.push_back(*m);
      }));
  subs.push_back(nh.subscribe<People>("/people", 100, [&](const PeopleConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    g->people_stamps.push_back(m->header.stamp);
  }));
  subs.push_back(nh.subscribe<trajectory_msgs::JointTrajectory>("/arm_controller/command", 100,
                                                                [&](const trajectory_msgs::JointTrajectoryConstPtr& m) {
                                                                  std::lock_guard<std::mutex> lock(mutex);
                                                                  g->commands.push_back(*m);
                                                                }));
  subs.push_back(
      nh.subscribe<sensor_msgs::JointState>("/joint_states", 100, [&](const sensor_msgs::JointStateConstPtr&) {
        std::lock_guard<std::mutex> lock(mutex);
        ++g->joint_states;
      }));
  subs.push_back(nh.subscribe<visualization_msgs::MarkerArray>("/people_markers", 100,
                                                               [&](const visualization_msgs::MarkerArrayConstPtr& m) {
                                                                 std::lock_guard<std::mutex> lock(mutex);
                                                                 g->markers.push_back(*m);
                                                               }));
  subs.push_back(nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 100,
                                                                [&](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
                                                                  std::lock_guard<std::mutex> lock(mutex);
                                                                  for (const auto& status : m->status) {
                                                                    auto& values = g->statuses[status.name];
                                                                    for (const auto& kv : status.values)
                                                                      values[kv.key] = kv.value;
                                                                  }
                                                                }));
  ros::AsyncSpinner spinner(2);
  spinner.start();
  // The camera loops over its 8 s of frames: 15 s from the first command (a minute at most to get there).
  const ros::WallTime start = ros::WallTime::now();
  ros::WallTime first_command;
  while (ros::ok() && (ros::WallTime::now() - start).toSec() < 75.0) {
    ros::WallDuration(0.2).sleep();
    std::lock_guard<std::mutex> lock(mutex);
    if (first_command.isZero() && !g->commands.empty()) first_command = ros::WallTime::now();
    if (!first_command.isZero() && (ros::WallTime::now() - first_command).toSec() > 15.0) break;
    if (first_command.isZero() && (ros::WallTime::now() - start).toSec() > 60.0) break;
  }
  readSystemState();
  spinner.stop();
  for (auto& s : subs) s.shutdown();
  return RUN_ALL_TESTS();
}
