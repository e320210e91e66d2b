// JointCommandFilter: every output within the position limits, every step within the velocity limit, in
// stamp time and in wall-clock time.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/retarget/joint_command_filter.h"

using namespace diffusion_facilitator;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

RobotJointLimits twoJoints() {
  return RobotJointLimits::fromUrdfString(
      "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
      "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='2'/></joint>"
      "<joint name='j2' type='revolute'><parent link='b'/><child link='c'/>"
      "<limit lower='0.5' upper='2' effort='1' velocity='1'/></joint></robot>");
}

JointCommandFilterOptions noSmoothing() { return {0.0, 0.1, 1.0}; }

// j1 as above and a continuous joint without any <limit>: no velocity limit in the URDF.
RobotJointLimits withUnlimitedJoint() {
  return RobotJointLimits::fromUrdfString(
      "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
      "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/>"
      "<limit lower='-1' upper='1' effort='1' velocity='2'/></joint>"
      "<joint name='spin' type='continuous'><parent link='b'/><child link='c'/></joint></robot>");
}

}  // namespace

TEST(RetargetFilter, StartsAtRestClampedIntoLimits) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  EXPECT_DOUBLE_EQ(f.positions()[0], 0.0);
  EXPECT_DOUBLE_EQ(f.positions()[1], 0.5);  // 0 is below j2's lower limit
  f.update(1.0, {1.0, 2.0});                // first call only records the stamp
  EXPECT_DOUBLE_EQ(f.positions()[0], 0.0);
}

TEST(RetargetFilter, VelocityLimitBoundsEachStep) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  f.update(0.0, {kNaN, kNaN});
  f.update(0.05, {1.0, 2.0});
  EXPECT_NEAR(f.positions()[0], 0.1, 1e-12);   // 2 rad/s * 0.05 s
  EXPECT_NEAR(f.positions()[1], 0.55, 1e-12);  // 1 rad/s * 0.05 s
  // A long gap moves no further than max_step_seconds at full speed.
  f.update(10.0, {1.0, 2.0});
  EXPECT_NEAR(f.positions()[0], 0.3, 1e-12);
}

TEST(RetargetFilter, TargetsOutsideLimitsAreClamped) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  f.update(0.0, {kNaN, kNaN});
  for (int i = 1; i <= 100; ++i) f.update(i * 0.05, {50.0, -50.0});
  EXPECT_DOUBLE_EQ(f.positions()[0], 1.0);
  EXPECT_DOUBLE_EQ(f.positions()[1], 0.5);
}

TEST(RetargetFilter, NaNHoldsAndOldStampsDoNotMove) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  f.update(0.0, {kNaN, kNaN});
  f.update(0.05, {0.5, 1.0});
  const double j2 = f.positions()[1];
  f.update(0.1, {0.5, kNaN});
  EXPECT_DOUBLE_EQ(f.positions()[1], j2);
  const double j1 = f.positions()[0];
  f.update(0.02, {-1.0, 2.0});  // a bag that looped: stamp went backwards
  EXPECT_DOUBLE_EQ(f.positions()[0], j1);
  f.update(0.07, {-1.0, 2.0});  // and moves on from the new stamp
  EXPECT_NEAR(f.positions()[0], j1 - 0.1, 1e-12);
}

TEST(RetargetFilter, SmoothingApproachesTheTargetExponentially) {
  JointCommandFilter f(twoJoints(), {0.1, 0.1, 1.0});
  f.update(0.0, {kNaN, kNaN});
  f.update(0.01, {0.01, kNaN});  // small step: below the velocity limit
  EXPECT_NEAR(f.positions()[0], 0.01 * (1.0 - std::exp(-0.1)), 1e-12);
  for (int i = 2; i < 200; ++i) f.update(i * 0.01, {0.01, kNaN});
  EXPECT_NEAR(f.positions()[0], 0.01, 1e-9);
}

TEST(RetargetFilter, RandomTargetsStayWithinLimits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> target(-5.0, 5.0), dt(0.0, 0.2);
  JointCommandFilter f(twoJoints(), {0.05, 0.1, 0.8});
  double t = 0.0;
  std::vector<double> previous = f.positions();
  f.update(t, {kNaN, kNaN});
  for (int i = 0; i < 2000; ++i) {
    const double step = dt(rng);
    t += step;
    f.update(t, {target(rng), target(rng)});
    for (std::size_t j = 0; j < 2; ++j) {
      const JointLimit& lim = f.limits().joints()[j];
      ASSERT_TRUE(lim.contains(f.positions()[j]));
      ASSERT_LE(std::abs(f.positions()[j] - previous[j]), lim.velocity * 0.8 * std::min(step, 0.1) + 1e-12);
    }
    previous = f.positions();
  }
}

TEST(RetargetFilter, BadInputIsAnInputError) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  EXPECT_THROW(f.update(0.0, {1.0}), InputError);
  EXPECT_THROW(f.update(0.0, {std::numeric_limits<double>::infinity(), 0.0}), InputError);
  EXPECT_THROW(JointCommandFilter(twoJoints(), {-1.0, 0.1, 1.0}), ConfigError);
  EXPECT_THROW(JointCommandFilter(twoJoints(), {0.0, 0.1, 1.5}), ConfigError);
}

// The measured defect: 200 actions stamped 0.1 s apart arriving 7 ms apart (a backlog, a fast replay).
// Stamps alone allowed 0.1 s of motion per message, 14 times the URDF velocity on the wall clock.
TEST(RetargetFilter, BurstIsLimitedInWallTimeAndInStampTime) {
  JointCommandFilter f(twoJoints(), {0.08, 0.1, 1.0});
  const double stamp_step = 0.1, wall_step = 0.007, wall0 = 5000.0;
  f.update(0.0, wall0, {kNaN, kNaN});
  std::vector<double> previous = f.positions();
  double fastest = 0.0;
  for (int i = 1; i <= 200; ++i) {
    const double sign = i % 2 ? 1.0 : -1.0;  // targets jump from limit to limit: the limit always binds
    f.update(i * stamp_step, wall0 + i * wall_step, {sign * 5.0, sign > 0 ? 5.0 : -5.0});
    for (std::size_t j = 0; j < 2; ++j) {
      const double v = f.limits().joints()[j].velocity;
      const double moved = std::abs(f.positions()[j] - previous[j]);
      ASSERT_LE(moved / wall_step, v * (1.0 + 1e-9)) << "joint " << j << " action " << i;  // wall time
      ASSERT_LE(moved, v * std::min(stamp_step, 0.1) * (1.0 + 1e-9)) << "joint " << j;     // stamp time
      fastest = std::max(fastest, moved / wall_step / v);
    }
    previous = f.positions();
  }
  EXPECT_GT(fastest, 0.99);  // it did move at the limit, so the bound above was the one that held
}

// The other way round: stamps 7 ms apart arriving 0.1 s apart (a bag replayed slowly) are limited by the
// stamps.
TEST(RetargetFilter, DenseStampsAreLimitedInStampTime) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  f.update(0.0, 10.0, {kNaN, kNaN});
  f.update(0.007, 10.1, {1.0, 2.0});
  EXPECT_NEAR(f.positions()[0], 2.0 * 0.007, 1e-12);
  EXPECT_NEAR(f.positions()[1], 0.5 + 1.0 * 0.007, 1e-12);
  // A long wall gap counts as max_step_seconds at most, like a stamp gap.
  f.update(10.0, 60.0, {1.0, 2.0});
  EXPECT_NEAR(f.positions()[0], 2.0 * 0.107, 1e-12);
}

TEST(RetargetFilter, SameWallInstantMovesNothing) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  f.update(0.0, 1.0, {kNaN, kNaN});
  f.update(0.1, 1.0, {1.0, 2.0});  // a stamp step, but delivered in the same instant
  EXPECT_DOUBLE_EQ(f.positions()[0], 0.0);
  EXPECT_DOUBLE_EQ(f.positions()[1], 0.5);
  f.update(0.2, 0.9, {1.0, 2.0});  // a wall time that went backwards: nothing either
  EXPECT_DOUBLE_EQ(f.positions()[0], 0.0);
  f.update(0.3, 0.95, {1.0, 2.0});  // and moves on from it
  EXPECT_NEAR(f.positions()[0], 2.0 * 0.05, 1e-12);
}

TEST(RetargetFilter, BackwardsStampsMoveNothingWhateverTheWallTime) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  f.update(5.0, 1.0, {kNaN, kNaN});
  f.update(5.05, 1.05, {1.0, kNaN});
  const double j1 = f.positions()[0];
  EXPECT_NEAR(j1, 0.1, 1e-12);
  f.update(0.0, 1.1, {-1.0, 2.0});  // a bag that looped, arriving in real time
  EXPECT_DOUBLE_EQ(f.positions()[0], j1);
  EXPECT_DOUBLE_EQ(f.positions()[1], 0.5);
  f.update(0.03, 1.2, {-1.0, 2.0});  // stamps move on: limited by the 0.03 s stamp step
  EXPECT_NEAR(f.positions()[0], j1 - 2.0 * 0.03, 1e-12);
}

// Normal real-time input (stamps and a monotonic clock both 1/30 s apart) moves as with stamps alone.
TEST(RetargetFilter, RealTimeInputBehavesAsWithStampsAlone) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> target(-3.0, 3.0);
  JointCommandFilter stamps_only(twoJoints(), {0.08, 0.1, 1.0});
  JointCommandFilter with_wall(twoJoints(), {0.08, 0.1, 1.0});
  for (int i = 0; i < 300; ++i) {
    const std::vector<double> t = {target(rng), i % 7 ? target(rng) : kNaN};
    const double stamp = 40.0 + i / 30.0;
    stamps_only.update(stamp, t);
    with_wall.update(stamp, 812.25 + i / 30.0, t);  // another origin: only rounding differs
    for (std::size_t j = 0; j < 2; ++j) ASSERT_NEAR(with_wall.positions()[j], stamps_only.positions()[j], 1e-9);
  }
  // And no wall time (NaN) is stamp time only.
  JointCommandFilter nan_wall(twoJoints(), noSmoothing());
  nan_wall.update(0.0, kNaN, {kNaN, kNaN});
  nan_wall.update(0.05, kNaN, {1.0, 2.0});
  EXPECT_NEAR(nan_wall.positions()[0], 0.1, 1e-12);
}

// A republication between actions (retarget_node's hold timer) is a published message too: the next step
// counts its wall time from it, while its stamp is compared with the last action's.
TEST(RetargetFilter, RepublishingRestartsTheWallStep) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  f.update(100.0, 1.0, {kNaN, kNaN});
  f.notePublished(2.0);  // held, stamped "now", at wall 2.0
  f.update(100.1, 2.01, {1.0, kNaN});
  EXPECT_NEAR(f.positions()[0], 2.0 * 0.01, 1e-12);  // 10 ms since the republication, not 1.01 s
  EXPECT_THROW(f.notePublished(kNaN), InputError);
}

TEST(RetargetFilter, JointWithoutUrdfVelocityGetsTheDefault) {
  JointCommandFilter f(withUnlimitedJoint(), {0.0, 0.1, 0.5, 0.8});
  ASSERT_TRUE(std::isinf(f.limits().at("spin").velocity));  // the URDF's limits as given
  EXPECT_EQ(f.defaultVelocityJoints(), std::vector<std::string>{"spin"});
  const std::size_t spin = static_cast<std::size_t>(f.limits().indexOf("spin"));
  const std::size_t j1 = static_cast<std::size_t>(f.limits().indexOf("j1"));
  EXPECT_DOUBLE_EQ(f.velocityLimits()[spin], 0.8 * 0.5);  // velocity_scale applies to the default too
  EXPECT_DOUBLE_EQ(f.velocityLimits()[j1], 2.0 * 0.5);
  std::vector<double> targets(2);
  targets[spin] = 100.0;
  targets[j1] = kNaN;
  f.update(0.0, 0.0, targets);
  f.update(0.05, 0.05, targets);
  EXPECT_NEAR(f.positions()[spin], 0.4 * 0.05, 1e-12);
  // With every velocity given, nothing is defaulted.
  EXPECT_TRUE(JointCommandFilter(twoJoints(), noSmoothing()).defaultVelocityJoints().empty());
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity(), kNaN})
    EXPECT_THROW(JointCommandFilter(withUnlimitedJoint(), {0.0, 0.1, 1.0, bad}), ConfigError) << bad;
}

TEST(RetargetFilter, InfiniteWallTimeIsAnInputError) {
  JointCommandFilter f(twoJoints(), noSmoothing());
  EXPECT_THROW(f.update(0.0, std::numeric_limits<double>::infinity(), {0.0, 0.0}), InputError);
}
