// The head-direction contingency metric: the seat geometry, and the simulated human facilitator (whose gaze
// follows the speaker) against a head that never moves.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/head_contingency.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"
#include "diffusion_facilitator/core/sim/simulator.h"
#include "simulated_session.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(SeatBearing, InscribedAngleTowardTheFacilitatorsLeftIsPositive) {
  EXPECT_NEAR(seatBearing(0.0, 60 * kDeg), 60 * kDeg, 1e-12);
  EXPECT_NEAR(seatBearing(0.0, 120 * kDeg), 30 * kDeg, 1e-12);
  EXPECT_NEAR(seatBearing(0.0, 180 * kDeg), 0.0, 1e-12);
  EXPECT_NEAR(seatBearing(0.0, -60 * kDeg), -60 * kDeg, 1e-12);
  // Across the seam: the facilitator at 170 degrees, a speaker at -130 (60 degrees further on).
  EXPECT_NEAR(seatBearing(170 * kDeg, -130 * kDeg), 60 * kDeg, 1e-12);
  EXPECT_EQ(seatBearing(1.0, 1.0), 0.0);
}

// A simulated session written to a temporary folder and read back (the folder goes at once; the keypoints
// stay in memory).
Session simulatedSession(const std::string& name, const std::string& style, double seconds,
                         const std::function<void(SessionInfo&)>& edit = {}) {
  const TestTempDir dir;
  ConfigNode cfg;
  cfg.set("duration_s", std::to_string(seconds));
  cfg.set("style", style);
  cfg.set("seed", "5");
  return writeSimulatedSession((dir.path() / name).string(), cfg, edit);
}

TEST(HeadContingency, TheHumanFacilitatorLooksAtTheNewSpeakerAStillHeadDoesNot) {
  const Session s = simulatedSession("human", "teacher", 240);
  const std::vector<TurnOnsetHead> human = headAtTurnOnsets(s, SkeletonGeometry{});
  // A 4-minute session has some 15-30 participant turns; those straight across are not counted.
  ASSERT_GE(human.size(), 8u);
  for (const TurnOnsetHead& t : human) {
    EXPECT_GE(std::abs(t.bearing), HeadContingencyOptions{}.min_bearing_rad);
    EXPECT_NE(t.speaker, s.info().facilitator_id);
  }
  const HeadContingency h = summarizeHeadContingency(human);
  const HeadContingency still = summarizeHeadContingency(stillHeadAtTurnOnsets(human, 0.0));
  EXPECT_EQ(h.toward_share.count, static_cast<std::int64_t>(human.size()));
  // The simulated facilitator looks at a new speaker within 0.3 s (estimator noise on the keypoints).
  EXPECT_GT(h.toward_share.mean, 0.8);
  EXPECT_EQ(still.toward_share.mean, 0.0);
  EXPECT_LT(h.angle_deg.mean, still.angle_deg.mean);
  EXPECT_LE(h.angle_deg.low, h.angle_deg.mean);
  EXPECT_GE(h.angle_deg.high, h.angle_deg.mean);
  // It looks at the previous speaker until the floor changes, so its head turns toward the new one.
  EXPECT_GT(h.turned_share.mean, 0.6);
  EXPECT_GT(h.approach_deg.low, 5.0);
  EXPECT_EQ(still.turned_share.mean, 0.0);
  // It turns toward the new speaker, not toward everyone alike.
  EXPECT_GT(h.speaker_minus_decoy.low, 5.0);
  EXPECT_EQ(still.speaker_minus_decoy.mean, 0.0);
  for (const TurnOnsetHead& t : human) {
    EXPECT_FALSE(t.decoy_bearings.empty());
    for (double b : t.decoy_bearings) EXPECT_GE(std::abs(b), HeadContingencyOptions{}.min_bearing_rad);
  }
  EXPECT_EQ(still.approach_deg.mean, 0.0);
}

TEST(HeadContingency, TheApproachIsTheHeadsTurnTowardTheSpeakersSide) {
  // From straight ahead toward a speaker at +60 degrees: 20 degrees toward, -20 away, 0 still.
  EXPECT_NEAR(headApproachDeg(0.0, 20 * kDeg, 60 * kDeg), 20.0, 1e-9);
  EXPECT_NEAR(headApproachDeg(0.0, -20 * kDeg, 60 * kDeg), -20.0, 1e-9);
  EXPECT_EQ(headApproachDeg(10 * kDeg, 10 * kDeg, 60 * kDeg), 0.0);
  // From the previous speaker at +60 to a new one at -30: all 90 degrees count, also past the new speaker.
  EXPECT_NEAR(headApproachDeg(60 * kDeg, -30 * kDeg, -30 * kDeg), 90.0, 1e-9);
  EXPECT_NEAR(headApproachDeg(60 * kDeg, -40 * kDeg, -30 * kDeg), 100.0, 1e-9);
  // Linear: two equal moves either way average to nothing, where a distance would average below 0.
  EXPECT_NEAR(headApproachDeg(0.0, 25 * kDeg, 60 * kDeg) + headApproachDeg(0.0, -25 * kDeg, 60 * kDeg), 0.0, 1e-9);
  // Toward several seats: the mean; none is no figure.
  EXPECT_NEAR(meanHeadApproachDeg(0.0, 20 * kDeg, {60 * kDeg, -30 * kDeg}), 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(meanHeadApproachDeg(0.0, 20 * kDeg, {})));
}

TEST(HeadContingency, AHeadHeldToOneSideIsTowardHalfTheSpeakersAndTurnsTowardNone) {
  const Session s = simulatedSession("human", "musician", 240);
  const std::vector<TurnOnsetHead> human = headAtTurnOnsets(s, SkeletonGeometry{});
  ASSERT_GE(human.size(), 8u);
  long left = 0;
  for (const TurnOnsetHead& t : human) left += t.bearing > 0.0;
  // Turned 30 degrees to the left all along: "toward" every speaker on that side, by chance.
  const HeadContingency held = summarizeHeadContingency(stillHeadAtTurnOnsets(human, 30 * kDeg));
  EXPECT_DOUBLE_EQ(held.toward_share.mean, static_cast<double>(left) / static_cast<double>(human.size()));
  EXPECT_EQ(held.turned_share.mean, 0.0);
  EXPECT_EQ(held.turned_share.count, static_cast<std::int64_t>(human.size()));
}

TEST(HeadContingency, NoTimelineNoTurnsAndAnUnknownSpeakerIsAnError) {
  const Session without =
      simulatedSession("notimeline", "teacher", 20, [](SessionInfo& info) { info.extra.remove("speaking_timeline"); });
  EXPECT_TRUE(headAtTurnOnsets(without, SkeletonGeometry{}).empty());
  const HeadContingency none = summarizeHeadContingency({});
  EXPECT_EQ(none.toward_share.count, 0);
  EXPECT_TRUE(std::isnan(none.angle_deg.mean));

  const Session unknown = simulatedSession("unknown", "teacher", 20, [](SessionInfo& info) {
    for (YAML::Node turn : info.extra["speaking_timeline"]) turn["speaker"] = 99;
  });
  EXPECT_THROW(headAtTurnOnsets(unknown, SkeletonGeometry{}), FormatError);
}

}  // namespace
}  // namespace diffusion_facilitator
