#include "diffusion_facilitator/core/pose/body_parts.h"

#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

BodyPart bodyPartOf(int j) {
  if (j < 0 || j > 24) throw InputError("bodyPartOf: not a BODY_25 joint: " + std::to_string(j));
  switch (j) {
    case kNose:
    case kREye:
    case kLEye:
    case kREar:
    case kLEar:
      return BodyPart::kHead;
    case kNeck:
    case kRShoulder:
    case kLShoulder:
    case kMidHip:
      return BodyPart::kTrunk;
    case kRElbow:
    case kRWrist:
      return BodyPart::kRightArm;
    case kLElbow:
    case kLWrist:
      return BodyPart::kLeftArm;
    default:
      return BodyPart::kLowerBody;
  }
}

}  // namespace diffusion_facilitator
