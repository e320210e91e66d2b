// extract_poses: everyone's keypoints in a 360-degree video (or a folder of frames) with the configured pose
// backend, written as OpenPose JSON, one `<prefix>_<12-digit frame>_keypoints.json` per frame: what
// import_recording reads beside the video, so a recording without OpenPose output becomes a session.
//   extract_poses --input VIDEO|FOLDER --out JSON_FOLDER [--config config/pose.yaml] [--set key=value]
//                 [--fps 29.97] [--max-frames N] [--prefix frame]
// Resumable: a frame whose JSON is already in --out is not estimated again (its image is still read, to keep
// the frame count); a run stopped half way continues where it stopped. The tracker restarts at the first
// frame estimated, so ids may change there. Progress goes to stderr. A frame that cannot be read or
// estimated (a corrupt image, a wrong size) is skipped with a warning and gets no JSON; the tool then exits
// with status 1, after every other frame, naming how many.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/shipped_files.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"
#include "diffusion_facilitator/core/session/openpose_json.h"

namespace df = diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

bool isImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp";
}

// The frames of a video file or of an image folder (sorted by name), one at a time.
class FrameSource {
 public:
  explicit FrameSource(const std::string& input) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      for (const auto& entry : fs::directory_iterator(input))
        if (entry.is_regular_file() && isImageFile(entry.path())) files_.push_back(entry.path().string());
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw df::FormatError(input + ": folder has no .jpg/.jpeg/.png/.bmp images");
      folder_ = true;
    } else if (fs::is_regular_file(input, ec)) {
      if (!video_.open(input)) throw df::FormatError(input + ": video file cannot be opened by OpenCV");
      fps_ = video_.get(cv::CAP_PROP_FPS);
    } else {
      throw df::FormatError(input + ": no such video file or folder");
    }
  }
  // False at the end. `frame` is empty for a frame that exists but cannot be decoded (a folder's corrupt
  // image; a video stops at its first undecodable frame, as OpenCV does).
  bool next(cv::Mat& frame, std::string& name) {
    if (folder_) {
      if (next_ >= files_.size()) return false;
      name = files_[next_++];
      frame = cv::imread(name, cv::IMREAD_COLOR);
      return true;
    }
    name = "frame " + std::to_string(index_++);
    return video_.read(frame);
  }
  double fps() const { return fps_; }  // 0 if the source does not say

 private:
  bool folder_ = false;
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  cv::VideoCapture video_;
  long long index_ = 0;
  double fps_ = 0.0;
};

int extractPoses(int argc, char** argv) {
  df::CommandLine cli(
      "extract_poses",
      "Keypoints of everyone in a 360-degree video or image folder with the configured pose backend,\n"
      "written as OpenPose JSON (one file per frame) for import_recording. Resumable.",
      {{"input", "a video file, or a folder of frames (.jpg/.png, sorted by name)", ""},
       {"out", "folder for the <prefix>_<frame>_keypoints.json files", ""},
       {"fps", "frame rate for an image folder, or a video that does not say (the tracker's time)", "29.97"},
       {"max-frames", "stop after this many frames (0 = all)", "0"},
       {"prefix", "file name prefix", "frame"}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string input = cli.require("input");
  const std::string out = cli.require("out");
  df::checkOutputFolder(out, {input}, "--out");
  const std::string default_config = df::shippedFile("config/pose.yaml");
  const df::ConfigNode loaded = cli.config(default_config);
  const df::ConfigNode pose = loaded.has("pose") ? loaded.child("pose") : loaded;
  if (pose.getString("backend", "") == "recorded")
    throw df::ConfigError("extract_poses runs a network backend on the frames; the configuration says recorded");
  // Relative paths in the configuration (an OpenPose model) resolve against its folder.
  const std::string config_path = cli.get("config").empty() ? default_config : cli.get("config");
  auto estimator = df::makePoseEstimator(pose, fs::absolute(config_path).parent_path().string());
  FrameSource source(input);
  const double fps = source.fps() > 0.0 ? source.fps() : cli.getDouble("fps");
  const long long max_frames = cli.getInt("max-frames");
  const std::string prefix = cli.get("prefix");
  fs::create_directories(out);

  long long index = 0, estimated = 0, resumed = 0, failed = 0;
  const auto start = std::chrono::steady_clock::now();
  cv::Mat frame;
  std::string name;
  while ((max_frames == 0 || index < max_frames) && source.next(frame, name)) {
    const fs::path path = fs::path(out) / df::openPoseJsonFileName(prefix, index);
    if (fs::exists(path)) {
      ++resumed;
    } else {
      try {
        if (frame.empty()) throw df::InputError(name + " cannot be decoded");
        df::PeopleFrame people = estimator->estimate(frame, static_cast<double>(index) / fps);
        people.frame_index = index;
        df::writeOpenPoseJsonFile(path.string(), people);
        ++estimated;
      } catch (const df::InputError& e) {
        if (++failed <= 5) std::fprintf(stderr, "\nextract_poses: frame %lld skipped (no JSON): %s\n", index, e.what());
      }
    }
    ++index;
    if (index % 30 == 0) {
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "\rextract_poses: %lld frames (%lld estimated, %.1f per second; %lld already done)", index,
                   estimated, seconds > 0 ? estimated / seconds : 0.0, resumed);
    }
  }
  std::fprintf(stderr, "\n");
  std::cout << "extract_poses: " << index << " frames of " << input << ": " << estimated << " estimated, " << resumed
            << " already in " << out << (failed ? ", " + std::to_string(failed) + " skipped (unreadable or bad)" : "")
            << "\n";
  return failed > 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) { return df::runTool("extract_poses", extractPoses, argc, argv); }
