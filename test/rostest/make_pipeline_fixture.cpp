// Writes the inputs the pipeline rostests replay, deterministically, and prints the folder:
//   make_pipeline_fixture FOLDER bag|folder|people|robot
// bag:    FOLDER/session.bag with /image_raw/compressed at 30 Hz, 1920x960 JPEG, stamps 1000 + i/30;
// folder: FOLDER/frames/*.jpg at 960x480 (keypoints stay in 1920x960 pixels: the backend scales them);
// people: FOLDER/session.bag with only the keypoints, People on /people at the same stamps (no frames
//         rendered); the "corrupt" message has a person of 24 keypoints, the "wrong size" one a 640x480
//         pixel space, and in frame nan_frame one keypoint is NaN.
// robot:  FOLDER/frames/*.jpg at 960x480 of a `facilitator: robot` session (the facilitator's seat empty,
//         FOLDER/keypoints/ only the participants), and FOLDER/checkpoint/, a tiny keypoints policy trained
//         on a 40 s session of the same scene with its human facilitator (FOLDER/training/), for the closed
//         loop of robot.launch.
// The others are a simulated session (config/simulator.yaml, music teacher style; one participant sits across the
// seam) with FOLDER/keypoints/ (its estimator-like OpenPose JSON), FOLDER/pose.yaml for pose_node and
// FOLDER/fixture.yaml saying which frames are corrupt, of the wrong size, or lack the facilitator. Run by the .test
// files through <param command=...>, before any node starts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/sim/scene_renderer.h"
#include "diffusion_facilitator/core/sim/simulator.h"
#include "diffusion_facilitator/learning/training/trainer.h"
#include "diffusion_facilitator/ros/image_codec.h"
#include "diffusion_facilitator/ros/people_conversions.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

constexpr int kFrames = 240;  // 8 s at 30 Hz
constexpr double kFps = 30.0;
constexpr double kStart = 1000.0;
constexpr int kCorrupt = 50;       // garbage instead of a JPEG
constexpr int kWrongSize = 70;     // a 640x480 frame: not equirectangular
constexpr int kMissingFrom = 100;  // facilitator absent from the keypoints for one second
constexpr int kMissingTo = 130;
constexpr int kWidth = 1920, kHeight = 960;
constexpr int kSeed = 3;
constexpr int kNanFrame = 20;  // people mode: person 0's right wrist x is NaN

// A short simulated session (the package's simulator, config/simulator.yaml): 8 s at 30 fps, the music
// teacher style, whose facilitator gestures widely. The facilitator is then removed from the keypoints of
// frames kMissingFrom..kMissingTo to stand for a person the pose extraction lost.
struct SimulatedClip {
  std::vector<PeopleFrame> keypoints;
  std::vector<cv::Mat> images;  // 1920x960 renders, JPEG-ready
};

SimulatedClip simulateClip(bool render, bool robot = false) {
  ConfigNode config = ConfigNode::loadFile(std::string(DF_SOURCE_DIR) + "/config/simulator.yaml");
  config.applyOverrides({"style=music_teacher", "duration_s=" + std::to_string(kFrames / kFps),
                         "fps=" + std::to_string(kFps), "seed=" + std::to_string(kSeed),
                         std::string("facilitator=") + (robot ? "robot" : "human")});
  const SimulatorConfig sim_config = loadSimulatorConfig(config);
  Simulator sim(sim_config);
  SceneRenderer renderer(sim_config, sim.shapes(), sim.seatFrames(), deriveSeed(sim_config.seed, 4));
  // The renderer draws its own random numbers, so skipping it leaves the keypoints as they are.
  SimulatedClip clip;
  for (int i = 0; i < kFrames && !sim.done(); ++i) {
    const SimFrame& f = sim.step();
    PeopleFrame people = f.keypoints;
    people.frame_index = i;
    people.stamp = i / kFps;
    if (!robot && i >= kMissingFrom && i < kMissingTo)
      people.people.erase(std::remove_if(people.people.begin(), people.people.end(),
                                         [](const Person& p) { return p.role == Role::kFacilitator; }),
                          people.people.end());
    clip.keypoints.push_back(std::move(people));
    if (render) clip.images.push_back(renderer.render(f));
  }
  if (static_cast<int>(clip.keypoints.size()) != kFrames) throw std::runtime_error("the simulator made too few frames");
  return clip;
}

cv::Mat resized(const cv::Mat& image, int width, int height) {
  if (image.cols == width && image.rows == height) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

// The keypoints as a bag's People topic, with the bad messages of the people mode.
void writePeopleBag(const std::string& path, const std::vector<PeopleFrame>& keypoints) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  for (int i = 0; i < kFrames; ++i) {
    std_msgs::Header header;
    header.seq = static_cast<std::uint32_t>(i);
    header.stamp = ros::Time(kStart + i / kFps);
    header.frame_id = "camera";
    PeopleFrame frame = keypoints[static_cast<std::size_t>(i)];
    frame.image_width = kWidth;
    frame.image_height = kHeight;
    People msg = toPeopleMsg(frame, header);
    if (i == kCorrupt) msg.people.at(0).keypoints.resize(24);
    if (i == kWrongSize) msg.image_width = msg.image_height = 640;
    if (i == kNanFrame) msg.people.at(0).keypoints[kRWrist].x = std::numeric_limits<float>::quiet_NaN();
    bag.write("/people", header.stamp, msg);
  }
  bag.close();
}

// A tiny keypoints-conditioned diffusion policy, trained in a few seconds on 40 s of the same scene with a
// human facilitator (another seed): enough to move, which is what the closed-loop test needs of it.
void trainTinyPolicy(const fs::path& dir) {
  ConfigNode config = ConfigNode::loadFile(std::string(DF_SOURCE_DIR) + "/config/simulator.yaml");
  config.applyOverrides({"style=music_teacher", "duration_s=40", "fps=" + std::to_string(kFps),
                         "seed=" + std::to_string(kSeed + 1), "render=false"});
  Simulator sim(loadSimulatorConfig(config));
  SessionWriterOptions wo;
  wo.overwrite = true;
  SessionWriter writer((dir / "training").string(), wo);
  while (!sim.done()) {
    const SimFrame& f = sim.step();
    writer.writeFrame(f.keypoints, &f.truth);
  }
  const std::string session = writer.finish(sim.sessionInfo("training"));
  DatasetBuildOptions build;
  build.spec.conditioning = Conditioning::kKeypoints;
  build.spec.horizon = 8;
  build.spec.execute_steps = 4;
  build.block_frames = 150;
  build.action_source = ActionSource::kGroundTruth;
  const std::string dataset = (dir / "training.h5").string();
  buildDataset(Session::open(session), dataset, build);
  const DatasetReader reader(dataset);
  const PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(
      "kind: diffusion\nembed_dim: 32\ntoken_dim: 16\nblocks: 2\nheads: 2\nattention_dim: 32\nfeedforward_dim: 32\n"));
  TrainerOptions training;
  training.epochs = 3;
  training.batch_size = 32;
  training.learning_rate = 2e-3;
  training.seed = 1;
  training.threads = 1;
  training.progress_interval_s = 1e9;
  Trainer(reader, model, training, (dir / "checkpoint").string(), "make_pipeline_fixture robot").run(false, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 3 ? argv[2] : "";
  if (mode != "bag" && mode != "folder" && mode != "people" && mode != "robot") {
    std::fprintf(stderr, "usage: %s FOLDER bag|folder|people|robot\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  const bool bag_mode = mode == "bag" || mode == "people";
  try {
    fs::remove_all(dir);
    fs::create_directories(dir / "frames");
    const SimulatedClip clip = simulateClip(mode != "people", mode == "robot");
    if (mode == "robot") trainTinyPolicy(dir);
    writeOpenPoseJsonFolder((dir / "keypoints").string(), clip.keypoints);

    std::mt19937 rng(3);
    std::uniform_int_distribution<int> byte(0, 255);
    if (mode == "people") {
      writePeopleBag((dir / "session.bag").string(), clip.keypoints);
    } else if (bag_mode) {
      rosbag::Bag bag((dir / "session.bag").string(), rosbag::bagmode::Write);
      for (int i = 0; i < kFrames; ++i) {
        std_msgs::Header header;
        header.seq = static_cast<std::uint32_t>(i);
        header.stamp = ros::Time(kStart + i / kFps);
        header.frame_id = "camera";
        sensor_msgs::CompressedImage msg;
        if (i == kCorrupt) {
          msg.header = header;
          msg.format = kJpegFormat;
          msg.data.resize(20000);
          for (auto& b : msg.data) b = static_cast<unsigned char>(byte(rng));
        } else if (i == kWrongSize) {
          msg = toCompressedMsg(resized(clip.images[i], 640, 480), header, 80);
        } else {
          msg = toCompressedMsg(clip.images[i], header, 80);
        }
        bag.write("/image_raw/compressed", header.stamp, msg);
      }
      bag.close();
    } else {
      for (int i = 0; i < kFrames; ++i) {
        const std::string path = (dir / "frames" / ("frame_" + std::to_string(100000 + i) + ".jpg")).string();
        if (i == kCorrupt && mode != "robot") {
          std::ofstream out(path, std::ios::binary);
          for (int b = 0; b < 20000; ++b) out.put(static_cast<char>(byte(rng)));
        } else {
          const bool wrong = i == kWrongSize && mode != "robot";
          cv::imwrite(path, resized(clip.images[i], wrong ? 640 : kWidth / 2, wrong ? 480 : kHeight / 2),
                      {cv::IMWRITE_JPEG_QUALITY, 80});
        }
      }
    }
    std::ofstream pose(dir / "pose.yaml");
    pose << "pose:\n  backend: recorded\n  recorded:\n    source: " << (dir / "keypoints").string() << "\n"
         << "    match: " << (bag_mode ? "stamp" : "order") << "\n    fps: " << kFps << "\n"
         << "    keypoint_width: " << kWidth << "\n    keypoint_height: " << kHeight << "\n";
    if (bag_mode) pose << "    start_stamp: " << kStart << "\n";
    std::ofstream fixture(dir / "fixture.yaml");
    const bool clean = mode == "robot";  // the closed-loop test's frames are all good
    fixture << "frames: " << kFrames << "\nfps: " << kFps << "\nstart_stamp: " << kStart
            << "\ncorrupt: " << (clean ? -1 : kCorrupt) << "\nwrong_size: " << (clean ? -1 : kWrongSize)
            << "\nmissing_from: " << kMissingFrom << "\nmissing_to: " << kMissingTo
            << "\nnan_frame: " << (mode == "people" ? kNanFrame : -1) << "\n";
    if (!pose || !fixture) throw std::runtime_error("cannot write " + dir.string());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_pipeline_fixture: %s\n", e.what());
    return 1;
  }
  std::printf("%s", dir.c_str());
  return 0;
}
