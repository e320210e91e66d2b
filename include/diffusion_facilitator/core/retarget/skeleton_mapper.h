// Measures head and arm angles from one 2D BODY_25 skeleton in an equirectangular frame. The facilitator
// faces the camera, so the image is roughly their frontal plane: the shoulder line gives the body's lateral
// axis and its normal the body's "down", and the angles are read in that frame. What a 2D view cannot give
// directly comes from foreshortening: an upper arm that looks shorter than upper_arm_ratio shoulder widths
// points towards the camera (shoulder pitch). Horizontal differences are taken across the seam, so a
// facilitator sitting behind the camera (split by the image edge) is measured correctly.
#pragma once

#include <array>
#include <optional>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/retarget/retarget_config.h"

namespace diffusion_facilitator {

// One measured angle per MappedQuantity (radians, before gain and offset); empty where the keypoints it
// needs are missing or degenerate.
using MeasuredAngles = std::array<std::optional<double>, kMappedQuantityCount>;

class SkeletonMapper {
 public:
  explicit SkeletonMapper(const SkeletonGeometry& geometry) : geometry_(geometry) {}

  // pose: keypoints in pixels of `frame` (a W x H equirectangular image). Throws InputError for a valid
  // (confidence > 0) keypoint with a non-finite coordinate.
  MeasuredAngles measure(const Body25Pose& pose, const EquirectGeometry& frame) const;

 private:
  SkeletonGeometry geometry_;
};

}  // namespace diffusion_facilitator
