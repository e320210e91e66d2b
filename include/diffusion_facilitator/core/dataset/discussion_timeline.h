// The discussion context's `oracle` (core/observation/discussion_context.h): the discussion's state at each
// moment, read from a simulated session's speaking_timeline. A real recording has no timeline, so a policy
// conditioned on it can be trained and scored on simulated sessions only.
#pragma once

#include <string>
#include <vector>

#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"

namespace diffusion_facilitator {

class Session;
struct DatasetFrames;

// The moment at t_s of a discussion among `participants` (seat ids) with these turns: only what has happened
// by t_s counts (a turn holds the floor from start_s to end_s; its seconds count once it has ended).
DiscussionMoment discussionMomentAt(const std::vector<SpeakingTurn>& turns, const std::vector<int>& participants,
                                    double t_s);

// The moment of each of the session's frames (at Session::stamp). Throws InputError naming the session when
// it records no speaking_timeline (a real recording, or a session simulated before the timeline was written).
std::vector<DiscussionMoment> discussionMoments(const Session& session);

// The moment of each of a dataset's frames, from its sessions (row i of a session's rows is the session's
// frame i). Throws InputError naming `dataset_path` and the session when one cannot be opened, has fewer frames
// than its rows, or records no timeline.
std::vector<DiscussionMoment> datasetDiscussionMoments(const DatasetFrames& frames,
                                                       const std::vector<std::string>& session_folders,
                                                       const std::string& dataset_path);

// The seat ids of the session's participants.
std::vector<int> participantSeats(const Session& session);

}  // namespace diffusion_facilitator
