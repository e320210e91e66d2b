// FacilitatorAction messages to and from the core's policy prediction and retargeting input.
#pragma once

#include <diffusion_facilitator/FacilitatorAction.h>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/retarget/facilitator_retargeter.h"

namespace diffusion_facilitator {

// The action for `prediction`, made from `people` (the observation): `current` is the facilitator's
// keypoints at the predicted joints (confidence 0 where unknown or when no facilitator is in view).
// Throws InputError for a prediction whose shapes disagree with its joint list.
FacilitatorAction toActionMsg(const PolicyPrediction& prediction, const PeopleFrame& people,
                              const std_msgs::Header& header, double step_period);
// Throws InputError for a joint name that is not BODY_25 or sizes that disagree.
RetargetInput fromActionMsg(const FacilitatorAction& msg);

}  // namespace diffusion_facilitator
