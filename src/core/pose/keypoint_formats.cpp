#include "diffusion_facilitator/core/pose/keypoint_formats.h"

#include <algorithm>
#include <cctype>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

// For each target joint, the source index (or -1 when the source has none). Tables are in the target's order.
constexpr int kCoco18ToBody25[kBody25Count] = {0,  1,  2,  3,  4,  5,  6,  7,  -1, 8,  9,  10, 11,
                                               12, 13, 14, 15, 16, 17, -1, -1, -1, -1, -1, -1};
constexpr int kCoco17ToBody25[kBody25Count] = {0,  -1, 6, 8, 10, 5, 7,  9,  -1, 12, 14, 16, 11,
                                               13, 15, 2, 1, 4,  3, -1, -1, -1, -1, -1, -1};
// REP-155 is COCO-18 with eyes and ears swapped (14 LEFT_EYE, 15 RIGHT_EYE, 16 LEFT_EAR, 17 RIGHT_EAR).
constexpr int kRep155ToBody25[kBody25Count] = {0,  1,  2,  3,  4,  5,  6,  7,  -1, 8,  9,  10, 11,
                                               12, 13, 15, 14, 17, 16, -1, -1, -1, -1, -1, -1};

KeypointFormatInfo makeBody25() {
  return {KeypointFormat::kBody25,
          "BODY_25",
          {"Nose", "Neck",    "RShoulder", "RElbow", "RWrist",  "LShoulder", "LElbow", "LWrist", "MidHip",
           "RHip", "RKnee",   "RAnkle",    "LHip",   "LKnee",   "LAnkle",    "REye",   "LEye",   "REar",
           "LEar", "LBigToe", "LSmallToe", "LHeel",  "RBigToe", "RSmallToe", "RHeel"},
          {{1, 8},   {1, 2},  {1, 5},   {2, 3},   {3, 4},   {5, 6},   {6, 7},   {8, 9},  {9, 10},
           {10, 11}, {8, 12}, {12, 13}, {13, 14}, {1, 0},   {0, 15},  {15, 17}, {0, 16}, {16, 18},
           {2, 17},  {5, 18}, {14, 19}, {19, 20}, {14, 21}, {11, 22}, {22, 23}, {11, 24}}};
}

KeypointFormatInfo makeCoco18() {
  return {KeypointFormat::kCoco18,
          "COCO-18",
          {"Nose", "Neck", "RShoulder", "RElbow", "RWrist", "LShoulder", "LElbow", "LWrist", "RHip", "RKnee", "RAnkle",
           "LHip", "LKnee", "LAnkle", "REye", "LEye", "REar", "LEar"},
          {{1, 2},
           {1, 5},
           {2, 3},
           {3, 4},
           {5, 6},
           {6, 7},
           {1, 8},
           {8, 9},
           {9, 10},
           {1, 11},
           {11, 12},
           {12, 13},
           {1, 0},
           {0, 14},
           {14, 16},
           {0, 15},
           {15, 17}}};
}

KeypointFormatInfo makeCoco17() {
  return {KeypointFormat::kCoco17,
          "COCO-17",
          {"nose", "left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder", "left_elbow",
           "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle",
           "right_ankle"},
          {{5, 6},
           {5, 7},
           {7, 9},
           {6, 8},
           {8, 10},
           {5, 11},
           {6, 12},
           {11, 12},
           {11, 13},
           {13, 15},
           {12, 14},
           {14, 16},
           {0, 1},
           {0, 2},
           {1, 3},
           {2, 4}}};
}

KeypointFormatInfo makeRep155() {
  return {KeypointFormat::kRep155,
          "REP-155",
          {"NOSE", "NECK", "RIGHT_SHOULDER", "RIGHT_ELBOW", "RIGHT_WRIST", "LEFT_SHOULDER", "LEFT_ELBOW", "LEFT_WRIST",
           "RIGHT_HIP", "RIGHT_KNEE", "RIGHT_ANKLE", "LEFT_HIP", "LEFT_KNEE", "LEFT_ANKLE", "LEFT_EYE", "RIGHT_EYE",
           "LEFT_EAR", "RIGHT_EAR"},
          {{1, 2},
           {1, 5},
           {2, 3},
           {3, 4},
           {5, 6},
           {6, 7},
           {1, 8},
           {8, 9},
           {9, 10},
           {1, 11},
           {11, 12},
           {12, 13},
           {1, 0},
           {0, 15},
           {15, 17},
           {0, 14},
           {14, 16}}};
}

const int* toBody25Table(KeypointFormat format) {
  switch (format) {
    case KeypointFormat::kCoco18:
      return kCoco18ToBody25;
    case KeypointFormat::kCoco17:
      return kCoco17ToBody25;
    case KeypointFormat::kRep155:
      return kRep155ToBody25;
    case KeypointFormat::kBody25:
      break;
  }
  return nullptr;
}

Keypoint midpoint(const Keypoint& a, const Keypoint& b) {
  if (!a.valid() || !b.valid()) return {};
  return {(a.x + b.x) / 2.0, (a.y + b.y) / 2.0, std::min(a.confidence, b.confidence)};
}

void requireImageSize(KeypointFormat format, int width, int height) {
  if (format == KeypointFormat::kRep155 && (width <= 0 || height <= 0))
    throw InputError("REP-155 keypoints are normalised: a positive image size is needed to convert them");
}

}  // namespace

const KeypointFormatInfo& formatInfo(KeypointFormat format) {
  static const KeypointFormatInfo body25 = makeBody25();
  static const KeypointFormatInfo coco18 = makeCoco18();
  static const KeypointFormatInfo coco17 = makeCoco17();
  static const KeypointFormatInfo rep155 = makeRep155();
  switch (format) {
    case KeypointFormat::kCoco18:
      return coco18;
    case KeypointFormat::kCoco17:
      return coco17;
    case KeypointFormat::kRep155:
      return rep155;
    case KeypointFormat::kBody25:
      break;
  }
  return body25;
}

KeypointFormat parseKeypointFormat(const std::string& name) {
  std::string key;
  for (char c : name)
    if (std::isalnum(static_cast<unsigned char>(c))) key += static_cast<char>(std::tolower(c));
  if (key == "body25") return KeypointFormat::kBody25;
  if (key == "coco18" || key == "coco") return KeypointFormat::kCoco18;
  if (key == "coco17") return KeypointFormat::kCoco17;
  if (key == "rep155") return KeypointFormat::kRep155;
  throw ConfigError("unknown keypoint format '" + name + "': allowed values are BODY_25, COCO-18, COCO-17, REP-155");
}

int jointIndex(KeypointFormat format, const std::string& joint_name) {
  const auto& names = formatInfo(format).joint_names;
  const auto it = std::find(names.begin(), names.end(), joint_name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

const std::vector<LimbPair>& body25DrawnLimbs() {
  static const std::vector<LimbPair> limbs = [] {
    std::vector<LimbPair> drawn;
    for (const LimbPair& l : formatInfo(KeypointFormat::kBody25).limbs)
      if (l != LimbPair{2, 17} && l != LimbPair{5, 18}) drawn.push_back(l);
    return drawn;
  }();
  return limbs;
}

const std::array<std::array<unsigned char, 3>, kBody25Count>& body25Colors() {
  static const std::array<std::array<unsigned char, 3>, kBody25Count> colors = {
      {{255, 0, 85}, {255, 0, 0},   {255, 85, 0},  {255, 170, 0}, {255, 255, 0}, {170, 255, 0}, {85, 255, 0},
       {0, 255, 0},  {255, 0, 0},   {0, 255, 85},  {0, 255, 170}, {0, 255, 255}, {0, 170, 255}, {0, 85, 255},
       {0, 0, 255},  {255, 0, 170}, {170, 0, 255}, {255, 0, 255}, {85, 0, 255},  {0, 0, 255},   {0, 0, 255},
       {0, 0, 255},  {0, 255, 255}, {0, 255, 255}, {0, 255, 255}}};
  return colors;
}

Body25Pose toBody25(KeypointFormat format, const std::vector<Keypoint>& points, int image_width, int image_height) {
  const std::size_t expected = formatInfo(format).joint_names.size();
  if (points.size() != expected)
    throw InputError(formatInfo(format).name + " pose needs " + std::to_string(expected) + " keypoints, got " +
                     std::to_string(points.size()));
  requireImageSize(format, image_width, image_height);
  Body25Pose pose{};
  if (format == KeypointFormat::kBody25) {
    std::copy(points.begin(), points.end(), pose.begin());
    return pose;
  }
  const int* table = toBody25Table(format);
  for (int j = 0; j < kBody25Count; ++j) {
    if (table[j] < 0) continue;
    Keypoint k = points[static_cast<std::size_t>(table[j])];
    if (format == KeypointFormat::kRep155) {
      k.x *= image_width;
      k.y *= image_height;
    }
    pose[static_cast<std::size_t>(j)] = k.valid() ? k : Keypoint{};
  }
  if (format == KeypointFormat::kCoco17) pose[kNeck] = midpoint(pose[kRShoulder], pose[kLShoulder]);
  pose[kMidHip] = midpoint(pose[kRHip], pose[kLHip]);
  return pose;
}

std::vector<Keypoint> fromBody25(KeypointFormat format, const Body25Pose& pose, int image_width, int image_height) {
  if (format == KeypointFormat::kBody25) return {pose.begin(), pose.end()};
  requireImageSize(format, image_width, image_height);
  const int* table = toBody25Table(format);
  std::vector<Keypoint> out(formatInfo(format).joint_names.size());
  for (int j = 0; j < kBody25Count; ++j) {
    if (table[j] < 0) continue;
    Keypoint k = pose[static_cast<std::size_t>(j)];
    if (!k.valid()) k = {};
    if (format == KeypointFormat::kRep155 && k.valid()) {
      k.x /= image_width;
      k.y /= image_height;
    }
    out[static_cast<std::size_t>(table[j])] = k;
  }
  return out;
}

}  // namespace diffusion_facilitator
