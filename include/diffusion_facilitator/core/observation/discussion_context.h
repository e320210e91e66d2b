// The discussion's state as an input beside the keypoints (ObservationSpec::discussion_context): who holds
// the floor, how long nobody has, and how much each participant has spoken so far. The facilitator's
// invitation depends on exactly these (after a silence nobody breaks, one of the two who have spoken least:
// docs/simulator.md), and none of them is in 0.1 s of keypoints: the silence must be counted over seconds
// and the floor shares over the whole session.
//
// `oracle` reads the state from a simulated session's speaking_timeline (core/dataset/discussion_timeline.h),
// so a policy conditioned on it is an upper bound for what a tracker of the visible discussion could give,
// not a policy for a robot: a real recording and a live camera have no timeline.
//
// Features (discussionContextDim): the silence so far in seconds (capped at kDiscussionSilenceCapSeconds),
// then for each participant slot of the keypoint features (slots 1 .. max_people - 1, the same persons in
// the same order, so the network can tie a slot's context to its keypoints and azimuth):
//   holds the floor (1 / 0), one of the two who have spoken least (1 / 0), their share of the seconds spoken
//   so far (0 before anyone has finished a turn); an empty slot is (0, 0, 0).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

constexpr int kDiscussionFeaturesPerSlot = 3;
constexpr double kDiscussionSilenceCapSeconds = 10.0;

// The discussion at one moment.
struct DiscussionMoment {
  int speaker = -1;        // seat id of the participant holding the floor; -1 in a silence
  double silence_s = 0.0;  // seconds since the floor was last held (since the start if never); 0 while held
  // Every participant's seat id and the seconds of their turns finished so far (a turn counts when it ends,
  // as the simulator counts it).
  std::vector<std::pair<int, double>> spoken_s;

  // The seat ids of the two who have spoken least (ties: the lower seat id first); fewer if fewer take part.
  std::vector<int> quietest() const;
};

// 0 for `none`; 1 + (max_people - 1) * kDiscussionFeaturesPerSlot otherwise.
int discussionContextDim(const ObservationSpec& spec);
// The keypoints conditioning's whole observation vector: the history's keypoint features, then the
// discussion context.
int observationFeatureDim(const ObservationSpec& spec);
// discussionContextDim(spec) values for `moment`, the slots as `frame` (the observation's newest frame) fills
// them. Throws InputError for a frame without an image size or a moment whose silence is negative or not finite.
std::vector<float> discussionContextFeatures(const DiscussionMoment& moment, const PeopleFrame& frame,
                                             const ObservationSpec& spec);

}  // namespace diffusion_facilitator
