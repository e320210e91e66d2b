// THE place policy_node gets its policy from. `checkpoint` is a checkpoint folder (config + weights +
// normalisation statistics) or "no_motion" (NoMotionPolicy: predicts no movement, so the robot follows the
// observed pose). The learning core's loader plugs in here with one line.
#pragma once

#include <memory>
#include <string>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/rest_pose.h"

namespace diffusion_facilitator {

// The pseudo-checkpoint of the no-motion baseline.
extern const char* const kNoMotionCheckpoint;

// threads: libtorch's intra-op threads for a trained policy (0 keeps libtorch's default); inference: auto,
// eigen or libtorch (PolicyLoadOptions::inference).
// no_motion_conditioning: what the no-motion baseline claims to be conditioned on (a real checkpoint
// says so itself). Throws ConfigError/FormatError when the checkpoint cannot be loaded.
std::unique_ptr<FacilitatorPolicy> makeFacilitatorPolicy(const std::string& checkpoint,
                                                         Conditioning no_motion_conditioning = Conditioning::kPlotted,
                                                         int threads = 0, const std::string& inference = "auto");

// Where the robot's generated facilitator starts in closed loop: the checkpoint's rest pose. Throws
// ConfigError for no_motion (it learned no pose) and for a checkpoint made before rest poses were stored.
RestPose restPoseOf(const std::string& checkpoint);

}  // namespace diffusion_facilitator
