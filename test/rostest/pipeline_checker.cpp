// Test node for the pipeline rostests: watches joint_states (and, for live input, the frames) while the
// pipeline runs, then checks what it saw against the URDF and the input.
//   ~fixture         the folder make_pipeline_fixture wrote (fixture.yaml)
//   ~mode            bag: the input stamps are the bag's; live: they are learned from image_raw/compressed
//   ~retarget_config the retarget YAML the pipeline runs with (for the velocity-limit time step)
//   ~time_limit      wall seconds to watch at most (60); the watch ends 3 s after joint_states stop following frames
//   ~recorded_people true when pose_node republishes a bag's People (~input people): its `people` and
//                    `plotted` are checked against the fixture's keypoints/ too
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <diffusion_facilitator/People.h>

#include "checker_support.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/retarget/joint_limits.h"
#include "diffusion_facilitator/core/retarget/retarget_config.h"
#include "diffusion_facilitator/core/session/openpose_json.h"

using namespace diffusion_facilitator;

namespace {

struct Sample {
  ros::Time stamp;
  std::vector<std::string> names;
  std::vector<double> positions;
};

struct Observed {
  std::string mode;
  std::string fixture_dir;
  ConfigNode fixture;
  RobotJointLimits limits;
  RetargetConfig retarget;
  std::vector<ros::Time> input_stamps;  // in frame order (bag: frame i; live: arrival order)
  std::vector<Sample> samples;
  std::vector<std::string> nodes_at_end;
  std::vector<std::string> tf_missing;
  bool recorded_people = false;
  std::vector<diffusion_facilitator::People> people;  // what pose_node published
  std::vector<sensor_msgs::Image> plotted;            // headers and sizes only (data dropped)
};
Observed* g = nullptr;

ros::Time bagStamp(int i) {
  return ros::Time(g->fixture.getDouble("start_stamp", 0.0) + i / g->fixture.getDouble("fps", 30.0));
}
bool isInput(const ros::Time& t) { return std::binary_search(g->input_stamps.begin(), g->input_stamps.end(), t); }
std::vector<const Sample*> actionSamples() {
  std::vector<const Sample*> out;
  for (const Sample& s : g->samples)
    if (isInput(s.stamp)) out.push_back(&s);
  return out;
}
std::vector<double> byName(const Sample& s) {  // positions in limits order
  std::vector<double> out;
  for (const JointLimit& j : g->limits.joints()) {
    const auto it = std::find(s.names.begin(), s.names.end(), j.name);
    out.push_back(it == s.names.end() ? NAN : s.positions[static_cast<std::size_t>(it - s.names.begin())]);
  }
  return out;
}

}  // namespace

TEST(Pipeline, EveryMovableJointInEveryMessage) {
  ASSERT_FALSE(g->samples.empty()) << "no joint_states received";
  std::vector<std::string> expected = g->limits.jointNames();
  std::sort(expected.begin(), expected.end());
  for (const Sample& s : g->samples) {
    std::vector<std::string> names = s.names;
    std::sort(names.begin(), names.end());
    ASSERT_EQ(names, expected);
    ASSERT_EQ(s.positions.size(), s.names.size());
  }
}

TEST(Pipeline, PositionsWithinUrdfLimits) {
  for (const Sample& s : g->samples) {
    const std::vector<double> p = byName(s);
    for (std::size_t j = 0; j < p.size(); ++j)
      ASSERT_TRUE(g->limits.joints()[j].contains(p[j], 1e-9))
          << g->limits.joints()[j].name << " = " << p[j] << " at " << s.stamp;
  }
}

TEST(Pipeline, StepsWithinUrdfVelocityLimits) {
  const auto actions = actionSamples();
  for (std::size_t i = 1; i < actions.size(); ++i) {
    const double dt = std::min((actions[i]->stamp - actions[i - 1]->stamp).toSec(), g->retarget.max_step_seconds);
    const std::vector<double> a = byName(*actions[i - 1]), b = byName(*actions[i]);
    for (std::size_t j = 0; j < a.size(); ++j)
      // Relative slack: stamps of ~1.8e9 s carry only ~0.2 us in a double.
      ASSERT_LE(std::abs(b[j] - a[j]),
                g->limits.joints()[j].velocity * g->retarget.velocity_scale * dt * (1.0 + 1e-4) + 1e-9)
          << g->limits.joints()[j].name << " between " << actions[i - 1]->stamp << " and " << actions[i]->stamp;
  }
}

TEST(Pipeline, StampsFollowTheInput) {
  const auto actions = actionSamples();
  ASSERT_GE(actions.size(), 2u);
  for (std::size_t i = 1; i < actions.size(); ++i) ASSERT_GT(actions[i]->stamp, actions[i - 1]->stamp);
  // Between the first and the last frame-driven message, nothing else (no held pose stamped "now").
  const auto first =
      std::find_if(g->samples.begin(), g->samples.end(), [](const Sample& s) { return isInput(s.stamp); });
  const auto last =
      std::find_if(g->samples.rbegin(), g->samples.rend(), [](const Sample& s) { return isInput(s.stamp); });
  for (auto it = first; it != last.base(); ++it) EXPECT_TRUE(isInput(it->stamp)) << "foreign stamp " << it->stamp;
  // Most usable frames reached the robot. Not all: on a loaded 2-core machine a live pipeline drops frames
  // rather than falling behind (small subscriber queues), and the first may go by before every node has
  // subscribed.
  const std::size_t usable = g->mode == "bag" ? g->input_stamps.size() - 2 : g->input_stamps.size() - 1;
  const auto index = [](const ros::Time& t) {
    return static_cast<long>(std::lower_bound(g->input_stamps.begin(), g->input_stamps.end(), t) -
                             g->input_stamps.begin());
  };
  std::printf("pipeline_checker: %zu joint_states from %zu usable frames (frames %ld..%ld), %zu messages in all\n",
              actions.size(), usable, index(actions.front()->stamp), index(actions.back()->stamp), g->samples.size());
  EXPECT_GE(actions.size(), usable * 3 / 4) << "of " << usable << " usable frames";
}

TEST(Pipeline, SurvivesCorruptAndWrongSizeFrames) {
  const auto actions = actionSamples();
  ASSERT_FALSE(actions.empty());
  if (g->mode == "bag") {
    const ros::Time corrupt = bagStamp(static_cast<int>(g->fixture.getInt("corrupt", 0)));
    const ros::Time wrong = bagStamp(static_cast<int>(g->fixture.getInt("wrong_size", 0)));
    for (const Sample* s : actions) {
      EXPECT_NE(s->stamp, corrupt);
      EXPECT_NE(s->stamp, wrong);
    }
    EXPECT_GT(actions.back()->stamp, std::max(corrupt, wrong)) << "no joint_states after the bad frames";
  }
  for (const char* node : {"/pose_node", "/policy_node", "/retarget_node", "/robot_state_publisher"})
    EXPECT_NE(std::find(g->nodes_at_end.begin(), g->nodes_at_end.end(), node), g->nodes_at_end.end())
        << node << " is no longer running";
}

TEST(Pipeline, HoldsThePoseWhileTheFacilitatorIsMissing) {
  if (g->mode != "bag") GTEST_SKIP() << "live stamps do not say which recorded frame they are";
  const ros::Time from = bagStamp(static_cast<int>(g->fixture.getInt("missing_from", 0)));
  const ros::Time to = bagStamp(static_cast<int>(g->fixture.getInt("missing_to", 0)));
  const auto actions = actionSamples();
  const Sample* before = nullptr;
  std::size_t during = 0;
  for (const Sample* s : actions) {
    if (s->stamp < from) before = s;
    if (s->stamp < from || s->stamp >= to) continue;
    ++during;
    ASSERT_NE(before, nullptr);
    EXPECT_EQ(byName(*s), byName(*before)) << "moved at " << s->stamp << " while the facilitator was not seen";
  }
  EXPECT_GE(during, 20u) << "the frames without a facilitator should still give (held) joint_states";
}

TEST(Pipeline, TheRobotActuallyGestures) {
  // The facilitator gestures: the arm joints must travel, or the checks above prove nothing.
  const auto actions = actionSamples();
  ASSERT_FALSE(actions.empty());
  const int roll = g->limits.indexOf("right_shoulder_roll");
  double lo = 1e9, hi = -1e9;
  for (const Sample* s : actions) {
    const double v = byName(*s)[static_cast<std::size_t>(roll)];
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // The simulated clip's facilitator swings the roll over about 0.45 rad (0.07-0.54); a pipeline that
  // lost the facilitator's motion would barely move it. 0.25 leaves room for dropped frames.
  EXPECT_GT(hi - lo, 0.25) << "right_shoulder_roll only moved between " << lo << " and " << hi;
}

TEST(Pipeline, RepublishesTheRecordedPeople) {
  if (!g->recorded_people) GTEST_SKIP() << "pose_node runs an estimator here";
  const std::vector<PeopleFrame> expected = readOpenPoseJsonFolder(g->fixture_dir + "/keypoints");
  const int corrupt = static_cast<int>(g->fixture.getInt("corrupt", -1));
  const int wrong = static_cast<int>(g->fixture.getInt("wrong_size", -1));
  const int nan_frame = static_cast<int>(g->fixture.getInt("nan_frame", -1));
  std::size_t matched = 0;
  bool saw_nan_frame = false;
  for (const auto& msg : g->people) {
    const auto it = std::lower_bound(g->input_stamps.begin(), g->input_stamps.end(), msg.header.stamp);
    ASSERT_TRUE(it != g->input_stamps.end() && *it == msg.header.stamp) << "foreign stamp " << msg.header.stamp;
    const int i = static_cast<int>(it - g->input_stamps.begin());
    ASSERT_NE(i, corrupt) << "a message with a 24-keypoint person was passed on";
    ASSERT_NE(i, wrong) << "a message in a 640x480 pixel space was passed on";
    const PeopleFrame& want = expected.at(static_cast<std::size_t>(i));
    EXPECT_EQ(msg.image_width, 1920u);
    ASSERT_EQ(msg.people.size(), want.people.size()) << "frame " << i;
    for (std::size_t p = 0; p < want.people.size(); ++p) {
      EXPECT_EQ(msg.people[p].id, want.people[p].id);
      EXPECT_EQ(msg.people[p].role, static_cast<std::uint8_t>(want.people[p].role)) << "frame " << i;
      for (std::size_t k = 0; k < 25; ++k) {
        const Keypoint& w = want.people[p].keypoints[k];
        const auto& got = msg.people[p].keypoints[k];
        if (i == nan_frame && p == 0 && k == kRWrist) {
          EXPECT_EQ(got.confidence, 0.0f) << "a NaN keypoint should be passed on as missing";
          saw_nan_frame = true;
          continue;
        }
        ASSERT_NEAR(got.confidence, w.valid() ? w.confidence : 0.0, 1e-4)
            << "frame " << i << " person " << p << " keypoint " << k;
        if (!w.valid()) continue;
        ASSERT_NEAR(got.x, w.x, 0.01) << "frame " << i << " person " << p << " keypoint " << k;
        ASSERT_NEAR(got.y, w.y, 0.01) << "frame " << i << " person " << p << " keypoint " << k;
      }
    }
    ++matched;
  }
  EXPECT_GE(matched, (g->input_stamps.size() - 2) * 3 / 4) << "people messages republished";
  EXPECT_TRUE(saw_nan_frame) << "the frame with a NaN keypoint did not come through";
  ASSERT_FALSE(g->plotted.empty()) << "no plotted observation published";
  for (const auto& img : g->plotted) {
    EXPECT_EQ(img.width, 128u);
    EXPECT_EQ(img.height, 128u);
    EXPECT_TRUE(std::binary_search(g->input_stamps.begin(), g->input_stamps.end(), img.header.stamp));
  }
}

TEST(Pipeline, TfFramesForRobotCameraAndPeople) {
  for (const std::string& f : g->tf_missing) ADD_FAILURE() << "no transform base_link -> " << f;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "pipeline_checker");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  static Observed observed;
  g = &observed;
  try {
    g->mode = pnh.param<std::string>("mode", "bag");
    g->fixture_dir = pnh.param<std::string>("fixture", "");
    g->fixture = ConfigNode::loadFile(g->fixture_dir + "/fixture.yaml");
    g->recorded_people = pnh.param("recorded_people", false);
    g->limits = test::robotLimitsFromParameter(nh);
    const std::string rc = pnh.param<std::string>("retarget_config", "");
    g->retarget = rc.empty() ? RetargetConfig::defaults() : RetargetConfig::fromConfig(ConfigNode::loadFile(rc));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_checker: %s\n", e.what());
    return 1;
  }
  if (g->mode == "bag")
    for (int i = 0; i < g->fixture.getInt("frames", 0); ++i) g->input_stamps.push_back(bagStamp(i));

  std::mutex mutex;
  ros::WallTime last_action = ros::WallTime::now();
  bool got_action = false;
  std::set<ros::Time> live_stamps;
  ros::Subscriber frames;
  if (g->mode == "live")
    frames = nh.subscribe<sensor_msgs::CompressedImage>("image_raw/compressed", 50,
                                                        [&](const sensor_msgs::CompressedImageConstPtr& m) {
                                                          std::lock_guard<std::mutex> lock(mutex);
                                                          live_stamps.insert(m->header.stamp);
                                                        });
  ros::Subscriber joints =
      nh.subscribe<sensor_msgs::JointState>("joint_states", 100, [&](const sensor_msgs::JointStateConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        g->samples.push_back({m->header.stamp, m->name, m->position});
        const bool from_frame =
            g->mode == "bag" ? std::binary_search(g->input_stamps.begin(), g->input_stamps.end(), m->header.stamp)
                             : live_stamps.count(m->header.stamp) > 0;
        if (from_frame) {
          got_action = true;
          last_action = ros::WallTime::now();
        }
      });
  ros::Subscriber people, plotted;
  if (g->recorded_people) {
    people =
        nh.subscribe<diffusion_facilitator::People>("people", 100, [&](const diffusion_facilitator::PeopleConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex);
          g->people.push_back(*m);
        });
    plotted = nh.subscribe<sensor_msgs::Image>("plotted", 100, [&](const sensor_msgs::ImageConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      sensor_msgs::Image header_only;
      header_only.header = m->header;
      header_only.width = m->width;
      header_only.height = m->height;
      g->plotted.push_back(header_only);
    });
  }
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const double time_limit = pnh.param("time_limit", 60.0);
  const ros::WallTime start = ros::WallTime::now();
  while (ros::ok() && (ros::WallTime::now() - start).toSec() < time_limit) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (got_action && (ros::WallTime::now() - last_action).toSec() > 3.0) break;
    }
    ros::WallDuration(0.1).sleep();
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (g->mode == "live") g->input_stamps.assign(live_stamps.begin(), live_stamps.end());
  }
  frames.shutdown();
  joints.shutdown();
  people.shutdown();
  plotted.shutdown();
  ros::master::getNodes(g->nodes_at_end);
  for (const std::string f :
       {"camera", "right_hand", "left_hand", "head", "participant_1", "participant_3", "participant_5"})
    if (!tf_buffer.canTransform("base_link", f, ros::Time(0), ros::Duration(1.0))) g->tf_missing.push_back(f);
  spinner.stop();
  return RUN_ALL_TESTS();
}
