// rostest checker: what people_replay_node publishes matches the recorded OpenPose JSON it reads.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <diffusion_facilitator/People.h>

#include <cmath>
#include <mutex>
#include <set>
#include <vector>

namespace {

std::vector<diffusion_facilitator::People> collect(std::size_t count, double timeout_s) {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<diffusion_facilitator::People> received;
  ros::Subscriber sub = nh.subscribe<diffusion_facilitator::People>(
      "people", 50, [&](const diffusion_facilitator::People::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back(*msg);
      });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (received.size() >= count) break;
    }
    ros::WallDuration(0.01).sleep();
  }
  return received;
}

TEST(PeopleReplay, PublishesRecordedKeypoints) {
  const auto msgs = collect(12, 30.0);
  ASSERT_GE(msgs.size(), 12u) << "people_replay_node published too few messages";
  bool saw_empty = false;
  std::set<int> frames_seen;
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    const auto& m = msgs[i];
    EXPECT_EQ(m.header.frame_id, "theta_z1");
    EXPECT_EQ(m.image_width, 1920u);
    EXPECT_EQ(m.image_height, 960u);
    if (i > 0) {
      EXPECT_GE(m.header.stamp.toSec(), msgs[i - 1].header.stamp.toSec());
    }
    if (m.people.empty()) {
      saw_empty = true;  // frame 3 of the sample has nobody in it
      continue;
    }
    ASSERT_EQ(m.people.size(), 2u);
    for (const auto& p : m.people) {
      ASSERT_EQ(p.keypoints.size(), 25u);
      EXPECT_FLOAT_EQ(p.keypoints[4].y, 340.0f);  // RWrist y = 300 + 4 * 10
      EXPECT_FLOAT_EQ(p.keypoints[20].confidence, 0.0f);
    }
    EXPECT_EQ(m.people[0].id, 0);
    EXPECT_EQ(m.people[1].id, 1);
    // Person 1's right wrist is at x = 1012 + 1.5 * frame in the sample: recover which frame this was.
    const double frame = (m.people[1].keypoints[4].x - 1012.0) / 1.5;
    EXPECT_NEAR(frame, std::round(frame), 1e-3);
    EXPECT_NEAR(m.people[0].keypoints[4].x - 112.0, 1.5 * frame, 1e-3);
    frames_seen.insert(static_cast<int>(std::lround(frame)));
  }
  EXPECT_TRUE(saw_empty);
  EXPECT_EQ(frames_seen, (std::set<int>{0, 1, 2, 4, 5}));
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "people_replay_checker");
  ros::NodeHandle nh;  // keeps the node alive for the whole run
  return RUN_ALL_TESTS();
}
