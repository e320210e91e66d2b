// Does the facilitator reach toward a quiet participant when the silence calls for it? Measured directly,
// from a session's keypoints and its invitations (speaking_timeline.h): the simulator's facilitator invites
// one of the two quietest participants after a silence nobody broke, with a reach toward their seat. In a
// robot-seat session those invitations are the unseen facilitator's, whose discussion the participants
// follow, so a robot in the seat is scored at the moments a human facilitator reached.
//
// At each invitation, over `window_s` from its time, the facilitator's wrist that moves farthest from where
// it was at that time (the peak of its displacement; either wrist). A reach is a peak of at least
// `min_reach_width` times the image width. It is toward a candidate when it goes to that candidate's side:
// a seat at bearing b from the facilitator's (head_contingency.h's seatBearing; + toward the facilitator's
// left, the image's +x) is reached toward by a wrist moving to sign(b) in x, and a seat within
// `min_bearing_rad` of straight ahead by any reach.
//
// The same measure at control moments, every window of `window_s` that lies at least `window_s` away from
// any invitation (on both sides), says how often the facilitator reaches anyway (a silence nobody breaks
// for long is rare away from the invitations, so the control moments are not limited to silences): a policy whose
// reaches follow the invitations reaches toward a candidate more at invitations than it reaches at all at control
// moments. No motion reaches nowhere; a random training chunk reaches at random.
#pragma once

#include <cstdint>
#include <vector>

#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"

namespace diffusion_facilitator {

class Session;

struct InvitationReachOptions {
  double window_s = 1.5;           // the simulator's reach takes 0.45-0.7 s and is held 0.8-1.4 s
  double min_reach_width = 0.015;  // 29 px at 1920 wide; the simulator's reaches peak at several times this
  double min_bearing_rad = 0.26;   // 15 degrees
};

// The facilitator's reach over one window.
struct WindowReach {
  double time_s = 0.0;
  double peak_px = 0.0;  // the farthest either wrist moved from where it was at time_s (0: no wrist seen)
  double peak_dx = 0.0;  // that displacement's x component (pixels, + to the image's right)
  bool reached = false;  // peak_px >= min_reach_width * width
  bool toward = false;   // at an invitation: reached, to a candidate's side
};

// One window per invitation that starts at least `window_s` before the session ends. Empty when the session
// has no invitations, no seats, or no seat for its facilitator. Throws FormatError for a candidate with no
// seat.
std::vector<WindowReach> reachAtInvitations(const Session& session, const InvitationReachOptions& options = {});

// The control moments (above), one window every `window_s` from the session's start; empty when the
// session has no invitations (nothing to control for).
std::vector<WindowReach> reachAtControlMoments(const Session& session, const InvitationReachOptions& options = {});

// Shares with a 95% bootstrap interval (windows are resampled one by one: they lie seconds apart).
struct InvitationReach {
  Interval toward_share;   // of the invitations: reached toward a candidate
  Interval control_share;  // of the control moments: reached at all
  // toward_share - control_share, the two sets of windows resampled independently: how much more often the
  // facilitator reaches toward a candidate at an invitation than it reaches at all elsewhere. Above 0 with
  // its interval is a reach that follows the invitation; a facilitator that reaches as often anywhere scores
  // 0 or less (conservative: the control counts a reach in any direction).
  Interval lift;
};
InvitationReach summarizeInvitationReach(const std::vector<WindowReach>& invitations,
                                         const std::vector<WindowReach>& control, int resamples = 2000,
                                         std::uint64_t seed = 0);

}  // namespace diffusion_facilitator
