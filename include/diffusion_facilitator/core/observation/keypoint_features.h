// The keypoints conditioning: everyone's BODY_25 keypoints in one frame as a fixed-length vector, the
// low-dimensional observation of Pearce et al. that an MLP embeds into the observation token.
//
// Slots: max_people persons, the facilitator first (zeros when none is in view), then the others in order of
// azimuth relative to the facilitator (seam-aware, from -pi to pi); extra persons beyond the slots are left
// out, empty slots are zeros. Per slot, kKeypointFeaturesPerPerson values:
//   present (1), sin and cos of the person's azimuth relative to the reference direction, the person's
//   elevation / (pi / 2), then for each of the 25 keypoints its azimuth and elevation offsets from the
//   person's centre in units of 0.2 rad (a seated upper body spans about 2 units) and its confidence; a
//   missing keypoint (below min_confidence, or not finite) is (0, 0, 0).
// The reference direction is the facilitator's centre in the frame (the image centre, azimuth 0, when no
// facilitator is in view), so the features do not change when the group sits at another azimuth, and a
// person's own posture is seen relative to their own seat direction, whatever the equirectangular
// distortion at that azimuth.
#pragma once

#include <vector>

#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

constexpr int kKeypointFeaturesPerPerson = 4 + 25 * 3;

// Features of one frame: spec.max_people * kKeypointFeaturesPerPerson values.
int keypointFrameFeatureDim(const ObservationSpec& spec);
// Throws InputError for a frame without a positive image size.
std::vector<float> keypointFrameFeatures(const PeopleFrame& frame, const ObservationSpec& spec);
// The person in each of the spec.max_people slots (slot 0 the facilitator; nullptr for an empty slot), in
// the order the features fill them. Throws as keypointFrameFeatures.
std::vector<const Person*> keypointSlotPeople(const PeopleFrame& frame, const ObservationSpec& spec);
// The observation of a history (newest first): the frames' features concatenated, history * frame dim.
int keypointFeatureDim(const ObservationSpec& spec);

}  // namespace diffusion_facilitator
