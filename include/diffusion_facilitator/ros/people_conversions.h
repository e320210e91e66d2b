// Conversions between the core's PeopleFrame and the package's People message.
#pragma once

#include <diffusion_facilitator/People.h>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

People toPeopleMsg(const PeopleFrame& frame, const std_msgs::Header& header);
// Throws InputError for a person whose keypoint count is not 25 (BODY_25).
PeopleFrame fromPeopleMsg(const People& msg);

}  // namespace diffusion_facilitator
