// Keypoint formats and conversions. BODY_25 (OpenPose) is the internal format; COCO-18 (OpenPose COCO),
// COCO-17 (PoseNet, MoveNet) and the REP-155 Skeleton2D order (ROS4HRI) convert to and from it.
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

enum class KeypointFormat { kBody25, kCoco18, kCoco17, kRep155 };

constexpr int kBody25Count = 25;

// BODY_25 indices, so that code says kRWrist rather than 4.
enum Body25 : int {
  kNose = 0,
  kNeck,
  kRShoulder,
  kRElbow,
  kRWrist,
  kLShoulder,
  kLElbow,
  kLWrist,
  kMidHip,
  kRHip,
  kRKnee,
  kRAnkle,
  kLHip,
  kLKnee,
  kLAnkle,
  kREye,
  kLEye,
  kREar,
  kLEar,
  kLBigToe,
  kLSmallToe,
  kLHeel,
  kRBigToe,
  kRSmallToe,
  kRHeel
};

using LimbPair = std::pair<int, int>;

struct KeypointFormatInfo {
  KeypointFormat format;
  std::string name;                      // "BODY_25", "COCO-18", "COCO-17", "REP-155"
  std::vector<std::string> joint_names;  // in the format's order
  std::vector<LimbPair> limbs;           // pairs of indices in the format's order
};

const KeypointFormatInfo& formatInfo(KeypointFormat format);
// Parses "BODY_25", "body25", "COCO-18", "coco18", ...; throws ConfigError listing the allowed names.
KeypointFormat parseKeypointFormat(const std::string& name);
// Index of a joint by its name in a format; -1 if the format has no such joint.
int jointIndex(KeypointFormat format, const std::string& joint_name);

// Limbs of BODY_25 that OpenPose draws (the ear-shoulder pairs are not drawn).
const std::vector<LimbPair>& body25DrawnLimbs();
// OpenPose's drawing colour of each BODY_25 keypoint, RGB.
const std::array<std::array<unsigned char, 3>, kBody25Count>& body25Colors();

// Converts keypoints given in `format` to BODY_25. Points BODY_25 has and the source lacks are missing
// (confidence 0); Neck and MidHip are synthesised as midpoints where the source has no such point, with
// the smaller confidence, and missing if either source point is. REP-155 input is normalised to [0, 1]
// and is scaled by image_width/image_height (required for kRep155, ignored otherwise).
// Throws InputError if the vector's size does not match the format.
Body25Pose toBody25(KeypointFormat format, const std::vector<Keypoint>& points, int image_width = 0,
                    int image_height = 0);
// Converts BODY_25 to `format` (REP-155 output is normalised by the image size).
std::vector<Keypoint> fromBody25(KeypointFormat format, const Body25Pose& pose, int image_width = 0,
                                 int image_height = 0);

}  // namespace diffusion_facilitator
