// Test node of the fault-injection suite's burst case (test/fault/retarget_burst.test): sends retarget_node
// a burst of facilitator actions stamped a frame period apart but published far faster than real time (a
// backlog, a bag replayed fast, a misbehaving publisher), swinging both arms between up and down, and checks
// the robot's commanded joint_states against the URDF's velocity limits in wall-clock time (arrival) and in
// stamp time.
//   ~actions       actions in the burst (200)
//   ~stamp_step    seconds between their stamps (0.1)
//   ~publish_gap   wall seconds between their publications (0.005: 20 x faster than the stamps)
//   ~block         consecutive actions asking for the same pose before the arms swing (20)
//   ~jitter        wall seconds of delivery jitter the wall-clock check allows (0.1)
//
// Why blocks and a 0.1 s allowance: the node limits its speed by its own clock, the checker only sees when
// a command arrived, and on a loaded 2-core CI machine a process can be descheduled for tens of
// milliseconds, so that queued commands arrive bunched (an earlier version swung every action, with the
// arms at their limit throughout, and allowed 0.02 s; it failed once in CI, most likely so). Holding each
// pose for a block of 20 actions (0.1 s of wall time, 2 s of stamps) keeps the check sharp with the larger
// allowance: a node that limited by stamp time only fails it (measured: left_elbow moved 0.42 rad in 0.010 s
// of wall time, where 0.33 rad is allowed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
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
  ros::WallTime arrival;          // when the subscription received it (before the callback queue)
  std::vector<double> positions;  // in limits order
};

struct Observed {
  RobotJointLimits limits;
  double jitter = 0.1;
  double stamp_step = 0.1;
  ros::WallTime burst_start, burst_end;
  std::vector<Sample> samples;  // the commands that answered the burst's actions
};
Observed* g = nullptr;

double limitOf(const JointLimit& j) {
  const RetargetConfig retarget = RetargetConfig::defaults();
  const double v = std::isfinite(j.velocity) ? j.velocity : retarget.default_velocity;
  return v * retarget.velocity_scale;
}

// Both arms raised (up) or hanging (down), at the image centre: shoulders 100 px apart.
diffusion_facilitator::FacilitatorAction action(bool up, const ros::Time& stamp) {
  diffusion_facilitator::FacilitatorAction a;
  a.header.stamp = stamp;
  a.header.frame_id = "camera";
  a.image_width = 1920;
  a.image_height = 960;
  a.source = "observed";
  a.steps = 1;
  a.step_period = 1.0f / 29.97f;
  const double cx = 960.0, cy = 480.0, arm = up ? -1.0 : 1.0;
  const struct {
    const char* name;
    double x, y;
  } joints[] = {{"Nose", cx, cy - 45.0},
                {"Neck", cx, cy},
                {"RShoulder", cx - 50.0, cy},
                {"LShoulder", cx + 50.0, cy},
                {"RElbow", cx - 50.0 - (up ? 40.0 : 0.0), cy + arm * 75.0},
                {"LElbow", cx + 50.0 + (up ? 40.0 : 0.0), cy + arm * 75.0},
                {"RWrist", cx - 50.0 - (up ? 20.0 : 0.0), cy + arm * 145.0},
                {"LWrist", cx + 50.0 + (up ? 20.0 : 0.0), cy + arm * 145.0}};
  for (const auto& j : joints) {
    a.joint_names.push_back(j.name);
    diffusion_facilitator::Keypoint2D k;
    k.x = static_cast<float>(j.x);
    k.y = static_cast<float>(j.y);
    k.confidence = 0.9f;
    a.current.push_back(k);
    a.dx.push_back(0.0f);
    a.dy.push_back(0.0f);
  }
  return a;
}

}  // namespace

TEST(VelocityBurst, TheBurstReachedTheRobotFasterThanRealTime) {
  ASSERT_GE(g->samples.size(), 50u) << "too few joint_states answered the burst";
  const double wall = (g->samples.back().arrival - g->samples.front().arrival).toSec();
  const double stamps = (g->samples.back().stamp - g->samples.front().stamp).toSec();
  std::printf("velocity_burst_checker: %zu commands over %.2f s of stamps arrived within %.2f s\n", g->samples.size(),
              stamps, wall);
  EXPECT_LT(wall * 4.0, stamps) << "the burst was not faster than real time: nothing to test";
}

TEST(VelocityBurst, WithinUrdfVelocityLimitsInWallClockTime) {
  // Over every span of the burst, |dq| <= limit * (wall time + jitter): the robot follows each command as it
  // arrives, whatever its stamp says.
  for (std::size_t j = 0; j < g->limits.joints().size(); ++j) {
    const JointLimit& limit = g->limits.joints()[j];
    const double v = limitOf(limit);
    for (std::size_t a = 0; a < g->samples.size(); ++a)
      for (std::size_t b = a + 1; b < g->samples.size(); ++b) {
        const double dt = (g->samples[b].arrival - g->samples[a].arrival).toSec();
        const double moved = std::abs(g->samples[b].positions[j] - g->samples[a].positions[j]);
        ASSERT_LE(moved, v * (dt + g->jitter) + 1e-9)
            << limit.name << " moved " << moved << " rad in " << dt << " s of wall time (limit " << v << " rad/s)";
      }
  }
}

TEST(VelocityBurst, WithinUrdfVelocityLimitsInStampTime) {
  const RetargetConfig retarget = RetargetConfig::defaults();
  for (std::size_t i = 1; i < g->samples.size(); ++i) {
    const double dt = std::min((g->samples[i].stamp - g->samples[i - 1].stamp).toSec(), retarget.max_step_seconds);
    for (std::size_t j = 0; j < g->limits.joints().size(); ++j)
      ASSERT_LE(std::abs(g->samples[i].positions[j] - g->samples[i - 1].positions[j]),
                limitOf(g->limits.joints()[j]) * dt * (1.0 + 1e-4) + 1e-9)
          << g->limits.joints()[j].name << " at " << g->samples[i].stamp;
  }
}

TEST(VelocityBurst, TheArmsMovedAtTheirLimit) {
  // The limit is what held the arms back (they were asked to swing 200 times): an elbow or shoulder travelled
  // at least a third of what its limit allows in the burst's wall time. A node that stopped moving would
  // pass the limit checks vacuously.
  const double wall = (g->samples.back().arrival - g->samples.front().arrival).toSec();
  double best = 0.0;
  for (std::size_t j = 0; j < g->limits.joints().size(); ++j) {
    const JointLimit& limit = g->limits.joints()[j];
    if (limit.name.find("elbow") == std::string::npos && limit.name.find("shoulder") == std::string::npos) continue;
    double travel = 0.0;
    for (std::size_t i = 1; i < g->samples.size(); ++i)
      travel += std::abs(g->samples[i].positions[j] - g->samples[i - 1].positions[j]);
    best = std::max(best, travel / (limitOf(limit) * wall));
  }
  std::printf("velocity_burst_checker: the busiest arm joint moved at %.0f%% of its limit\n", 100.0 * best);
  EXPECT_GE(best, 1.0 / 3.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "velocity_burst_checker");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  static Observed observed;
  g = &observed;
  if (!test::readRobotLimits(nh, g->limits, "velocity_burst_checker")) return 1;
  const int count = pnh.param("actions", 200);
  g->stamp_step = pnh.param("stamp_step", 0.1);
  const double publish_gap = pnh.param("publish_gap", 0.005);
  const int block = std::max(1, pnh.param("block", 20));
  g->jitter = pnh.param("jitter", 0.1);

  std::mutex mutex;
  std::vector<Sample> received;
  // The receipt time is taken by the transport thread, so a busy callback queue does not bunch arrivals;
  // without simulated time it is the wall clock.
  const boost::function<void(const ros::MessageEvent<sensor_msgs::JointState const>&)> on_joints =
      [&](const ros::MessageEvent<sensor_msgs::JointState const>& event) {
        const sensor_msgs::JointState& m = *event.getConstMessage();
        const ros::Time receipt = event.getReceiptTime();
        Sample s{m.header.stamp, ros::WallTime(receipt.sec, receipt.nsec), test::positionsInLimitsOrder(m, g->limits)};
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back(std::move(s));
      };
  ros::Subscriber joints = nh.subscribe<sensor_msgs::JointState>("joint_states", 1000, on_joints);
  ros::Publisher pub = nh.advertise<diffusion_facilitator::FacilitatorAction>("facilitator_action", 1000);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime wait_start = ros::WallTime::now();
  while (ros::ok() && (pub.getNumSubscribers() == 0 || joints.getNumPublishers() == 0) &&
         (ros::WallTime::now() - wait_start).toSec() < 30.0)
    ros::WallDuration(0.05).sleep();

  // At rest first (arms down), then the burst; the stamps run on from a fixed origin, 0.1 s apart.
  const ros::Time origin(1000.0);
  pub.publish(action(false, origin));
  ros::WallDuration(1.0).sleep();
  std::vector<ros::Time> burst_stamps;
  for (int i = 1; i <= count; ++i) {
    const ros::Time stamp = origin + ros::Duration(g->stamp_step * i);
    burst_stamps.push_back(stamp);
    pub.publish(action(((i - 1) / block) % 2 == 0, stamp));
    ros::WallDuration(publish_gap).sleep();
  }
  ros::WallDuration(1.5).sleep();
  joints.shutdown();
  spinner.stop();
  // The commands that answered the burst's actions (retarget_node stamps a command with its action's stamp;
  // the held pose it republishes is stamped now).
  for (const Sample& s : received)
    if (std::binary_search(burst_stamps.begin(), burst_stamps.end(), s.stamp)) g->samples.push_back(s);
  return RUN_ALL_TESTS();
}
