#include "diffusion_facilitator/core/session/session.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/recorded_people_filter.h"
#include "diffusion_facilitator/core/session/jpeg_check.h"
#include "diffusion_facilitator/core/session/openpose_json.h"

namespace diffusion_facilitator {
namespace fs = std::filesystem;

struct Session::VideoState {
  cv::VideoCapture capture;
  std::int64_t next_index = 0;
};

namespace {

const std::vector<std::string> kInfoKeys = {
    "name",        "source",         "style", "fps",         "image_width", "image_height", "seed", "software_version",
    "frame_count", "facilitator_id", "seats", "frames_kind", "video_file"};

template <typename T>
T readKey(const YAML::Node& root, const std::string& key, const T& fallback, const std::string& path) {
  const YAML::Node n = root[key];
  if (!n.IsDefined() || n.IsNull()) return fallback;
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw FormatError(path + ": key '" + key + "' has a value of the wrong type ('" +
                      (n.IsScalar() ? n.Scalar() : std::string("<not a scalar>")) + "')");
  }
}

// A key without a sensible default: guessing the frame rate or the image size would retime or rescale every
// keypoint without a word.
template <typename T>
T requireKey(const YAML::Node& root, const std::string& key, const std::string& path) {
  const YAML::Node n = root[key];
  if (!n.IsDefined() || n.IsNull()) throw FormatError(path + ": key '" + key + "' is missing");
  return readKey<T>(root, key, T{}, path);
}

void assignRoles(PeopleFrame& frame, int facilitator_id) {
  for (Person& p : frame.people) {
    if (p.role != Role::kUnknown) continue;
    p.role = (p.id == facilitator_id && facilitator_id >= 0) ? Role::kFacilitator : Role::kParticipant;
  }
}

std::vector<PeopleFrame> readKeypointFolder(const fs::path& folder, const SessionInfo& info,
                                            SessionKeypointReport& report) {
  const std::vector<std::string> files = listOpenPoseJsonFiles(folder.string());
  if (static_cast<std::int64_t>(files.size()) != info.frame_count)
    throw FormatError(folder.string() + ": " + std::to_string(files.size()) + " keypoint files, but session.yaml " +
                      "announces frame_count " + std::to_string(info.frame_count));
  const EquirectGeometry geometry(info.image_width, info.image_height);
  std::vector<PeopleFrame> frames;
  frames.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    PeopleFrame f = readOpenPoseJsonFile(files[i]);
    f.frame_index = static_cast<std::int64_t>(i);
    f.stamp = static_cast<double>(i) / info.fps;
    f.image_width = info.image_width;
    f.image_height = info.image_height;
    // The files are not checked when written (an importer, another tool, a hand edit), so one absurd number
    // would otherwise reach the statistics and the dataset; the rule is pose_node's for recorded people.
    for (Person& p : f.people)
      for (Keypoint& k : p.keypoints) {
        const KeypointCheck c = checkRecordedKeypoint(k, geometry);
        if (c == KeypointCheck::kWrapped) ++report.wrapped;
        if (c != KeypointCheck::kDropped) continue;
        if (report.dropped++ == 0) report.first_dropped_file = files[i];
      }
    assignRoles(f, info.facilitator_id);
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace

SessionInfo readSessionInfo(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw FormatError(path + ": session metadata not found (is this a session folder?)");
  } catch (const YAML::Exception& e) {
    throw FormatError(path + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw FormatError(path + ": session metadata must be a YAML mapping");
  SessionInfo info;
  info.name = readKey<std::string>(root, "name", "", path);
  info.source = readKey<std::string>(root, "source", info.source, path);
  info.style = readKey<std::string>(root, "style", "", path);
  info.fps = requireKey<double>(root, "fps", path);
  info.image_width = requireKey<int>(root, "image_width", path);
  info.image_height = requireKey<int>(root, "image_height", path);
  info.seed = readKey<std::uint64_t>(root, "seed", 0, path);
  info.software_version = readKey<std::string>(root, "software_version", "", path);
  info.frame_count = readKey<std::int64_t>(root, "frame_count", 0, path);
  info.facilitator_id = readKey<int>(root, "facilitator_id", -1, path);
  info.frames_kind = readKey<std::string>(root, "frames_kind", "none", path);
  info.video_file = readKey<std::string>(root, "video_file", "", path);
  if (!(info.fps > 0)) throw FormatError(path + ": fps must be positive");
  if (info.image_width <= 0 || info.image_height <= 0) throw FormatError(path + ": image size must be positive");
  if (info.frame_count < 0) throw FormatError(path + ": frame_count must not be negative");
  if (info.frames_kind != "images" && info.frames_kind != "video" && info.frames_kind != "none")
    throw FormatError(path + ": frames_kind must be images, video or none, got '" + info.frames_kind + "'");
  if (root["seats"].IsSequence()) {
    for (const auto& s : root["seats"]) {
      SeatInfo seat;
      seat.id = readKey<int>(s, "id", -1, path);
      seat.azimuth = readKey<double>(s, "azimuth", 0.0, path);
      try {
        seat.role = parseRole(readKey<std::string>(s, "role", "participant", path));
      } catch (const ConfigError& e) {
        throw FormatError(path + ": seats: " + e.what());
      }
      info.seats.push_back(seat);
    }
  }
  info.extra = YAML::Node(YAML::NodeType::Map);
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (std::find(kInfoKeys.begin(), kInfoKeys.end(), key) == kInfoKeys.end()) info.extra[key] = item.second;
  }
  return info;
}

void writeSessionInfo(const std::string& path, const SessionInfo& info) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << info.name;
  out << YAML::Key << "source" << YAML::Value << info.source;
  out << YAML::Key << "style" << YAML::Value << info.style;
  out << YAML::Key << "fps" << YAML::Value << info.fps;
  out << YAML::Key << "image_width" << YAML::Value << info.image_width;
  out << YAML::Key << "image_height" << YAML::Value << info.image_height;
  out << YAML::Key << "seed" << YAML::Value << info.seed;
  out << YAML::Key << "software_version" << YAML::Value << info.software_version;
  out << YAML::Key << "frame_count" << YAML::Value << info.frame_count;
  out << YAML::Key << "facilitator_id" << YAML::Value << info.facilitator_id;
  out << YAML::Key << "frames_kind" << YAML::Value << info.frames_kind;
  out << YAML::Key << "video_file" << YAML::Value << info.video_file;
  out << YAML::Key << "seats" << YAML::Value << YAML::BeginSeq;
  for (const SeatInfo& s : info.seats)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << s.id << YAML::Key << "role"
        << YAML::Value << roleName(s.role) << YAML::Key << "azimuth" << YAML::Value << s.azimuth << YAML::EndMap;
  out << YAML::EndSeq;
  if (info.extra.IsMap())
    for (const auto& item : info.extra) out << YAML::Key << item.first << YAML::Value << item.second;
  out << YAML::EndMap;
  writeFileAtomically(path, std::string(out.c_str()) + "\n");
}

std::string sessionFrameFileName(std::int64_t index) {
  char name[48];
  std::snprintf(name, sizeof(name), "frame_%012lld.jpg", static_cast<long long>(index));
  return name;
}

Session Session::open(const std::string& folder) {
  const fs::path root(folder);
  if (!fs::is_directory(root)) throw FormatError(folder + ": session folder does not exist");
  Session s;
  s.folder_ = folder;
  s.info_ = readSessionInfo((root / "session.yaml").string());
  s.keypoints_ = readKeypointFolder(root / "keypoints", s.info_, s.keypoint_report_);
  if (fs::is_directory(root / "ground_truth"))
    s.ground_truth_ = readKeypointFolder(root / "ground_truth", s.info_, s.keypoint_report_);
  if (s.info_.frames_kind == "images" && !fs::is_directory(root / "frames"))
    throw FormatError(folder + ": session.yaml announces image frames but there is no frames/ folder");
  if (s.info_.frames_kind == "video") {
    const fs::path video = root / s.info_.video_file;
    if (s.info_.video_file.empty() || !fs::is_regular_file(video))
      throw FormatError(folder + ": session.yaml announces a video '" + s.info_.video_file + "' that is not there");
    s.video_ = std::make_shared<VideoState>();
  }
  return s;
}

std::string Session::keypointWarning() const {
  const SessionKeypointReport& r = keypoint_report_;
  if (r.dropped == 0) return "";
  return "session " + folder_ + ": " + std::to_string(r.dropped) + " implausible keypoint" +
         (r.dropped == 1 ? "" : "s") + " (not finite, confidence outside [0, 1], or outside the " +
         std::to_string(info_.image_width) + "x" + std::to_string(info_.image_height) +
         " frame) read as missing; the first in " + r.first_dropped_file;
}

void Session::checkIndex(std::int64_t index) const {
  if (index < 0 || index >= info_.frame_count)
    throw InputError("frame index " + std::to_string(index) + " is outside the session's " +
                     std::to_string(info_.frame_count) + " frames");
}

const PeopleFrame& Session::keypoints(std::int64_t index) const {
  checkIndex(index);
  return keypoints_[static_cast<std::size_t>(index)];
}

const PeopleFrame& Session::groundTruth(std::int64_t index) const {
  checkIndex(index);
  if (ground_truth_.empty()) throw InputError(folder_ + ": this session has no ground truth");
  return ground_truth_[static_cast<std::size_t>(index)];
}

std::vector<unsigned char> Session::jpegBytes(std::int64_t index) const {
  checkIndex(index);
  const std::string path = (fs::path(folder_) / "frames" / sessionFrameFileName(index)).string();
  if (info_.frames_kind != "images") throw InputError(folder_ + ": the session's frames are not stored as JPEG files");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path + ": frame image missing or unreadable");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw FormatError(path + ": frame image is empty (0 bytes)");
  if (!isJpegData(bytes.data(), bytes.size())) throw FormatError(path + ": frame image is not JPEG data");
  // libjpeg decodes a cut-off file without an error (grey rows, a warning on stderr), so look at the end.
  if (!jpegIsComplete(bytes.data(), bytes.size()))
    throw FormatError(path + ": truncated JPEG (" + std::to_string(bytes.size()) +
                      " bytes, no end-of-image marker at the end)");
  return bytes;
}

cv::Mat Session::image(std::int64_t index) const {
  checkIndex(index);
  if (info_.frames_kind == "images") {
    const std::string path = (fs::path(folder_) / "frames" / sessionFrameFileName(index)).string();
    const std::vector<unsigned char> bytes = jpegBytes(index);
    cv::Mat img;
    try {
      if (!bytes.empty()) img = cv::imdecode(bytes, cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      throw FormatError(path + ": frame image corrupt: " + e.what());
    }
    if (img.empty()) throw FormatError(path + ": frame image corrupt (cannot be decoded)");
    return img;
  }
  if (info_.frames_kind == "video") {
    VideoState& v = *video_;
    const std::string path = (fs::path(folder_) / info_.video_file).string();
    if (!v.capture.isOpened()) {
      if (!v.capture.open(path)) throw FormatError(path + ": cannot open video");
      v.next_index = 0;
    }
    if (index != v.next_index) {
      v.capture.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(index));
      v.next_index = index;
    }
    cv::Mat img;
    if (!v.capture.read(img) || img.empty()) throw FormatError(path + ": cannot decode frame " + std::to_string(index));
    ++v.next_index;
    return img;
  }
  throw InputError(folder_ + ": this session has no images (keypoints-only)");
}

}  // namespace diffusion_facilitator
