// THE default frame size: the Ricoh Theta Z1's stitched equirectangular stream (2:1). Used wherever a size is
// not given: keypoints of a JSON folder or message that carry none, a session or observation spec that does
// not say, the mode a camera is asked for, the simulator's default scene.
#pragma once

namespace diffusion_facilitator {

inline constexpr int kDefaultFrameWidth = 1920;
inline constexpr int kDefaultFrameHeight = 960;

}  // namespace diffusion_facilitator
