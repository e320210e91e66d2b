// Test node of the closed-loop rostest (robot.launch with the robot in the facilitator's seat): watches
// joint_states and facilitator_action while the pipeline runs on a session without a human facilitator,
// then checks that the robot moved on its own generated pose, safely.
//   ~min_head_travel, ~min_arm_travel  radians of summed |step| a head joint and an arm joint must travel
//   ~time_limit       wall seconds to watch at most (60); the watch ends 3 s after the actions stop
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>

#include <diffusion_facilitator/FacilitatorAction.h>

#include "checker_support.h"
#include "diffusion_facilitator/core/retarget/joint_limits.h"
#include "diffusion_facilitator/core/retarget/retarget_config.h"

using namespace diffusion_facilitator;

namespace {

struct Sample {
  ros::Time stamp;
  ros::WallTime arrival;
  std::vector<double> positions;  // in limits order, NaN where the message lacks the joint
};

struct Observed {
  RobotJointLimits limits;
  double min_head_travel = 0.05;
  double min_arm_travel = 0.2;
  std::vector<Sample> samples;
  std::vector<diffusion_facilitator::FacilitatorAction> actions;
  std::vector<std::string> nodes_at_end;
};
Observed* g = nullptr;

// Summed |step| of the joint over the run.
double travel(const std::string& joint) {
  const auto j = static_cast<std::size_t>(g->limits.indexOf(joint));
  double sum = 0.0;
  for (std::size_t i = 1; i < g->samples.size(); ++i)
    sum += std::abs(g->samples[i].positions[j] - g->samples[i - 1].positions[j]);
  return sum;
}

}  // namespace

TEST(ClosedLoop, EveryCommandFiniteAndWithinUrdfPositionLimits) {
  ASSERT_GE(g->samples.size(), 60u) << "too few joint_states";
  for (const Sample& s : g->samples)
    for (std::size_t j = 0; j < s.positions.size(); ++j) {
      const JointLimit& limit = g->limits.joints()[j];
      ASSERT_TRUE(std::isfinite(s.positions[j])) << limit.name << " missing or not finite at " << s.stamp;
      ASSERT_TRUE(limit.contains(s.positions[j], 1e-9)) << limit.name << " = " << s.positions[j] << " at " << s.stamp;
    }
}

TEST(ClosedLoop, EveryStepWithinUrdfVelocityLimits) {
  // Commanded steps between consecutive frames: |dq| <= velocity * dt (the frame stamps' dt, as the
  // retargeter limits them; at most retarget's max_step_seconds).
  const RetargetConfig retarget = RetargetConfig::defaults();
  for (std::size_t i = 1; i < g->samples.size(); ++i) {
    const double dt = std::min((g->samples[i].stamp - g->samples[i - 1].stamp).toSec(), retarget.max_step_seconds);
    ASSERT_GT(dt, 0.0) << "stamps do not increase at " << g->samples[i].stamp;
    for (std::size_t j = 0; j < g->limits.joints().size(); ++j) {
      const JointLimit& limit = g->limits.joints()[j];
      ASSERT_LE(std::abs(g->samples[i].positions[j] - g->samples[i - 1].positions[j]),
                limit.velocity * retarget.velocity_scale * dt * (1.0 + 1e-4) + 1e-9)
          << limit.name << " between " << g->samples[i - 1].stamp << " and " << g->samples[i].stamp;
    }
  }
}

TEST(ClosedLoop, HeadAndArmsMoveOnTheGeneratedPose) {
  // No human facilitator is in view: without the closed loop the robot would hold still.
  const double head = std::max(travel("head_pan"), travel("head_tilt"));
  double arm = 0.0;
  for (const char* j : {"right_shoulder_pitch", "right_shoulder_roll", "right_elbow", "left_shoulder_pitch",
                        "left_shoulder_roll", "left_elbow"})
    arm = std::max(arm, travel(j));
  std::printf("closed_loop_checker: %zu joint_states, head travel %.3f rad, arm travel %.3f rad\n", g->samples.size(),
              head, arm);
  EXPECT_GE(head, g->min_head_travel);
  EXPECT_GE(arm, g->min_arm_travel);
}

TEST(ClosedLoop, ActionsCarryTheGeneratedPose) {
  ASSERT_FALSE(g->actions.empty()) << "no facilitator_action received";
  for (const auto& a : g->actions) {
    ASSERT_EQ(a.source, "generated");
    ASSERT_EQ(a.current.size(), a.joint_names.size());
    // The joints the retargeter reads are always part of the generated pose; a joint the training
    // facilitator rarely showed (the far ear) is not part of the rest pose and stays missing.
    for (std::size_t c = 0; c < a.current.size(); ++c) {
      const auto& k = a.current[c];
      ASSERT_TRUE(std::isfinite(k.x) && std::isfinite(k.y));
      for (const char* needed : {"Nose", "Neck", "RShoulder", "RElbow", "RWrist", "LShoulder", "LElbow", "LWrist"})
        if (a.joint_names[c] == needed) {
          ASSERT_GT(k.confidence, 0.0f) << "the generated facilitator lacks " << needed;
        }
    }
    for (float v : a.dx) ASSERT_TRUE(std::isfinite(v));
    for (float v : a.dy) ASSERT_TRUE(std::isfinite(v));
  }
}

TEST(ClosedLoop, EveryNodeAliveAtTheEnd) {
  for (const char* node : {"/capture_node", "/pose_node", "/policy_node", "/retarget_node", "/robot_state_publisher"})
    EXPECT_NE(std::find(g->nodes_at_end.begin(), g->nodes_at_end.end(), node), g->nodes_at_end.end())
        << node << " is no longer running";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "closed_loop_checker");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  static Observed observed;
  g = &observed;
  if (!test::readRobotLimits(nh, g->limits, "closed_loop_checker")) return 1;
  g->min_head_travel = pnh.param("min_head_travel", g->min_head_travel);
  g->min_arm_travel = pnh.param("min_arm_travel", g->min_arm_travel);

  std::mutex mutex;
  ros::WallTime last = ros::WallTime::now();
  bool got = false;
  ros::Subscriber joints =
      nh.subscribe<sensor_msgs::JointState>("joint_states", 100, [&](const sensor_msgs::JointStateConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        Sample s{m->header.stamp, ros::WallTime::now(), test::positionsInLimitsOrder(*m, g->limits)};
        g->samples.push_back(std::move(s));
      });
  ros::Subscriber actions = nh.subscribe<diffusion_facilitator::FacilitatorAction>(
      "facilitator_action", 100, [&](const diffusion_facilitator::FacilitatorActionConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        g->actions.push_back(*m);
        got = true;
        last = ros::WallTime::now();
      });
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const double time_limit = pnh.param("time_limit", 60.0);
  const ros::WallTime start = ros::WallTime::now();
  while (ros::ok() && (ros::WallTime::now() - start).toSec() < time_limit) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (got && (ros::WallTime::now() - last).toSec() > 3.0) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  joints.shutdown();
  actions.shutdown();
  // Only the frame-driven commands (an action's stamp): not the held pose retarget_node republishes, stamped
  // now, once the input has ended.
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::set<ros::Time> action_stamps;
    for (const auto& a : g->actions) action_stamps.insert(a.header.stamp);
    std::vector<Sample> driven;
    for (const Sample& s : g->samples)
      if (action_stamps.count(s.stamp)) driven.push_back(s);
    g->samples = std::move(driven);
  }
  ros::master::getNodes(g->nodes_at_end);
  spinner.stop();
  return RUN_ALL_TESTS();
}
