#include "diffusion_facilitator/learning/training/speaking_state_labels.h"

#include <torch/torch.h>

#include "diffusion_facilitator/core/dataset/dataset_sessions.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"

namespace diffusion_facilitator {

torch::Tensor speakingStateLabels(const DatasetReader& dataset, double invitation_lead_s) {
  const DatasetFrames& frames = dataset.frames();
  const std::vector<std::string>& folders = dataset.metadata().session_folders;
  const std::vector<bool> speaking = datasetFrameValues<bool>(
      frames, folders, dataset.path(), "speaking-state labels (model.auxiliary_weight)", [](const Session& session) {
        std::vector<bool> of_session = speakingFrames(session);
        if (of_session.empty()) throw InputError("it records no speaking_timeline (only simulated sessions do)");
        return of_session;
      });
  const std::vector<bool> coming =
      datasetInvitationComing(frames, folders, dataset.path(), invitation_lead_s);
  torch::Tensor labels = torch::zeros({frames.count, kSpeakingStateLabels});
  auto at = labels.accessor<float, 2>();
  for (std::int64_t f = 0; f < frames.count; ++f) {
    at[f][kSilenceLabel] = speaking[static_cast<std::size_t>(f)] ? 0.0f : 1.0f;
    at[f][kInvitationComingLabel] = coming[static_cast<std::size_t>(f)] ? 1.0f : 0.0f;
  }
  return labels;
}

}  // namespace diffusion_facilitator
