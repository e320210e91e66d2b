#include "diffusion_facilitator/core/dataset/discussion_timeline.h"

#include <algorithm>

#include "diffusion_facilitator/core/dataset/dataset_sessions.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

DiscussionMoment discussionMomentAt(const std::vector<SpeakingTurn>& turns, const std::vector<int>& participants,
                                    double t_s) {
  DiscussionMoment m;
  for (int id : participants) m.spoken_s.emplace_back(id, 0.0);
  double last_end = 0.0;  // the floor was last held then; the session's start if never
  for (const SpeakingTurn& turn : turns) {
    if (turn.start_s > t_s) continue;
    if (t_s < turn.end_s) {
      m.speaker = turn.speaker;
      continue;
    }
    last_end = std::max(last_end, turn.end_s);
    for (auto& [id, seconds] : m.spoken_s)
      if (id == turn.speaker) seconds += turn.end_s - turn.start_s;
  }
  m.silence_s = m.speaker >= 0 ? 0.0 : std::max(0.0, t_s - last_end);
  return m;
}

std::vector<int> participantSeats(const Session& session) {
  std::vector<int> ids;
  for (const SeatInfo& seat : session.info().seats)
    if (seat.role == Role::kParticipant) ids.push_back(seat.id);
  return ids;
}

std::vector<DiscussionMoment> discussionMoments(const Session& session) {
  const YAML::Node& extra = session.info().extra;
  if (!extra || !extra["speaking_timeline"])
    throw InputError("session " + session.folder() +
                     " records no speaking_timeline (only simulated sessions do): the discussion context `oracle` "
                     "reads the discussion's state from it");
  const std::vector<SpeakingTurn> turns = speakingTurns(session);
  const std::vector<int> participants = participantSeats(session);
  std::vector<DiscussionMoment> moments;
  moments.reserve(static_cast<std::size_t>(session.frameCount()));
  for (std::int64_t i = 0; i < session.frameCount(); ++i)
    moments.push_back(discussionMomentAt(turns, participants, session.stamp(i)));
  return moments;
}

std::vector<DiscussionMoment> datasetDiscussionMoments(const DatasetFrames& frames,
                                                       const std::vector<std::string>& session_folders,
                                                       const std::string& dataset_path) {
  return datasetFrameValues<DiscussionMoment>(frames, session_folders, dataset_path, "discussion context",
                                              discussionMoments);
}

}  // namespace diffusion_facilitator
