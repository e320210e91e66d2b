// How the standardised action chunk z = (a - mean) / std is shown to the network
// (PolicyNetworkConfig::action_transform, applied and inverted by BatchNormalizer).
#pragma once

#include "diffusion_facilitator/core/config/config_node.h"

namespace diffusion_facilitator {

// kNone: z itself. kAsinh: asinh(z) in training, sinh of the sampled chunk at inference.
enum class ActionTransform { kNone, kAsinh };

// Their names in configuration files and checkpoints: none, asinh. The one list of allowed values.
const EnumNames<ActionTransform>& actionTransformNames();

}  // namespace diffusion_facilitator
