// The closed loop's deadband that lets the generated facilitator rest (core/policy/rest_deadband.h).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"
#include "diffusion_facilitator/core/policy/rest_deadband.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

// A chunk of `steps` rows for the policy's default joints, all zero.
PolicyPrediction emptyChunk(int steps) { return zeroPrediction(defaultFacilitatorJoints(), steps); }

const RestDeadbands kBoth6{6.0, 6.0};  // head, body

Eigen::Index column(const PolicyPrediction& chunk, int joint) {
  for (std::size_t c = 0; c < chunk.joints.size(); ++c)
    if (chunk.joints[c] == joint) return static_cast<Eigen::Index>(c);
  ADD_FAILURE() << "no column for joint " << joint;
  return 0;
}

TEST(RestDeadband, BodyPartsOfBody25) {
  for (int j : {kNose, kREye, kLEye, kREar, kLEar}) EXPECT_EQ(bodyPartOf(j), BodyPart::kHead) << j;
  for (int j : {kNeck, kRShoulder, kLShoulder, kMidHip}) EXPECT_EQ(bodyPartOf(j), BodyPart::kTrunk) << j;
  EXPECT_EQ(bodyPartOf(kRElbow), BodyPart::kRightArm);
  EXPECT_EQ(bodyPartOf(kRWrist), BodyPart::kRightArm);
  EXPECT_EQ(bodyPartOf(kLElbow), BodyPart::kLeftArm);
  EXPECT_EQ(bodyPartOf(kLWrist), BodyPart::kLeftArm);
  EXPECT_EQ(bodyPartOf(kRKnee), BodyPart::kLowerBody);
  EXPECT_THROW(bodyPartOf(-1), InputError);
  EXPECT_THROW(bodyPartOf(25), InputError);
}

TEST(RestDeadband, SmallMotionIsHeldThroughTheWindowAndThePlanGoesOnFromThere) {
  // The right wrist wanders 0.5 px per step (4 px over an 8-step window), then gestures from step 20.
  PolicyPrediction chunk = emptyChunk(30);
  const Eigen::Index wrist = column(chunk, kRWrist), elbow = column(chunk, kRElbow);
  for (int s = 0; s < 30; ++s) {
    chunk.dx(s, wrist) = 0.5f * static_cast<float>(s + 1) + (s >= 20 ? 6.0f * static_cast<float>(s - 19) : 0.0f);
    chunk.dy(s, wrist) = -0.2f * static_cast<float>(s + 1);
    chunk.dy(s, elbow) = 0.1f * static_cast<float>(s + 1);
  }
  const PolicyPrediction out = holdSmallMotion(chunk, kBoth6, 8);
  ASSERT_EQ(out.joints, chunk.joints);
  for (int s = 0; s < 8; ++s) {
    EXPECT_EQ(out.dx(s, wrist), 0.0f) << s;
    EXPECT_EQ(out.dy(s, wrist), 0.0f) << s;
    EXPECT_EQ(out.dy(s, elbow), 0.0f) << s;
  }
  // After the window every step moves as planned, from the held pose: no jump, the gesture whole.
  for (int s = 8; s < 30; ++s) {
    EXPECT_NEAR(out.dx(s, wrist) - out.dx(s - 1, wrist), chunk.dx(s, wrist) - chunk.dx(s - 1, wrist), 1e-5) << s;
    EXPECT_NEAR(out.dy(s, elbow) - out.dy(s - 1, elbow), chunk.dy(s, elbow) - chunk.dy(s - 1, elbow), 1e-5) << s;
  }
  EXPECT_NEAR(out.dx(29, wrist), chunk.dx(29, wrist) - chunk.dx(7, wrist), 1e-5);
}

TEST(RestDeadband, AGestureMovesItsWholePartAndOnlyItsPart) {
  PolicyPrediction chunk = emptyChunk(30);
  const Eigen::Index wrist = column(chunk, kRWrist), elbow = column(chunk, kRElbow);
  const Eigen::Index nose = column(chunk, kNose), ear = column(chunk, kREar), left = column(chunk, kLWrist);
  for (int s = 0; s < 30; ++s) {
    chunk.dy(s, wrist) = -3.0f * static_cast<float>(s + 1);  // a raise: 24 px over the window
    chunk.dx(s, elbow) = 0.1f * static_cast<float>(s + 1);   // the elbow hardly moves, but it is the same arm
    chunk.dx(s, nose) = 0.3f * static_cast<float>(s + 1);    // the head wanders
    chunk.dx(s, ear) = 0.2f * static_cast<float>(s + 1);
    chunk.dx(s, left) = 0.2f * static_cast<float>(s + 1);  // and so does the other arm
  }
  const PolicyPrediction out = holdSmallMotion(chunk, kBoth6, 8);
  EXPECT_EQ(out.dy.col(wrist), chunk.dy.col(wrist));
  EXPECT_EQ(out.dx.col(elbow), chunk.dx.col(elbow));
  for (Eigen::Index c : {nose, ear, left}) {
    EXPECT_EQ(out.dx(7, c), 0.0f) << c;
    EXPECT_NEAR(out.dx(8, c), chunk.dx(8, c) - chunk.dx(7, c), 1e-6) << c;
  }
  // A head turn of one joint past the deadband moves the whole head, so the face keeps its shape.
  chunk.dx(7, ear) = 7.0f;
  const PolicyPrediction turned = holdSmallMotion(chunk, kBoth6, 8);
  EXPECT_EQ(turned.dx.col(nose), chunk.dx.col(nose));
  EXPECT_EQ(turned.dx.col(ear), chunk.dx.col(ear));
  // The head has its own deadband: with none, its wander passes while the left arm's is held.
  const PolicyPrediction free_head = holdSmallMotion(chunk, RestDeadbands{0.0, 6.0}, 8);
  EXPECT_EQ(free_head.dx.col(nose), chunk.dx.col(nose));
  EXPECT_EQ(free_head.dx(7, left), 0.0f);
  // And a wider one than the body's: the head's 2.4 px are held, the left arm's 1.6 px pass.
  chunk.dx(7, ear) = 0.2f * 8.0f;
  const PolicyPrediction wide_head = holdSmallMotion(chunk, RestDeadbands{3.0, 1.0}, 8);
  EXPECT_EQ(wide_head.dx(7, nose), 0.0f);
  EXPECT_EQ(wide_head.dx(7, ear), 0.0f);
  EXPECT_EQ(wide_head.dx.col(left), chunk.dx.col(left));
}

TEST(RestDeadband, ZeroIsNoneAndBadValuesAreRefused) {
  PolicyPrediction chunk = emptyChunk(6);
  chunk.dx(2, 4) = 1.0f;
  EXPECT_EQ(holdSmallMotion(chunk, RestDeadbands{}, 3).dx, chunk.dx);
  EXPECT_THROW(holdSmallMotion(chunk, RestDeadbands{0.0, -1.0}, 3), InputError);
  EXPECT_THROW(holdSmallMotion(chunk, RestDeadbands{-1.0, 0.0}, 3), InputError);
  EXPECT_THROW(holdSmallMotion(chunk, RestDeadbands{0.0, std::nan("")}, 3), InputError);
  EXPECT_THROW(holdSmallMotion(chunk, RestDeadbands{2.0, 2.0}, 0), InputError);
  // A window longer than the chunk holds all of it.
  EXPECT_TRUE(holdSmallMotion(chunk, RestDeadbands{2.0, 2.0}, 50).dx.isZero());
  // A non-finite step is not taken for rest: it is passed on, for the skeleton to refuse.
  chunk.dx(1, 4) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isnan(holdSmallMotion(chunk, RestDeadbands{2.0, 2.0}, 3).dx(1, 4)));
  // The closed loop's keys: read, 0 by default, out of range refused.
  EXPECT_DOUBLE_EQ(ClosedLoopOptions{}.rest_deadbands.body_px, 0.0);
  EXPECT_DOUBLE_EQ(ClosedLoopOptions{}.rest_deadbands.head_px, 0.0);
  const ClosedLoopOptions read =
      ClosedLoopOptions::fromConfig(ConfigNode::fromString("rest_deadband_px: 5\nhead_rest_deadband_px: 2\n"));
  EXPECT_DOUBLE_EQ(read.rest_deadbands.body_px, 5.0);
  EXPECT_DOUBLE_EQ(read.rest_deadbands.head_px, 2.0);
  EXPECT_THROW(ClosedLoopOptions::fromConfig(ConfigNode::fromString("rest_deadband_px: -1\n")), ConfigError);
  EXPECT_THROW(ClosedLoopOptions::fromConfig(ConfigNode::fromString("head_rest_deadband_px: -1\n")), ConfigError);
}

}  // namespace
}  // namespace diffusion_facilitator
