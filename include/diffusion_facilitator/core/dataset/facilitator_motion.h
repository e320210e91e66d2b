// The action a: the facilitator's per-joint (dx, dy) from one frame to the next, in pixels of the source
// frame, seam-aware (a wrist crossing the left/right edge moves a few pixels, not a frame width). A joint
// missing in either frame is marked invalid: it is left out of the loss and the metrics, not taken as zero.
#pragma once

#include <cstdint>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct FacilitatorMotion {
  std::vector<float> x, y;                // current joint positions (pixels); meaningless where !current_valid
  std::vector<std::uint8_t> current_valid;
  std::vector<float> dx, dy;              // movement to the next frame (pixels); 0 where !valid
  std::vector<std::uint8_t> valid;        // joint present (and finite) in both frames

  int validCount() const;
};

// `joints` are BODY_25 indices. The facilitator is PeopleFrame::facilitator() of each frame; if there is
// none in a frame every joint is invalid. Keypoints below `min_confidence` count as missing.
FacilitatorMotion facilitatorMotion(const PeopleFrame& current, const PeopleFrame& next, const std::vector<int>& joints,
                                    double min_confidence = 0.05);

}  // namespace diffusion_facilitator
