// The head's open-loop plan at turn onsets: a policy that plans no motion approaches nobody, one that plans
// exactly what the simulated human then did approaches the new speaker as the human did, one that carries
// its own observed motion on has nothing to carry when the history holds the human still since the onset,
// and plans of two policies pair only on the same turns.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/head_plan.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/session/session.h"
#include "simulated_session.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {

// Plans the facilitator's true future: the displacement of each joint from the observed frame to the frames
// after it, read from the session itself.
class OraclePolicy : public FacilitatorPolicy {
 public:
  explicit OraclePolicy(const Session& session) : session_(session) {}
  const ObservationSpec& spec() const override { return spec_; }
  std::string name() const override { return "oracle"; }
  PolicyPrediction predict(const PolicyObservation& observation) override {
    const std::int64_t f = observation.current().people.frame_index;
    PolicyPrediction p = zeroPrediction(spec_.joints, spec_.horizon);
    const Person* now = session_.keypoints(f).facilitator();
    for (int s = 0; s < spec_.horizon && f + s + 1 < session_.frameCount(); ++s) {
      const Person* later = session_.keypoints(f + s + 1).facilitator();
      if (!now || !later) continue;
      for (std::size_t c = 0; c < spec_.joints.size(); ++c) {
        const auto j = static_cast<std::size_t>(spec_.joints[c]);
        p.dx(s, static_cast<Eigen::Index>(c)) = later->keypoints[j].x - now->keypoints[j].x;
        p.dy(s, static_cast<Eigen::Index>(c)) = later->keypoints[j].y - now->keypoints[j].y;
      }
    }
    return p;
  }

 private:
  const Session& session_;
  ObservationSpec spec_;
};

// Carries the facilitator's observed motion on at the velocity it had from the oldest observed frame to the
// newest: the plan a policy could make by reading only its own history.
class CarryOnPolicy : public FacilitatorPolicy {
 public:
  const ObservationSpec& spec() const override { return spec_; }
  std::string name() const override { return "carry_on"; }
  PolicyPrediction predict(const PolicyObservation& observation) override {
    PolicyPrediction p = zeroPrediction(spec_.joints, spec_.horizon);
    const Person* now = observation.current().people.facilitator();
    const Person* before = observation.frames.back().people.facilitator();
    if (!now || !before) return p;
    const auto frames = static_cast<float>(spec_.lookbackFrames());
    for (std::size_t c = 0; c < spec_.joints.size(); ++c) {
      const auto j = static_cast<std::size_t>(spec_.joints[c]);
      for (int s = 0; s < spec_.horizon; ++s) {
        const auto e = static_cast<Eigen::Index>(c);
        p.dx(s, e) = static_cast<float>(s + 1) * (now->keypoints[j].x - before->keypoints[j].x) / frames;
        p.dy(s, e) = static_cast<float>(s + 1) * (now->keypoints[j].y - before->keypoints[j].y) / frames;
      }
    }
    return p;
  }

 private:
  ObservationSpec spec_;
};

Session humanSession(const TestTempDir& dir) {
  ConfigNode cfg;
  cfg.set("duration_s", "180");
  cfg.set("style", "teacher");
  cfg.set("seed", "9");
  return writeSimulatedSession((dir.path() / "human").string(), cfg);
}

TEST(HeadPlan, NoMotionApproachesNobodyAndTheHumansOwnFutureApproachesAsTheHumanDid) {
  const TestTempDir dir;
  const Session s = humanSession(dir);
  NoMotionPolicy still;
  const std::vector<TurnHeadPlan> none = planHeadAtTurnOnsets(s, still, SkeletonGeometry{}, 2, 0.15);
  ASSERT_GE(none.size(), 8u);
  for (const TurnHeadPlan& p : none) {
    EXPECT_EQ(p.planned_approach_deg, 0.0);
    EXPECT_EQ(p.planned_decoy_deg, 0.0);
  }
  const HeadPlanSummary n = summarizeHeadPlans(none);
  // The simulated human turns toward a new speaker within 0.3 s.
  EXPECT_GT(n.truth_approach_deg.low, 0.0);
  EXPECT_LT(n.planned_minus_truth.high, 0.0);
  // It turns toward the new speaker, not toward everyone else as well.
  EXPECT_GT(n.truth_speaker_minus_decoy.low, 0.0);
  EXPECT_EQ(n.planned_speaker_minus_decoy.mean, 0.0);

  OraclePolicy oracle(s);
  const std::vector<TurnHeadPlan> plans = planHeadAtTurnOnsets(s, oracle, SkeletonGeometry{}, 1, 0.15);
  ASSERT_EQ(plans.size(), none.size());
  int compared = 0;
  for (const TurnHeadPlan& p : plans)
    if (std::isfinite(p.truth_approach_deg)) {
      EXPECT_NEAR(p.planned_approach_deg, p.truth_approach_deg, 1e-3);
      EXPECT_NEAR(p.planned_decoy_deg, p.truth_decoy_deg, 1e-3);
      ++compared;
    }
  EXPECT_GE(compared, 8);
  const PairedPlanDifference d = pairedPlanDifference(plans, none);
  EXPECT_GT(d.approach_deg.low, 0.0);
  EXPECT_NEAR(d.approach_deg.mean, summarizeHeadPlans(plans).planned_approach_deg.mean, 1e-9);
  // The oracle follows the speaker as the human does; no motion scores 0 on both.
  EXPECT_GT(d.speaker_minus_decoy.low, 0.0);
  EXPECT_NEAR(d.speaker_minus_decoy.mean, summarizeHeadPlans(plans).planned_speaker_minus_decoy.mean, 1e-9);
  // By hand: a plan that turns toward everyone alike gains on the approach and not on the second measure.
  std::vector<TurnHeadPlan> everyone = none, somewhat = none;
  for (std::size_t i = 0; i < everyone.size(); ++i) {
    everyone[i].planned_approach_deg = everyone[i].planned_decoy_deg = 10.0 + static_cast<double>(i % 3);
    somewhat[i].planned_approach_deg = 4.0;
    somewhat[i].planned_decoy_deg = 1.0;
  }
  const PairedPlanDifference alike = pairedPlanDifference(everyone, none);
  EXPECT_GT(alike.approach_deg.low, 9.0);
  EXPECT_NEAR(alike.speaker_minus_decoy.mean, 0.0, 1e-12);
  EXPECT_NEAR(alike.speaker_minus_decoy.high, 0.0, 1e-12);
  EXPECT_NEAR(pairedPlanDifference(somewhat, everyone).speaker_minus_decoy.mean, 3.0, 1e-12);
}

TEST(HeadPlan, AHistoryHeldAtTheOnsetLeavesNothingOfTheHumansOwnTurnToCarryOn) {
  const TestTempDir dir;
  const Session s = humanSession(dir);
  CarryOnPolicy carry_on;
  const std::vector<TurnHeadPlan> live = planHeadAtTurnOnsets(s, carry_on, SkeletonGeometry{}, 1, 0.2);
  const std::vector<TurnHeadPlan> held =
      planHeadAtTurnOnsets(s, carry_on, SkeletonGeometry{}, 1, 0.2, PlanHistory::kHeldAtOnset);
  ASSERT_GE(live.size(), 8u);
  ASSERT_EQ(held.size(), live.size());
  // Live, the human's head has begun to turn toward the speaker by then, and carrying it on turns the head.
  std::size_t turned = 0;
  for (const TurnHeadPlan& p : live)
    if (std::abs(p.planned_approach_deg) > 1.0) ++turned;
  EXPECT_GE(4 * turned, live.size());
  EXPECT_GT(summarizeHeadPlans(live).planned_approach_deg.low, 0.0);
  // Held, there is nothing of its own to carry on.
  for (const TurnHeadPlan& p : held) {
    EXPECT_EQ(p.planned_approach_deg, 0.0);
    EXPECT_EQ(p.planned_decoy_deg, 0.0);
  }
  // The truth then runs from the onset, so it includes the human's first turn: it is the larger.
  EXPECT_GT(summarizeHeadPlans(held).truth_approach_deg.mean, summarizeHeadPlans(live).truth_approach_deg.mean);
  EXPECT_EQ(parsePlanHistory(planHistoryName(PlanHistory::kHeldAtOnset), "x"), PlanHistory::kHeldAtOnset);
  EXPECT_EQ(parsePlanHistory("live", "x"), PlanHistory::kLive);
  EXPECT_THROW(parsePlanHistory("frozen", "x"), ConfigError);
}

TEST(HeadPlan, BadArgumentsAndPlansOfOtherTurnsAreErrors) {
  const TestTempDir dir;
  const Session s = humanSession(dir);
  NoMotionPolicy still;
  EXPECT_THROW(planHeadAtTurnOnsets(s, still, SkeletonGeometry{}, 0), InputError);
  EXPECT_THROW(planHeadAtTurnOnsets(s, still, SkeletonGeometry{}, 1, -0.1), InputError);
  std::vector<TurnHeadPlan> plans = planHeadAtTurnOnsets(s, still, SkeletonGeometry{}, 1);
  ASSERT_GE(plans.size(), 2u);
  std::vector<TurnHeadPlan> fewer(plans.begin() + 1, plans.end());
  EXPECT_THROW(pairedPlanDifference(plans, fewer), InputError);
  std::vector<TurnHeadPlan> shifted = plans;
  shifted[0].turn.start_s += 1.0;
  EXPECT_THROW(pairedPlanDifference(plans, shifted), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
