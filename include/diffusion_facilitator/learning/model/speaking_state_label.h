// The labels the policy network's auxiliary head predicts (PolicyNetworkConfig::auxiliary_weight), one output
// each; training/speaking_state_labels.h reads them from a dataset's simulated sessions.
#pragma once

#include <cstdint>

namespace diffusion_facilitator {

// Columns of the head's output and of the label tensor.
enum SpeakingStateLabel : std::int64_t { kSilenceLabel = 0, kInvitationComingLabel = 1, kSpeakingStateLabels = 2 };

// How far ahead an invitation counts as coming: the one second the policy's action chunk spans, over which
// the visible cue (a silence nobody breaks, heads that wander) was measured by the probe of
// docs/experiment.md (scripts/probe-visible-state.py).
constexpr double kInvitationLeadSeconds = 1.0;

// Their names in reports, in column order.
constexpr const char* kSpeakingStateLabelNames[kSpeakingStateLabels] = {"silence", "invitation within 1 s"};

}  // namespace diffusion_facilitator
