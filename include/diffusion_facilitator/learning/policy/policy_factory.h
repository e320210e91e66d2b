// THE place a policy comes from, for policy_node and the offline tools alike. `checkpoint` is a checkpoint
// folder (config + weights + normalisation statistics) or "no_motion" (NoMotionPolicy: predicts no movement,
// so the robot follows the observed pose). No ROS in here: it is the learning core's loader behind one name.
#pragma once

#include <memory>
#include <string>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/rest_pose.h"
#include "diffusion_facilitator/learning/policy/diffusion_policy.h"

namespace diffusion_facilitator {

// The pseudo-checkpoint of the no-motion baseline.
extern const char* const kNoMotionCheckpoint;

// `options` go to DiffusionPolicy::load for a trained checkpoint. no_motion_conditioning: what the no-motion
// baseline claims to be conditioned on (a real checkpoint says so itself; options.expected_spec, when set,
// gives the no-motion baseline its whole spec). Throws ConfigError/FormatError when the checkpoint cannot be
// loaded.
std::unique_ptr<FacilitatorPolicy> makeFacilitatorPolicy(const std::string& checkpoint,
                                                         const PolicyLoadOptions& options = {},
                                                         Conditioning no_motion_conditioning = Conditioning::kPlotted);

// One line naming what was loaded: DiffusionPolicy::description() for a trained policy, else its name.
std::string describePolicy(const FacilitatorPolicy& policy);

// Where the robot's generated facilitator starts in closed loop: the checkpoint's rest pose. Throws
// ConfigError for no_motion (it learned no pose) and for a checkpoint made before rest poses were stored.
RestPose restPoseOf(const std::string& checkpoint);

}  // namespace diffusion_facilitator
