#include "diffusion_facilitator/learning/training/speaking_state_labels.h"

#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"

namespace diffusion_facilitator {

torch::Tensor speakingStateLabels(const DatasetReader& dataset) {
  const DatasetFrames& frames = dataset.frames();
  const std::vector<std::string>& folders = dataset.metadata().session_folders;
  torch::Tensor labels = torch::zeros({frames.count, kSpeakingStateLabels});
  auto at = labels.accessor<float, 2>();
  std::int64_t first = 0;  // the dataset's first frame of the session being read: sessions are stored in order
  for (std::size_t s = 0; s < folders.size(); ++s) {
    std::int64_t rows = 0;
    while (first + rows < frames.count && frames.session[static_cast<std::size_t>(first + rows)] == static_cast<int>(s))
      ++rows;
    const std::string where = dataset.path() + ": session " + folders[s];
    const Session session = [&] {
      try {
        return Session::open(folders[s]);
      } catch (const std::exception& e) {
        throw InputError(where + " cannot be opened for the auxiliary head's labels: " + e.what());
      }
    }();
    if (session.frameCount() != rows)
      throw InputError(where + " has " + std::to_string(session.frameCount()) + " frames, the dataset " +
                       std::to_string(rows) + " of it");
    const std::vector<bool> speaking = speakingFrames(session);
    const std::vector<bool> coming = invitationComingFrames(session, kInvitationLeadSeconds);
    if (speaking.empty() || coming.empty())
      throw InputError(where +
                       " records no speaking_timeline or invitations (only simulated sessions do): "
                       "model.auxiliary_weight needs them");
    for (std::int64_t i = 0; i < rows; ++i) {
      at[first + i][kSilenceLabel] = speaking[static_cast<std::size_t>(i)] ? 0.0f : 1.0f;
      at[first + i][kInvitationComingLabel] = coming[static_cast<std::size_t>(i)] ? 1.0f : 0.0f;
    }
    first += rows;
  }
  if (first != frames.count)
    throw InputError(dataset.path() + ": " + std::to_string(frames.count - first) +
                     " frames belong to no session of session_folders");
  return labels;
}

}  // namespace diffusion_facilitator
