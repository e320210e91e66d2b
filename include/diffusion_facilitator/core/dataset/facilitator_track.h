// The facilitator's joint positions over a whole session (the targets of the action chunks), with the
// estimator's failures masked out and, for recordings without ground truth, an optional zero-lag smoother.
// Positions are in pixels of the source frame; a joint missing in a frame is invalid, never zero motion.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct FacilitatorTrackOptions {
  double min_confidence = 0.05;
  // A joint that moves more than this many pixels per frame (from its last accepted position, scaled by
  // the frames in between) is an estimator failure (a swapped limb, a jump to another person) and is
  // masked out; 0 disables the check.
  double max_step_px = 60.0;
  // After this many frames without an accepted position the next one is accepted whatever its distance,
  // so a track that really moved (a person who stood up) is not rejected for ever.
  int max_gap_frames = 5;
  // > 0: a centred (zero-lag) smoother: at each frame a line fitted to the accepted positions within 3 sigma,
  // weighted by a Gaussian of this many frames' standard deviation (degree-1 LOESS), seam-aware.
  double smoothing_sigma_frames = 0.0;
};

struct FacilitatorTrack {
  int joints = 0;
  std::int64_t frames = 0;
  std::vector<float> x, y;          // frames x joints
  std::vector<std::uint8_t> valid;  // frames x joints
  std::int64_t failures = 0;        // joint-frames masked as estimator failures

  std::size_t at(std::int64_t frame, int joint) const {
    return static_cast<std::size_t>(frame) * static_cast<std::size_t>(joints) + static_cast<std::size_t>(joint);
  }
};

// `frame(t)` gives frame t (0..frames-1) of the pose source; the facilitator is PeopleFrame::facilitator().
// Throws InputError for a joint that is not a BODY_25 index or a frame without an image size.
FacilitatorTrack facilitatorTrack(std::int64_t frames, const std::function<const PeopleFrame&(std::int64_t)>& frame,
                                  const std::vector<int>& joints, int frame_width,
                                  const FacilitatorTrackOptions& options);

// The action chunk at frame t: for s = 0..horizon-1 and each joint, the seam-aware displacement from the
// position at t to the position at t + s + 1, laid out [(s * joints + j) * 2 + {0: dx, 1: dy}], and its
// validity [s * joints + j] (valid at t and at t + s + 1). `values` and `mask` are resized. Frames past the
// end of the track, or from `end` on (-1: the track's end), are invalid. Returns the number of valid entries.
int chunkTarget(const FacilitatorTrack& track, std::int64_t t, int horizon, int frame_width, std::vector<float>& values,
                std::vector<std::uint8_t>& mask, std::int64_t end = -1);

}  // namespace diffusion_facilitator
