// Who speaks when, from a session's `speaking_timeline` (written by the simulator; a real recording has
// none): the frames during which some participant holds the turn, for splitting a session's statistics by
// state (someone speaking, or silence between turns).
#pragma once

#include <vector>

namespace diffusion_facilitator {

class Session;

// speaking[i]: frame i's time (Session::stamp) lies within a turn [start_s, end_s). Empty if the session has
// no timeline. Throws FormatError for a turn without start_s/end_s or with end_s before start_s.
std::vector<bool> speakingFrames(const Session& session);

}  // namespace diffusion_facilitator
