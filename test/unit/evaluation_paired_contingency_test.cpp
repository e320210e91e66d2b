// Pairing a policy's rollouts with a control's moment by moment: the per-moment means over each side's
// rollouts, the moments only one side has, the lift's difference, and a session against itself.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/interval_csv.h"
#include "diffusion_facilitator/core/evaluation/paired_contingency.h"
#include "diffusion_facilitator/core/session/session.h"
#include "simulated_session.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {

TurnOnsetHead turn(double start_s, int speaker, bool toward, double angle_deg) {
  TurnOnsetHead t;
  t.start_s = start_s;
  t.speaker = speaker;
  t.toward = toward;
  t.angle_deg = angle_deg;
  // Here a head that is turned toward the speaker also turned toward them.
  t.approach_deg = toward ? 10.0 : -2.0;
  t.turned_toward = toward;
  // And it turned 4 degrees toward the other participants whatever it did.
  t.decoy_approach_deg = 4.0;
  return t;
}

WindowReach window(double time_s, bool reached, bool toward) {
  WindowReach w;
  w.time_s = time_s;
  w.reached = reached;
  w.toward = toward;
  return w;
}

TEST(PairedContingency, EachSideIsAveragedOverItsRolloutsPerMomentAndOnlySharedMomentsCount) {
  // Two policy rollouts of one session (two training seeds): the first turn toward in one of them, the
  // second in both. A third turn only the policy measured is left out.
  ContingencyMoments p0{"teacher/seed 1/100 frames", {turn(1.0, 2, true, 20), turn(5.0, 3, true, 30)}, {}, {}};
  ContingencyMoments p1{
      "teacher/seed 1/100 frames", {turn(1.0, 2, false, 60), turn(5.0, 3, true, 40), turn(9.0, 1, true, 10)}, {}, {}};
  ContingencyMoments q{"teacher/seed 1/100 frames", {turn(1.0, 2, false, 50), turn(5.0, 3, false, 50)}, {}, {}};
  // A turn at the same time with another speaker is another moment.
  q.turns.push_back(turn(9.0, 4, false, 50));
  const PairedContingency c = comparePairedContingency({p0, p1}, {q});
  EXPECT_EQ(c.references, 1);
  EXPECT_EQ(c.head_toward.difference.count, 2);
  EXPECT_DOUBLE_EQ(c.head_toward.policy.mean, 0.75);  // (0.5 + 1) / 2
  EXPECT_DOUBLE_EQ(c.head_toward.control.mean, 0.0);
  EXPECT_DOUBLE_EQ(c.head_toward.difference.mean, 0.75);
  EXPECT_DOUBLE_EQ(c.head_angle_deg.policy.mean, 37.5);  // (40 + 35) / 2
  EXPECT_DOUBLE_EQ(c.head_angle_deg.difference.mean, -12.5);
  EXPECT_DOUBLE_EQ(c.head_turned.difference.mean, 0.75);
  EXPECT_DOUBLE_EQ(c.head_approach_deg.policy.mean, 7.0);  // (4 + 10) / 2
  EXPECT_DOUBLE_EQ(c.head_approach_deg.difference.mean, 9.0);
  // Toward the speaker minus toward the others: (0 + 6) / 2 for the policy, -6 for the control.
  EXPECT_DOUBLE_EQ(c.head_speaker_minus_decoy.policy.mean, 3.0);
  EXPECT_DOUBLE_EQ(c.head_speaker_minus_decoy.control.mean, -6.0);
  EXPECT_DOUBLE_EQ(c.head_speaker_minus_decoy.difference.mean, 9.0);
  EXPECT_LE(c.head_toward.difference.low, c.head_toward.difference.mean);
  EXPECT_GE(c.head_toward.difference.high, c.head_toward.difference.mean);
  // No invitations on either side: nothing to pair, and no number pretends otherwise.
  EXPECT_EQ(c.invitation_toward.difference.count, 0);
  EXPECT_TRUE(std::isnan(c.lift_difference.mean));
}

TEST(PairedContingency, TheLiftDifferenceSubtractsEachSidesReachAtControlMoments) {
  // The policy reaches toward the candidate at both invitations and never elsewhere; the control reaches
  // everywhere, toward a candidate at one invitation in two.
  const ContingencyMoments p{"musician/seed 3/900 frames",
                             {},
                             {window(10, true, true), window(40, true, true)},
                             {window(0, false, false), window(20, false, false), window(60, false, false)}};
  const ContingencyMoments q{"musician/seed 3/900 frames",
                             {},
                             {window(10, true, true), window(40, true, false)},
                             {window(0, true, false), window(20, true, false), window(60, true, false)}};
  const PairedContingency c = comparePairedContingency({p}, {q});
  EXPECT_DOUBLE_EQ(c.invitation_toward.difference.mean, 0.5);
  EXPECT_DOUBLE_EQ(c.control_reached.difference.mean, -1.0);
  // Policy's lift 1 - 0, control's 0.5 - 1.
  EXPECT_DOUBLE_EQ(c.lift_difference.mean, 1.5);
  EXPECT_EQ(c.lift_difference.count, 5);
}

TEST(PairedContingency, RolloutsOfDifferentSessionsDoNotPair) {
  const ContingencyMoments p{"teacher/seed 1/100 frames", {turn(1.0, 2, true, 20)}, {}, {}};
  const ContingencyMoments q{"teacher/seed 2/100 frames", {turn(1.0, 2, false, 50)}, {}, {}};
  EXPECT_THROW(comparePairedContingency({p}, {q}), InputError);
  EXPECT_THROW(comparePairedContingency({}, {q}), InputError);
  // Only the shared session's moments count.
  const ContingencyMoments q1{"teacher/seed 1/100 frames", {turn(1.0, 2, false, 50)}, {}, {}};
  const PairedContingency c = comparePairedContingency({p}, {q, q1});
  EXPECT_EQ(c.references, 1);
  EXPECT_EQ(c.head_toward.difference.count, 1);
  EXPECT_DOUBLE_EQ(c.head_toward.difference.mean, 1.0);
}

TEST(PairedContingency, ASimulatedSessionAgainstItselfDiffersByNothing) {
  const TestTempDir dir;
  ConfigNode cfg;
  cfg.set("duration_s", "150");
  cfg.set("style", "teacher");
  cfg.set("seed", "7");
  cfg.set("discussion.invite_pause_prob", "0.8");
  const Session s = writeSimulatedSession((dir.path() / "human").string(), cfg);
  const ContingencyMoments m = contingencyMoments(s, SkeletonGeometry{});
  EXPECT_EQ(m.reference, "teacher/seed 7/" + std::to_string(s.info().frame_count) + " frames");
  ASSERT_GE(m.turns.size(), 5u);
  ASSERT_GE(m.invitations.size(), 1u);
  const PairedContingency c = comparePairedContingency({m}, {m});
  EXPECT_EQ(c.head_toward.difference.count, static_cast<std::int64_t>(m.turns.size()));
  EXPECT_EQ(c.head_toward.difference.mean, 0.0);
  EXPECT_EQ(c.head_toward.difference.low, 0.0);
  EXPECT_EQ(c.head_toward.difference.high, 0.0);
  EXPECT_EQ(c.head_turned.difference.mean, 0.0);
  EXPECT_EQ(c.head_approach_deg.difference.mean, 0.0);
  EXPECT_EQ(c.invitation_toward.difference.count, static_cast<std::int64_t>(m.invitations.size()));
  EXPECT_EQ(c.lift_difference.mean, 0.0);
  // The simulated human looks at most new speakers.
  EXPECT_GT(c.head_toward.policy.mean, 0.7);
}

TEST(IntervalCsv, OneRowPerFigureAndNanWhereThereIsNone) {
  IntervalCsv csv;
  csv.add("head_approach_deg", "policy - random_chunk", Interval{8.125, 1.0, 15.5, 75});
  csv.add("lift", "policy - random_chunk", Interval{});
  EXPECT_EQ(csv.text(),
            "measure,who,mean,low,high,count\n"
            "head_approach_deg,policy - random_chunk,8.125,1,15.5,75\n"
            "lift,policy - random_chunk,nan,nan,nan,0\n");
}

}  // namespace
}  // namespace diffusion_facilitator
