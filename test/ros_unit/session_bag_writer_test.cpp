// A simulated session written to a bag and read back with rosbag::View: topics, counts, stamps, content.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <opencv2/imgcodecs.hpp>

#include <diffusion_facilitator/People.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/sim/scene_renderer.h"
#include "diffusion_facilitator/core/sim/simulator.h"
#include "diffusion_facilitator/ros/people_conversions.h"
#include "diffusion_facilitator/ros/session_bag_writer.h"

namespace diffusion_facilitator {
namespace {
namespace fs = std::filesystem;

fs::path makeSession(const std::string& tag, bool images) {
  const fs::path dir = fs::temp_directory_path() / ("df_bag_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ConfigNode cfg;
  cfg.set("duration_s", "0.5");
  const SimulatorConfig c = loadSimulatorConfig(cfg);
  Simulator sim(c);
  SceneRenderer renderer(c, sim.shapes(), sim.seatFrames(), 1);
  SessionWriterOptions o;
  o.images = images;
  SessionWriter w(dir.string(), o);
  while (!sim.done()) {
    const SimFrame& f = sim.step();
    if (images) {
      const cv::Mat img = renderer.render(f);
      w.writeFrame(f.keypoints, &f.truth, &img);
    } else {
      w.writeFrame(f.keypoints, &f.truth);
    }
  }
  w.finish(sim.sessionInfo(tag));
  return dir;
}

// Bags go next to the session folder: writeSessionBag refuses a bag inside its input.
std::string bagNextTo(const fs::path& dir, const std::string& name) {
  const std::string p = dir.string() + "_" + name;
  fs::remove(p);
  fs::remove(p + ".tmp");
  return p;
}

std::string contents(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

TEST(SessionBagWriter, WritesImagesCameraInfoAndPeopleAtTheFrameRate) {
  ros::Time::init();
  const fs::path dir = makeSession("full", true);
  const Session s = Session::open(dir.string());
  const std::string bag_path = bagNextTo(dir, "session.bag");
  SessionBagOptions o;
  o.camera = "theta";
  o.ground_truth_topic = "people_ground_truth";
  o.start_time = 100.0;
  const SessionBagSummary sum = writeSessionBag(s, bag_path, o);
  EXPECT_EQ(sum.frames, s.frameCount());

  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  std::map<std::string, int> counts;
  std::map<std::string, std::vector<double>> stamps;
  for (const rosbag::MessageInstance& m : view) {
    ++counts[m.getTopic()];
    if (auto img = m.instantiate<sensor_msgs::CompressedImage>()) {
      EXPECT_EQ(img->format, "bgr8; jpeg compressed bgr8");
      EXPECT_EQ(img->header.frame_id, "camera");
      stamps[m.getTopic()].push_back(img->header.stamp.toSec());
      if (img->header.seq == 3) {
        const cv::Mat decoded = cv::imdecode(img->data, cv::IMREAD_COLOR);
        EXPECT_EQ(decoded.cols, 1920);
        EXPECT_EQ(decoded.rows, 960);
      }
      EXPECT_EQ(m.getTime(), img->header.stamp);
    } else if (auto ci = m.instantiate<sensor_msgs::CameraInfo>()) {
      EXPECT_EQ(ci->width, 1920u);
      EXPECT_EQ(ci->height, 960u);
      stamps[m.getTopic()].push_back(ci->header.stamp.toSec());
    } else if (auto people = m.instantiate<People>()) {
      stamps[m.getTopic()].push_back(people->header.stamp.toSec());
      ASSERT_EQ(people->people.size(), 6u);
      if (m.getTopic() == "/people" && people->header.seq == 2) {
        const PeopleFrame back = fromPeopleMsg(*people);
        const PeopleFrame& orig = s.keypoints(2);
        ASSERT_NE(back.facilitator(), nullptr);
        EXPECT_EQ(back.facilitator()->id, 0);
        EXPECT_NEAR(back.people[1].keypoints[1].x, orig.people[1].keypoints[1].x, 1e-3);
        EXPECT_EQ(people->image_width, 1920u);
      }
    }
  }
  const int n = static_cast<int>(s.frameCount());
  EXPECT_EQ(counts["/theta/image_raw/compressed"], n);
  EXPECT_EQ(counts["/theta/camera_info"], n);
  EXPECT_EQ(counts["/people"], n);
  EXPECT_EQ(counts["/people_ground_truth"], n);
  for (const auto& [topic, ts] : stamps) {
    ASSERT_EQ(static_cast<int>(ts.size()), n) << topic;
    for (int i = 0; i < n; ++i) EXPECT_NEAR(ts[i], 100.0 + i / 29.97, 1e-6) << topic;
  }
  bag.close();
  fs::remove(bag_path);
  fs::remove_all(dir);
}

TEST(SessionBagWriter, KeypointsOnlySessionHasNoImageTopic) {
  ros::Time::init();
  const fs::path dir = makeSession("kp", false);
  const Session s = Session::open(dir.string());
  const std::string bag_path = bagNextTo(dir, "kp.bag");
  const SessionBagSummary sum = writeSessionBag(s, bag_path, SessionBagOptions{});
  EXPECT_EQ(sum.images, 0);
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View images(bag, rosbag::TopicQuery(std::vector<std::string>{"/image_raw/compressed"}));
  EXPECT_EQ(images.size(), 0u);
  rosbag::View people(bag, rosbag::TopicQuery(std::vector<std::string>{"/people"}));
  EXPECT_EQ(static_cast<std::int64_t>(people.size()), s.frameCount());
  bag.close();
  fs::remove(bag_path);
  fs::remove_all(dir);
}

TEST(SessionBagWriter, MissingFrameIsAFormatErrorAndLeavesNoBag) {
  ros::Time::init();
  const fs::path dir = makeSession("missing", true);
  fs::remove(dir / "frames" / sessionFrameFileName(4));
  const Session s = Session::open(dir.string());
  const std::string bag_path = bagNextTo(dir, "bad.bag");
  EXPECT_THROW(writeSessionBag(s, bag_path, SessionBagOptions{}), FormatError);
  EXPECT_FALSE(fs::exists(bag_path));
  EXPECT_FALSE(fs::exists(bag_path + ".tmp"));
  // With --overwrite, the failure leaves the existing bag as it was.
  { std::ofstream(bag_path) << "old bag"; }
  SessionBagOptions o;
  o.overwrite = true;
  EXPECT_THROW(writeSessionBag(s, bag_path, o), FormatError);
  EXPECT_EQ(contents(bag_path), "old bag");
  EXPECT_FALSE(fs::exists(bag_path + ".tmp"));
  fs::remove(bag_path);
  fs::remove_all(dir);
}

TEST(SessionBagWriter, RefusesAnExistingBagWithoutOverwriteAndReplacesItWith) {
  ros::Time::init();
  const fs::path dir = makeSession("exists", false);
  const Session s = Session::open(dir.string());
  const std::string bag_path = bagNextTo(dir, "exists.bag");
  { std::ofstream(bag_path) << "old bag"; }
  try {
    writeSessionBag(s, bag_path, SessionBagOptions{});
    ADD_FAILURE() << "an existing bag was replaced without overwrite";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing was overwritten"), std::string::npos) << e.what();
  }
  EXPECT_EQ(contents(bag_path), "old bag");
  EXPECT_FALSE(fs::exists(bag_path + ".tmp"));
  SessionBagOptions o;
  o.overwrite = true;
  const SessionBagSummary sum = writeSessionBag(s, bag_path, o);
  EXPECT_FALSE(fs::exists(bag_path + ".tmp"));
  rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
  rosbag::View people(bag, rosbag::TopicQuery(std::vector<std::string>{"/people"}));
  EXPECT_EQ(static_cast<std::int64_t>(people.size()), sum.frames);
  bag.close();
  fs::remove(bag_path);
  fs::remove_all(dir);
}

TEST(SessionBagWriter, RefusesABagInsideTheSessionOrOnAFolderOrDevice) {
  ros::Time::init();
  const fs::path dir = makeSession("inside", false);
  const Session s = Session::open(dir.string());
  const std::string yaml_before = contents((dir / "session.yaml").string());
  SessionBagOptions o;
  o.overwrite = true;
  EXPECT_THROW(writeSessionBag(s, (dir / "session.yaml").string(), o), InputError);
  EXPECT_THROW(writeSessionBag(s, (dir / "new.bag").string(), o), InputError);
  EXPECT_THROW(writeSessionBag(s, dir.string(), o), InputError);
  if (fs::exists("/dev/full")) {
    EXPECT_THROW(writeSessionBag(s, "/dev/full", o), InputError);
  }
  EXPECT_EQ(contents((dir / "session.yaml").string()), yaml_before);
  EXPECT_FALSE(fs::exists(dir / "new.bag"));
  EXPECT_FALSE(fs::exists(dir / "new.bag.tmp"));
  fs::remove_all(dir);
}

// A full disk, simulated by a file-size limit (writes past it fail with EFBIG): a FormatError, not an
// abort from rosbag, no temporary left, and the existing bag untouched.
TEST(SessionBagWriter, AFullDiskIsAFormatErrorAndKeepsTheOldBag) {
  ros::Time::init();
  const fs::path dir = makeSession("full_disk", true);
  const Session s = Session::open(dir.string());
  const std::string bag_path = bagNextTo(dir, "full.bag");
  { std::ofstream(bag_path) << "old bag"; }
  SessionBagOptions o;
  o.overwrite = true;
  rlimit old_limit{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old_limit;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw_format_error = false;
  try {
    writeSessionBag(s, bag_path, o);
  } catch (const FormatError&) {
    threw_format_error = true;
  }
  setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_TRUE(threw_format_error);
  EXPECT_EQ(contents(bag_path), "old bag");
  EXPECT_FALSE(fs::exists(bag_path + ".tmp"));
  fs::remove(bag_path);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace diffusion_facilitator
