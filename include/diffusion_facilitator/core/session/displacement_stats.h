// Table II of the paper: statistics of one joint's per-frame displacement magnitude (pixels), for the
// facilitator. Seam-aware; a pair of consecutive frames counts only if the joint is valid in both.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

class Session;

// A wrist moving less than this per frame is at rest: the clean simulated facilitator's resting wrist (breathing
// and sway) moves less in most frames, while the estimator's jitter alone is about 0.7 px a frame, so the
// share of still frames tells a policy that holds still from one that never does (docs/experiment.md).
constexpr double kStillPxPerFrame = 0.3;

struct DisplacementStats {
  std::int64_t frames = 0;  // frames seen
  std::int64_t pairs = 0;   // consecutive pairs with the joint valid in both
  double mean = 0.0;
  double stddev = 0.0;  // sample standard deviation
  double min = 0.0;
  double max = 0.0;
  double median = 0.0;
  double still_share = 0.0;  // share of the pairs that moved less than kStillPxPerFrame
  double range() const { return max - min; }
};

class DisplacementAccumulator {
 public:
  // joint: BODY_25 index; the person followed is the facilitator (by role), matched across frames by id.
  explicit DisplacementAccumulator(int image_width, int joint = kRWrist);
  void add(const PeopleFrame& frame);
  DisplacementStats stats() const;
  // Every displacement counted, in order, and the index (0, 1, ... in the order added) of the frame that
  // ended it: the sample behind the statistics, for distribution distances with a block bootstrap.
  const std::vector<double>& displacements() const { return displacements_; }
  const std::vector<std::int64_t>& displacementFrames() const { return displacement_frames_; }

 private:
  int image_width_;
  int joint_;
  bool have_previous_ = false;
  int previous_id_ = -1;
  Keypoint previous_{};
  std::int64_t frames_ = 0, n_ = 0;
  double mean_ = 0.0, m2_ = 0.0, min_ = 0.0, max_ = 0.0;
  std::vector<double> displacements_;
  std::vector<std::int64_t> displacement_frames_;
};

// Over a whole session: the estimator-like keypoints, or the ground truth when `ground_truth` is set.
// Throws InputError if the session has no facilitator (facilitator_id unknown and no role in the files).
DisplacementStats facilitatorDisplacementStats(const Session& session, int joint = kRWrist, bool ground_truth = false);
// The same, with the sample (displacements()) kept.
DisplacementAccumulator facilitatorDisplacements(const Session& session, int joint = kRWrist,
                                                 bool ground_truth = false);

}  // namespace diffusion_facilitator
