// The labels of the policy network's auxiliary head (PolicyNetworkConfig::auxiliary_weight): for every frame
// of a dataset, whether nobody holds the floor (silence) and whether the facilitator's invitation begins within
// the next second. Both are read from the simulator's speaking_timeline and invitations of the dataset's
// sessions; a real recording has neither, so the head is a training aid for simulated data only.
#pragma once

#include <torch/types.h>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/learning/model/speaking_state_label.h"

namespace diffusion_facilitator {

// float [F, kSpeakingStateLabels] of 0 / 1, row f for the dataset's frame f. Throws InputError naming the
// session folder when a session cannot be opened, has a frame count other than its rows in the dataset, or
// records no speaking_timeline or invitations (a real recording). The invitation label is 1 where the
// invitation begins within `invitation_lead_s` (PolicyNetworkConfig::invitationLabelLead).
torch::Tensor speakingStateLabels(const DatasetReader& dataset, double invitation_lead_s = kInvitationLeadSeconds);

}  // namespace diffusion_facilitator
