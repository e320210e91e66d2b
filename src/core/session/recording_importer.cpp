#include "diffusion_facilitator/core/session/recording_importer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <opencv2/videoio.hpp>

#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/software_version.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session_writer.h"

namespace diffusion_facilitator {
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A person's reference point: the neck, or else the mean of the valid points (x averaged on the circle).
bool centre(const Person& p, const EquirectGeometry& g, Eigen::Vector2d& out) {
  if (p.keypoints[kNeck].valid()) {
    out = {p.keypoints[kNeck].x, p.keypoints[kNeck].y};
    return true;
  }
  double sx = 0, sy = 0, y = 0;
  int n = 0;
  for (const Keypoint& k : p.keypoints)
    if (k.valid()) {
      const double a = 2 * kPi * k.x / g.width();
      sx += std::cos(a);
      sy += std::sin(a);
      y += k.y;
      ++n;
    }
  if (n == 0) return false;
  double a = std::atan2(sy, sx);
  if (a < 0) a += 2 * kPi;
  out = {a / (2 * kPi) * g.width(), y / n};
  return true;
}

// Greedy frame-to-frame matching for files without person ids.
void assignTracks(std::vector<PeopleFrame>& frames, const EquirectGeometry& g, double max_jump) {
  std::map<int, Eigen::Vector2d> last;
  int next_id = 0;
  for (PeopleFrame& f : frames) {
    bool untracked = false;
    for (const Person& p : f.people) untracked = untracked || p.id < 0;
    if (!untracked) continue;
    struct Cand {
      double d;
      std::size_t person;
      int track;
    };
    std::vector<Cand> cands;
    std::vector<Eigen::Vector2d> centres(f.people.size());
    std::vector<bool> has(f.people.size());
    for (std::size_t i = 0; i < f.people.size(); ++i) {
      has[i] = centre(f.people[i], g, centres[i]);
      if (!has[i]) continue;
      for (const auto& [id, c] : last) {
        const double d = g.seamAwareDistance(c, centres[i]);
        if (d <= max_jump) cands.push_back({d, i, id});
      }
    }
    std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.d < b.d; });
    std::vector<bool> person_done(f.people.size());
    std::map<int, bool> track_done;
    for (const Cand& c : cands) {
      if (person_done[c.person] || track_done[c.track]) continue;
      f.people[c.person].id = c.track;
      person_done[c.person] = true;
      track_done[c.track] = true;
    }
    for (std::size_t i = 0; i < f.people.size(); ++i)
      if (!person_done[i]) f.people[i].id = next_id++;
    for (std::size_t i = 0; i < f.people.size(); ++i)
      if (has[i]) last[f.people[i].id] = centres[i];
  }
}

}  // namespace

SessionInfo importRecording(const std::string& video_path, const std::string& json_folder,
                            const std::string& out_folder, const RecordingImportOptions& options) {
  if (!options.style.empty() && options.style != "teacher" && options.style != "musician" &&
      options.style != "music_teacher")
    throw ConfigError("import: unknown facilitator style '" + options.style +
                      "'; allowed: teacher, musician, music_teacher (or none)");
  if (!fs::is_regular_file(video_path)) throw FormatError(video_path + ": video file not found");
  checkOutputFolder(out_folder, {video_path, json_folder}, "import: output folder");
  cv::VideoCapture cap(video_path);
  if (!cap.isOpened()) throw FormatError(video_path + ": cannot open the video (codec not supported?)");
  const int width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  const int height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  double fps = options.fps > 0 ? options.fps : cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 0) || !std::isfinite(fps))
    throw FormatError(video_path + ": the video does not say its frame rate; give it (--fps)");
  if (width <= 0 || height <= 0) throw FormatError(video_path + ": the video has no frame size");
  if (width != 2 * height)
    throw FormatError(video_path + ": " + std::to_string(width) + "x" + std::to_string(height) +
                      " is not an equirectangular (2:1) frame");
  // The container's frame count is often an estimate; count by reading.
  std::int64_t video_frames = 0;
  while (cap.grab()) ++video_frames;
  cap.release();

  std::vector<PeopleFrame> frames;
  for (const std::string& file : listOpenPoseJsonFiles(json_folder))
    frames.push_back(readOpenPoseJsonFile(file, options.format));
  if (static_cast<std::int64_t>(frames.size()) != video_frames)
    throw FormatError("import: " + json_folder + " has " + std::to_string(frames.size()) + " OpenPose JSON files but " +
                      video_path + " has " + std::to_string(video_frames) +
                      " frames; they must match one to one (frame-count mismatch)");

  const EquirectGeometry g(width, height);
  assignTracks(frames, g, options.max_track_jump_px);

  // Which track is the facilitator.
  int facilitator = options.facilitator_id;
  std::map<int, std::int64_t> seen;
  std::map<int, double> cos_sum, sin_sum;
  for (const PeopleFrame& f : frames)
    for (const Person& p : f.people) {
      if (p.role == Role::kFacilitator && facilitator < 0) facilitator = p.id;
      Eigen::Vector2d c;
      if (!centre(p, g, c)) continue;
      const double az = g.pixelToSpherical(c.x(), c.y()).azimuth;
      ++seen[p.id];
      cos_sum[p.id] += std::cos(az);
      sin_sum[p.id] += std::sin(az);
    }
  auto meanAzimuth = [&](int id) { return std::atan2(sin_sum[id], cos_sum[id]); };
  if (facilitator < 0 && options.facilitator_azimuth_deg < 1e8) {
    const double want = options.facilitator_azimuth_deg * kPi / 180.0;
    double best = 1e9;
    for (const auto& [id, n] : seen) {
      if (n < static_cast<std::int64_t>(frames.size()) / 4) continue;  // short-lived tracks are not seats
      const double d = std::fabs(std::remainder(meanAzimuth(id) - want, 2 * kPi));
      if (d < best) {
        best = d;
        facilitator = id;
      }
    }
  }
  if (facilitator < 0)
    throw ConfigError(
        "import: say who the facilitator is (--facilitator-id ID or --facilitator-azimuth DEG); the "
        "files carry no roles");
  for (PeopleFrame& f : frames)
    for (Person& p : f.people) p.role = p.id == facilitator ? Role::kFacilitator : Role::kParticipant;

  SessionWriterOptions wo;
  wo.ground_truth = false;
  wo.images = false;
  wo.overwrite = options.overwrite;
  SessionWriter writer(out_folder, wo);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].frame_index = static_cast<std::int64_t>(i);
    frames[i].stamp = static_cast<double>(i) / fps;
    frames[i].image_width = width;
    frames[i].image_height = height;
    writer.writeFrame(frames[i]);
  }
  const std::string video_name = "video" + fs::path(video_path).extension().string();
  {
    // Into the writer's folder for its parts: a replaced session keeps its video until finish().
    std::error_code ec;
    fs::copy_file(video_path, writer.partPath(video_name), fs::copy_options::overwrite_existing, ec);
    if (ec) throw FormatError(out_folder + ": cannot copy the video " + video_path + ": " + ec.message());
  }

  SessionInfo info;
  info.name = options.name.empty() ? fs::path(out_folder).filename().string() : options.name;
  info.source = "imported";
  info.style = options.style;
  info.fps = fps;
  info.image_width = width;
  info.image_height = height;
  info.software_version = softwareVersion();
  info.facilitator_id = facilitator;
  info.frames_kind = "video";
  info.video_file = video_name;
  // Seats: the tracks present in at least half of the frames, at their mean azimuth.
  for (const auto& [id, n] : seen)
    if (n * 2 >= static_cast<std::int64_t>(frames.size()))
      info.seats.push_back({id, id == facilitator ? Role::kFacilitator : Role::kParticipant, meanAzimuth(id)});
  info.extra = YAML::Node(YAML::NodeType::Map);
  info.extra["imported_from"]["video"] = fs::absolute(video_path).string();
  info.extra["imported_from"]["keypoints"] = fs::absolute(json_folder).string();
  info.extra["imported_from"]["keypoint_format"] = formatInfo(options.format).name;
  writer.finish(info);
  return readSessionInfo((fs::path(out_folder) / "session.yaml").string());
}

}  // namespace diffusion_facilitator
