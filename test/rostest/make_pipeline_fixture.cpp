// Writes the inputs the pipeline rostests replay, deterministically, and prints the folder:
//   make_pipeline_fixture FOLDER bag|folder
// bag:    FOLDER/session.bag with /image_raw/compressed at 30 Hz, 1920x960 JPEG, stamps 1000 + i/30;
// folder: FOLDER/frames/*.jpg at 960x480 (keypoints stay in 1920x960 pixels: the backend scales them).
// Both: FOLDER/keypoints/ (OpenPose JSON: a facilitator waving and five seated participants, one of them
// across the seam), FOLDER/pose.yaml for pose_node and FOLDER/fixture.yaml saying which frames are corrupt,
// of the wrong size, or lack the facilitator. Run by the .test files through <param command=...>, before
// any node starts. The lead can replace it with a simulated session bag.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>

#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/ros/image_codec.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

constexpr int kFrames = 240;  // 8 s at 30 Hz
constexpr double kFps = 30.0;
constexpr double kStart = 1000.0;
constexpr int kCorrupt = 50;      // garbage instead of a JPEG
constexpr int kWrongSize = 70;    // a 640x480 frame: not equirectangular
constexpr int kMissingFrom = 100; // facilitator absent from the keypoints for one second
constexpr int kMissingTo = 130;
constexpr int kWidth = 1920, kHeight = 960;

Person seated(int id, Role role, double x, double t, double wave) {
  Person p;
  p.id = id;
  p.role = role;
  const double y = 520.0, w = 90.0;
  auto set = [&](int k, double px, double py) { p.keypoints[k] = Keypoint{std::fmod(px + kWidth, kWidth), py, 0.85}; };
  set(kNeck, x, y);
  set(kNose, x + 10.0 * std::sin(0.7 * t + id), y - 0.45 * w + 6.0 * std::sin(0.5 * t));
  set(kREye, x - 8.0, y - 0.52 * w);
  set(kLEye, x + 8.0, y - 0.52 * w);
  set(kRShoulder, x - w / 2, y);
  set(kLShoulder, x + w / 2, y);
  set(kMidHip, x, y + 1.3 * w);
  set(kRHip, x - w / 3, y + 1.3 * w);
  set(kLHip, x + w / 3, y + 1.3 * w);
  // Right arm: abducts 0..1.3 rad and bends the elbow as it rises (a wave); left arm reaches forwards
  // (its upper arm foreshortens).
  const double roll = 1.3 * wave, upper = 0.75 * w, fore = 0.7 * w;
  const double ex = x - w / 2 - upper * std::sin(roll), ey = y + upper * std::cos(roll);
  set(kRElbow, ex, ey);
  const double fa = roll + 1.6 * wave;
  set(kRWrist, ex - fore * std::sin(fa), ey + fore * std::cos(fa));
  const double reach = 0.8 * wave;
  set(kLElbow, x + w / 2, y + upper * std::cos(reach));
  set(kLWrist, x + w / 2 + 0.2 * fore, y + upper * std::cos(reach) + fore * std::cos(reach));
  return p;
}

PeopleFrame makeFrame(int i) {
  PeopleFrame f;
  f.frame_index = i;
  f.stamp = i / kFps;
  f.image_width = kWidth;
  f.image_height = kHeight;
  const double t = i / kFps;
  const double wave = 0.5 - 0.5 * std::cos(2.0 * M_PI * t / 2.5);  // 2.5 s gesture cycle
  if (i < kMissingFrom || i >= kMissingTo) f.people.push_back(seated(0, Role::kFacilitator, 959.5, t, wave));
  const double seat_x[] = {1343.5, 1727.5, 0.0, 191.5, 575.5};  // 72-degree seats; id 3 sits on the seam
  for (int s = 0; s < 5; ++s) f.people.push_back(seated(s + 1, Role::kParticipant, seat_x[s], t, 0.1));
  return f;
}

cv::Mat drawFrame(const PeopleFrame& f, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(96, 110, 120));
  cv::rectangle(img, cv::Rect(0, height * 2 / 3, width, height / 3), cv::Scalar(60, 80, 100), cv::FILLED);
  const double sx = static_cast<double>(width) / f.image_width, sy = static_cast<double>(height) / f.image_height;
  for (const Person& p : f.people)
    for (const auto& [a, b] : body25DrawnLimbs()) {
      const Keypoint &ka = p.keypoints[a], &kb = p.keypoints[b];
      if (!ka.valid() || !kb.valid() || std::abs(ka.x - kb.x) > f.image_width / 2) continue;
      cv::line(img, cv::Point2d(ka.x * sx, ka.y * sy), cv::Point2d(kb.x * sx, kb.y * sy),
               p.role == Role::kFacilitator ? cv::Scalar(40, 40, 220) : cv::Scalar(220, 200, 60), 4, cv::LINE_AA);
    }
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || (std::string(argv[2]) != "bag" && std::string(argv[2]) != "folder")) {
    std::fprintf(stderr, "usage: %s FOLDER bag|folder\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  const bool bag_mode = std::string(argv[2]) == "bag";
  try {
    fs::remove_all(dir);
    fs::create_directories(dir / "frames");
    std::vector<PeopleFrame> frames;
    for (int i = 0; i < kFrames; ++i) frames.push_back(makeFrame(i));
    writeOpenPoseJsonFolder((dir / "keypoints").string(), frames);

    std::mt19937 rng(3);
    std::uniform_int_distribution<int> byte(0, 255);
    if (bag_mode) {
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
          msg = toCompressedMsg(drawFrame(frames[i], 640, 480), header, 80);
        } else {
          msg = toCompressedMsg(drawFrame(frames[i], kWidth, kHeight), header, 80);
        }
        bag.write("/image_raw/compressed", header.stamp, msg);
      }
      bag.close();
    } else {
      for (int i = 0; i < kFrames; ++i) {
        const std::string path = (dir / "frames" / ("frame_" + std::to_string(100000 + i) + ".jpg")).string();
        if (i == kCorrupt) {
          std::ofstream out(path, std::ios::binary);
          for (int b = 0; b < 20000; ++b) out.put(static_cast<char>(byte(rng)));
        } else {
          cv::imwrite(path, drawFrame(frames[i], i == kWrongSize ? 640 : kWidth / 2, i == kWrongSize ? 480 : kHeight / 2),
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
    fixture << "frames: " << kFrames << "\nfps: " << kFps << "\nstart_stamp: " << kStart << "\ncorrupt: " << kCorrupt
            << "\nwrong_size: " << kWrongSize << "\nmissing_from: " << kMissingFrom << "\nmissing_to: " << kMissingTo << "\n";
    if (!pose || !fixture) throw std::runtime_error("cannot write " + dir.string());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_pipeline_fixture: %s\n", e.what());
    return 1;
  }
  std::printf("%s", dir.c_str());
  return 0;
}
