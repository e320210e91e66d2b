// JointCommandFilter: every output within the position limits, every step within the velocity limit.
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
