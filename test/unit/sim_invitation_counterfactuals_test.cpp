// The counterfactual copies at invitations: the forced copy of the choice the session drew is the session
// itself (the random stream is unchanged by forcing), and the four futures differ in the reaching wrist.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/sim/invitation_counterfactuals.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {
namespace {

SimulatorConfig inviting(const std::string& facilitator = "human") {
  ConfigNode cfg;
  cfg.set("duration_s", "120");
  cfg.set("seed", "3");
  cfg.set("render", "false");
  cfg.set("facilitator", facilitator);
  cfg.set("discussion.invite_pause_prob", "0.9");
  return loadSimulatorConfig(cfg);
}

double wristTravel(const Body25Pose& from, const Body25Pose& to, int joint) {
  return std::hypot(to[joint].x - from[joint].x, to[joint].y - from[joint].y);
}

TEST(InvitationCounterfactuals, TheDrawnChoiceReproducesTheSessionAndTheHandsDiffer) {
  const SimulatorConfig config = inviting();
  const auto found = simulateInvitationCounterfactuals(config, 3, 30);
  ASSERT_GE(found.size(), 2u);

  // The session itself, for the frames after the first invitation.
  Simulator session(config);
  std::vector<Body25Pose> truth;
  while (!session.done()) {
    const SimFrame& f = session.step();
    for (const Person& p : f.truth.people)
      if (p.id == session.facilitatorId()) truth.push_back(p.keypoints);
  }
  for (const InvitationCounterfactual& c : found) {
    EXPECT_EQ(c.observed.size(), 4u);
    EXPECT_EQ(c.observed.back().frame_index, c.frame);
    const int drawn_candidate = c.drawn.target == c.drawn.candidates[0] ? 0 : 1;
    const auto& same = c.futures[static_cast<std::size_t>(drawn_candidate * 2 + (c.drawn.right_hand ? 0 : 1))];
    ASSERT_EQ(same.size(), 30u);
    for (std::size_t s = 0; s < same.size(); ++s)
      EXPECT_EQ(same[s][kRWrist].x, truth[static_cast<std::size_t>(c.frame) + 1 + s][kRWrist].x);
    // With the right hand (modes 0, 2) the right wrist travels further in the second than the left one.
    for (int mode = 0; mode < kInvitationModes; ++mode) {
      const Body25Pose& end = c.futures[static_cast<std::size_t>(mode)].back();
      const double right = wristTravel(c.current, end, kRWrist), left = wristTravel(c.current, end, kLWrist);
      if (mode % 2 == 0) {
        EXPECT_GT(right, left) << "invitation " << c.index << " mode " << mode;
      } else {
        EXPECT_GT(left, right) << "invitation " << c.index << " mode " << mode;
      }
    }
  }
}

TEST(InvitationCounterfactuals, ARobotSeatHasNoneToForce) {
  EXPECT_THROW(simulateInvitationCounterfactuals(inviting("robot"), 3, 30), ConfigError);
}

}  // namespace
}  // namespace diffusion_facilitator
