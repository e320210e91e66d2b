// Who speaks when, from a session's `speaking_timeline` (written by the simulator; a real recording has
// none): the turns, and the frames during which some participant holds the turn, for splitting a session's
// statistics by state (someone speaking, or silence between turns) and for measuring how the facilitator
// reacts to who has just taken the floor (head_contingency.h); and the facilitator's invitations of a quiet
// participant (`invitations`, also the simulator's; invitation_reach.h).
#pragma once

#include <vector>

#include <yaml-cpp/yaml.h>

namespace diffusion_facilitator {

class Session;

struct SpeakingTurn {
  int speaker = -1;  // seat id
  double start_s = 0.0;
  double end_s = 0.0;
  bool invited = false;  // began after the facilitator's invitation
};

// An invitation: after a silence nobody broke, the facilitator reached toward one of the two quietest
// participants (the candidates) and that one took the floor. In a robot-seat session these are the unseen
// facilitator's, whose discussion the participants follow.
struct Invitation {
  double time_s = 0.0;
  int target = -1;              // seat id of the invited participant
  std::vector<int> candidates;  // seat ids of the two quietest participants, the target among them
  bool right_hand = true;
};

// The `speaking_timeline` and `invitations` entries of session.yaml as the readers below read them (the
// simulator writes them; one place names the keys).
YAML::Node speakingTimelineYaml(const std::vector<SpeakingTurn>& turns);
YAML::Node invitationsYaml(const std::vector<Invitation>& invitations);

// The session's invitations in the order written; empty if it has none. Throws FormatError for one without
// time_s, target or candidates.
std::vector<Invitation> sessionInvitations(const Session& session);

// The timeline's turns in the order written; empty if the session has none. Throws FormatError for a turn
// without start_s/end_s or with end_s before start_s.
std::vector<SpeakingTurn> speakingTurns(const Session& session);

// speaking[i]: frame i's time (Session::stamp) lies within a turn [start_s, end_s). Empty if the session has
// no timeline. Throws as speakingTurns.
std::vector<bool> speakingFrames(const Session& session);

// coming[i]: an invitation begins after frame i's time and at most lead_s later (the facilitator is about
// to reach). Empty if the session records no invitations. Throws as sessionInvitations.
std::vector<bool> invitationComingFrames(const Session& session, double lead_s);

}  // namespace diffusion_facilitator
