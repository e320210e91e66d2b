#include "diffusion_facilitator/core/session/openpose_json.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* kSuffix = "_keypoints.json";

std::vector<Keypoint> readFlatKeypoints(const json& array, const std::string& where) {
  if (!array.is_array()) throw FormatError(where + ": pose_keypoints_2d is not an array");
  if (array.size() % 3 != 0)
    throw FormatError(where + ": pose_keypoints_2d has " + std::to_string(array.size()) +
                      " numbers, not a multiple of 3 (x, y, confidence)");
  std::vector<Keypoint> points;
  points.reserve(array.size() / 3);
  for (std::size_t i = 0; i < array.size(); i += 3) {
    for (std::size_t k = 0; k < 3; ++k)
      if (!array[i + k].is_number())
        throw FormatError(where + ": pose_keypoints_2d[" + std::to_string(i + k) + "] is not a number");
    Keypoint p{array[i].get<double>(), array[i + 1].get<double>(), array[i + 2].get<double>()};
    // Confidence 0 is how OpenPose writes a joint it did not see. Anything else is kept as written: whether
    // the numbers are plausible depends on the frame, which only the reader of a session knows (Session::open
    // checks and counts them with checkRecordedKeypoint); zeroing them here would hide them from that count.
    if (p.confidence == 0.0) p = {};
    points.push_back(p);
  }
  return points;
}

int readPersonId(const json& person) {
  if (!person.contains("person_id")) return -1;
  const json& id = person["person_id"];
  if (id.is_number_integer()) return id.get<int>();
  if (id.is_array() && !id.empty() && id[0].is_number_integer()) return id[0].get<int>();
  return -1;
}

}  // namespace

PeopleFrame parseOpenPoseJson(const std::string& text, const std::string& source_name, KeypointFormat format) {
  if (format != KeypointFormat::kBody25 && format != KeypointFormat::kCoco18)
    throw ConfigError("OpenPose JSON holds BODY_25 or COCO-18 keypoints, not " + formatInfo(format).name);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    // Also out_of_range: a number too large for a double (1e400) is no JSON this reader can use.
    throw FormatError(source_name + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object()) throw FormatError(source_name + ": the top level is not a JSON object");
  if (!doc.contains("people")) throw FormatError(source_name + ": no \"people\" array");
  const json& people = doc["people"];
  if (!people.is_array()) throw FormatError(source_name + ": \"people\" is not an array");
  const std::size_t expected = formatInfo(format).joint_names.size();

  PeopleFrame frame;
  // Our own writer records the frame size and roles beside OpenPose's fields; OpenPose's files have neither.
  if (doc.contains("image_width") && doc["image_width"].is_number_integer()) frame.image_width = doc["image_width"];
  if (doc.contains("image_height") && doc["image_height"].is_number_integer()) frame.image_height = doc["image_height"];
  for (std::size_t i = 0; i < people.size(); ++i) {
    const std::string where = source_name + ": people[" + std::to_string(i) + "]";
    const json& person = people[i];
    if (!person.is_object()) throw FormatError(where + " is not an object");
    if (!person.contains("pose_keypoints_2d")) throw FormatError(where + " has no pose_keypoints_2d");
    std::vector<Keypoint> points = readFlatKeypoints(person["pose_keypoints_2d"], where);
    if (points.empty()) continue;  // OpenPose writes [] for a person with face/hands only
    if (points.size() != expected)
      throw FormatError(where + ": pose_keypoints_2d has " + std::to_string(points.size()) + " keypoints, " +
                        formatInfo(format).name + " has " + std::to_string(expected));
    Person p;
    p.id = readPersonId(person);
    p.keypoints = toBody25(format, points);
    if (person.contains("role") && person["role"].is_string()) {
      try {
        p.role = parseRole(person["role"].get<std::string>());
      } catch (const ConfigError& e) {
        throw FormatError(where + ": " + e.what());
      }
    }
    frame.people.push_back(p);
  }
  return frame;
}

std::string toOpenPoseJson(const PeopleFrame& frame) {
  json people = json::array();
  for (const Person& p : frame.people) {
    json flat = json::array();
    for (const Keypoint& k : p.keypoints) {
      if (k.valid()) {
        flat.push_back(k.x);
        flat.push_back(k.y);
        flat.push_back(k.confidence);
      } else {
        flat.push_back(0);
        flat.push_back(0);
        flat.push_back(0);
      }
    }
    people.push_back({{"person_id", json::array({p.id})},
                      {"pose_keypoints_2d", flat},
                      {"face_keypoints_2d", json::array()},
                      {"hand_left_keypoints_2d", json::array()},
                      {"hand_right_keypoints_2d", json::array()},
                      {"pose_keypoints_3d", json::array()},
                      {"face_keypoints_3d", json::array()},
                      {"hand_left_keypoints_3d", json::array()},
                      {"hand_right_keypoints_3d", json::array()},
                      {"role", roleName(p.role)}});
  }
  json doc = {{"version", 1.3}, {"people", people}};
  if (frame.image_width > 0) doc["image_width"] = frame.image_width;
  if (frame.image_height > 0) doc["image_height"] = frame.image_height;
  return doc.dump();
}

PeopleFrame readOpenPoseJsonFile(const std::string& path, KeypointFormat format) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path + ": cannot open OpenPose JSON file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseOpenPoseJson(buffer.str(), path, format);
}

void writeOpenPoseJsonFile(const std::string& path, const PeopleFrame& frame) {
  writeFileAtomically(path, toOpenPoseJson(frame));
}

std::vector<std::string> listOpenPoseJsonFiles(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw FormatError(folder + ": OpenPose JSON folder does not exist");
  std::vector<std::string> files;
  const std::string suffix = kSuffix;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<PeopleFrame> readOpenPoseJsonFolder(const std::string& folder, KeypointFormat format) {
  std::vector<PeopleFrame> frames;
  const auto files = listOpenPoseJsonFiles(folder);
  frames.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    PeopleFrame f = readOpenPoseJsonFile(files[i], format);
    f.frame_index = static_cast<std::int64_t>(i);
    frames.push_back(std::move(f));
  }
  return frames;
}

std::string openPoseJsonFileName(const std::string& prefix, long long index) {
  char digits[32];
  std::snprintf(digits, sizeof(digits), "%012lld", index);
  return prefix + "_" + digits + kSuffix;
}

void writeOpenPoseJsonFolder(const std::string& folder, const std::vector<PeopleFrame>& frames,
                             const std::string& prefix) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw FormatError(folder + ": cannot create folder: " + ec.message());
  for (std::size_t i = 0; i < frames.size(); ++i)
    writeOpenPoseJsonFile((fs::path(folder) / openPoseJsonFileName(prefix, static_cast<long long>(i))).string(),
                          frames[i]);
}

}  // namespace diffusion_facilitator
