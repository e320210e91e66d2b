// The invitation-reach metric: the simulated human facilitator reaches toward a candidate at its
// invitations and far less often elsewhere; a still facilitator never reaches; the session's invitation
// records are read as the simulator wrote them.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/invitation_reach.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"
#include "simulated_session.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {

// A simulated teacher session with the invitation rate raised (most long pauses end in an invitation).
Session invitingSession(const std::string& name, double seconds, const std::function<void(SessionInfo&)>& edit = {}) {
  const TestTempDir dir;
  ConfigNode cfg;
  cfg.set("duration_s", std::to_string(seconds));
  cfg.set("style", "teacher");
  cfg.set("seed", "5");
  cfg.set("discussion.invite_pause_prob", "0.8");
  return writeSimulatedSession((dir.path() / name).string(), cfg, edit);
}

TEST(InvitationReach, TheHumanFacilitatorReachesAtItsInvitationsMoreThanElsewhere) {
  const Session s = invitingSession("human", 240);
  const std::vector<Invitation> invitations = sessionInvitations(s);
  ASSERT_GE(invitations.size(), 6u);
  for (const Invitation& i : invitations) {
    ASSERT_EQ(i.candidates.size(), 2u);
    EXPECT_TRUE(i.target == i.candidates[0] || i.target == i.candidates[1]);
  }
  const std::vector<WindowReach> at = reachAtInvitations(s), control = reachAtControlMoments(s);
  ASSERT_GE(at.size(), invitations.size() - 1);  // the last may lie too near the end
  ASSERT_GE(control.size(), 60u);                // 160 windows of 1.5 s, less those near the invitations
  for (const WindowReach& w : control)
    for (const Invitation& i : invitations) EXPECT_GE(std::abs(w.time_s - i.time_s), 3.0 - 1e-9);
  const InvitationReach r = summarizeInvitationReach(at, control);
  EXPECT_GT(r.toward_share.mean, 0.8) << "the simulated reach is several times the threshold";
  EXPECT_LT(r.control_share.mean, r.toward_share.mean);
  EXPECT_LE(r.toward_share.low, r.toward_share.mean);
  EXPECT_GE(r.toward_share.high, r.toward_share.mean);
  // The lift: toward at the invitations less reached at all elsewhere, clearly above 0 for the human.
  EXPECT_NEAR(r.lift.mean, r.toward_share.mean - r.control_share.mean, 1e-12);
  EXPECT_GT(r.lift.low, 0.0);
  EXPECT_EQ(r.lift.count, r.toward_share.count + r.control_share.count);
  // Reaching at every window, invitation or not, is no lift at all (toward at each invitation, too).
  std::vector<WindowReach> everywhere_at = at, everywhere_control = control;
  for (WindowReach& w : everywhere_at) w.reached = w.toward = true;
  for (WindowReach& w : everywhere_control) w.reached = true;
  const InvitationReach everywhere = summarizeInvitationReach(everywhere_at, everywhere_control);
  EXPECT_EQ(everywhere.lift.mean, 0.0);
  EXPECT_EQ(everywhere.lift.low, 0.0);
  EXPECT_EQ(everywhere.lift.high, 0.0);
  for (const WindowReach& w : at)
    if (w.toward) {
      EXPECT_TRUE(w.reached);
      EXPECT_GE(w.peak_px, InvitationReachOptions{}.min_reach_width * s.info().image_width);
    }
  // A threshold no wrist reaches: nothing counts.
  InvitationReachOptions never;
  never.min_reach_width = 1.0;
  for (const WindowReach& w : reachAtInvitations(s, never)) EXPECT_FALSE(w.toward);
}

TEST(InvitationReach, NoInvitationsNoWindowsAndAnUnseatedCandidateIsAnError) {
  const Session without = invitingSession("none", 30, [](SessionInfo& info) { info.extra.remove("invitations"); });
  EXPECT_TRUE(sessionInvitations(without).empty());
  EXPECT_TRUE(reachAtInvitations(without).empty());
  EXPECT_TRUE(reachAtControlMoments(without).empty());
  const InvitationReach none = summarizeInvitationReach({}, {});
  EXPECT_EQ(none.toward_share.count, 0);
  EXPECT_TRUE(std::isnan(none.toward_share.mean));
  EXPECT_EQ(none.lift.count, 0);
  EXPECT_TRUE(std::isnan(none.lift.mean));

  const Session unseated = invitingSession("unseated", 30, [](SessionInfo& info) {
    YAML::Node invitation(YAML::NodeType::Map);
    invitation["time_s"] = 5.0;
    invitation["target"] = 99;
    invitation["candidates"].push_back(99);
    invitation["candidates"].push_back(98);
    info.extra["invitations"] = YAML::Node(YAML::NodeType::Sequence);
    info.extra["invitations"].push_back(invitation);
  });
  EXPECT_THROW(reachAtInvitations(unseated), FormatError);
  const Session malformed = invitingSession("malformed", 30, [](SessionInfo& info) {
    YAML::Node invitation(YAML::NodeType::Map);
    invitation["time_s"] = 5.0;
    info.extra["invitations"] = YAML::Node(YAML::NodeType::Sequence);
    info.extra["invitations"].push_back(invitation);
  });
  EXPECT_THROW(sessionInvitations(malformed), FormatError);
}

}  // namespace
}  // namespace diffusion_facilitator
