#include "diffusion_facilitator/core/dataset/dataset_sessions.h"

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"

namespace diffusion_facilitator {

std::vector<DatasetSessionRows> datasetSessionRows(const DatasetFrames& frames,
                                                   const std::vector<std::string>& session_folders,
                                                   const std::string& dataset_path) {
  std::vector<DatasetSessionRows> ranges;
  std::int64_t first = 0;
  for (std::size_t s = 0; s < session_folders.size(); ++s) {
    DatasetSessionRows range{session_folders[s], first, 0};
    while (first + range.rows < frames.count &&
           frames.session[static_cast<std::size_t>(first + range.rows)] == static_cast<int>(s))
      ++range.rows;
    first += range.rows;
    ranges.push_back(range);
  }
  if (first != frames.count)
    throw InputError(dataset_path + ": " + std::to_string(frames.count - first) +
                     " frames belong to no session of session_folders");
  return ranges;
}

std::vector<bool> datasetInvitationComing(const DatasetFrames& frames, const std::vector<std::string>& session_folders,
                                          const std::string& dataset_path, double lead_s) {
  return datasetFrameValues<bool>(
      frames, session_folders, dataset_path, "invitation labels", [lead_s](const Session& session) {
        std::vector<bool> coming = invitationComingFrames(session, lead_s);
        if (coming.empty())
          throw InputError("it records no invitations (only simulated sessions do)");
        return coming;
      });
}

}  // namespace diffusion_facilitator
