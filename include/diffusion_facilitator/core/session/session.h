// A recorded or simulated session on disk: the one form every tool reads, whatever made it.
//
// Folder layout:
//   session.yaml    metadata (SessionInfo below; unknown keys are kept in `extra`)
//   keypoints/      OpenPose JSON per frame as an estimator gives them (person_id = track id, "role")
//   ground_truth/   OpenPose JSON per frame, clean (simulated sessions only; optional)
//   frames/         frame_<12-digit index>.jpg per frame (optional), or
//   <video file>    one video named by `video_file` (optional)
// Frame i of every folder is the same instant, stamp i / fps.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct SeatInfo {
  int id = -1;
  Role role = Role::kParticipant;
  double azimuth = 0.0;  // radians, EquirectGeometry's convention
};

struct SessionInfo {
  std::string name;
  std::string source = "simulated";  // "simulated", "imported", "bag"
  std::string style;                 // facilitator style: teacher, musician, music_teacher, or "" if unknown
  double fps = 29.97;
  int image_width = kDefaultFrameWidth;
  int image_height = kDefaultFrameHeight;
  std::uint64_t seed = 0;
  std::string software_version;
  std::int64_t frame_count = 0;
  int facilitator_id = -1;
  std::vector<SeatInfo> seats;
  std::string frames_kind = "none";  // "images", "video" or "none"
  std::string video_file;            // relative to the session folder, when frames_kind == "video"
  YAML::Node extra;                  // anything else (the speaking timeline, the simulator's settings)
};

// Throws FormatError naming the file and the key for a missing fps, image_width or image_height (every
// writer records them; a default would silently rescale or retime the session) or a value out of range.
SessionInfo readSessionInfo(const std::string& yaml_path);
// Atomic write (temporary file + rename).
void writeSessionInfo(const std::string& yaml_path, const SessionInfo& info);

std::string sessionFrameFileName(std::int64_t index);  // "frame_000000000042.jpg"

// What Session::open did to keypoints whose numbers cannot be a detection (checkRecordedKeypoint of
// core/pose/recorded_people_filter.h, the rule pose_node applies to recorded people online), in
// keypoints/ and ground_truth/ together.
struct SessionKeypointReport {
  std::int64_t dropped = 0;        // read as missing: not finite, confidence outside [0, 1], outside the frame
  std::int64_t wrapped = 0;        // x just past the seam, wrapped into [0, W)
  std::string first_dropped_file;  // the JSON file holding the first dropped one, "" if none
};

class Session {
 public:
  // Opens and checks a session folder: session.yaml present, keypoint count equal to frame_count, frames
  // present when announced. Throws FormatError naming what is wrong. Implausible keypoints are not an
  // error: they become missing and are counted in keypointReport().
  static Session open(const std::string& folder);

  const std::string& folder() const { return folder_; }
  const SessionInfo& info() const { return info_; }
  std::int64_t frameCount() const { return info_.frame_count; }
  double stamp(std::int64_t index) const { return static_cast<double>(index) / info_.fps; }

  // Estimator-like keypoints of frame `index` (roles filled from the metadata's facilitator_id).
  const PeopleFrame& keypoints(std::int64_t index) const;
  bool hasGroundTruth() const { return !ground_truth_.empty(); }
  const PeopleFrame& groundTruth(std::int64_t index) const;

  const SessionKeypointReport& keypointReport() const { return keypoint_report_; }
  // The tools' warning about keypointReport(): the session folder, how many keypoints were read as missing
  // and the first file holding one; "" when none was.
  std::string keypointWarning() const;

  bool hasImages() const { return info_.frames_kind != "none"; }
  // Decoded BGR frame. Reads sequentially from a video efficiently; random access seeks.
  // Throws FormatError naming the file for a missing or corrupt frame, including a truncated JPEG in
  // frames/ (one that does not end with its end-of-image marker; see jpeg_check.h).
  cv::Mat image(std::int64_t index) const;
  // The stored JPEG of frame `index` of an `images` session, as it is on disk, after the checks image()
  // makes before decoding: FormatError naming the file when it is missing, empty, not JPEG or truncated.
  std::vector<unsigned char> jpegBytes(std::int64_t index) const;

 private:
  Session() = default;
  void checkIndex(std::int64_t index) const;

  std::string folder_;
  SessionInfo info_;
  std::vector<PeopleFrame> keypoints_;
  std::vector<PeopleFrame> ground_truth_;
  SessionKeypointReport keypoint_report_;
  struct VideoState;
  std::shared_ptr<VideoState> video_;
};

}  // namespace diffusion_facilitator
