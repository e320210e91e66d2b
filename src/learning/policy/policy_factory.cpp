#include "diffusion_facilitator/learning/policy/policy_factory.h"

#include <filesystem>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

const char* const kNoMotionCheckpoint = "no_motion";

std::unique_ptr<FacilitatorPolicy> makeFacilitatorPolicy(const std::string& checkpoint,
                                                         const PolicyLoadOptions& options,
                                                         Conditioning no_motion_conditioning) {
  if (checkpoint == kNoMotionCheckpoint) {
    ObservationSpec spec;
    if (options.expected_spec)
      spec = *options.expected_spec;
    else
      spec.conditioning = no_motion_conditioning;
    return std::make_unique<NoMotionPolicy>(spec);
  }
  if (checkpoint.empty()) throw ConfigError("checkpoint: empty; give a checkpoint folder or 'no_motion'");
  if (!std::filesystem::is_directory(checkpoint))
    throw FormatError(checkpoint + ": checkpoint folder not found (or give 'no_motion' for the no-motion baseline)");
  // A trained checkpoint knows its own conditioning and joints; the caller follows them.
  return DiffusionPolicy::load(checkpoint, options);
}

std::string describePolicy(const FacilitatorPolicy& policy) {
  if (const auto* diffusion = dynamic_cast<const DiffusionPolicy*>(&policy)) return diffusion->description();
  return policy.name();
}

RestPose restPoseOf(const std::string& checkpoint) {
  if (checkpoint == kNoMotionCheckpoint)
    throw ConfigError(
        "the no_motion baseline has no rest pose, so it cannot drive a generated facilitator; give a "
        "trained checkpoint (train_policy; the main job writes runs/main/policy_keypoints) or use the "
        "observed facilitator");
  return checkpointRestPose(checkpoint);
}

}  // namespace diffusion_facilitator
