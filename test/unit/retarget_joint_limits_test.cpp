// Joint limits from the URDF: the package's robot, and the cases urdfdom can hand us.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/retarget/joint_limits.h"

using namespace diffusion_facilitator;

namespace {

const std::string kRobotUrdf = std::string(DF_SOURCE_DIR) + "/urdf/facilitator_robot.urdf";

std::string urdfWithJoint(const std::string& joint_xml) {
  return "<robot name='r'><link name='a'/><link name='b'/>" + joint_xml + "</robot>";
}

}  // namespace

TEST(RetargetJointLimits, PackageRobotPassesCheckUrdf) {
  const std::string cmd = "check_urdf '" + kRobotUrdf + "' > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(RetargetJointLimits, PackageRobotHasTheEightMovableJoints) {
  const RobotJointLimits limits = RobotJointLimits::fromUrdfFile(kRobotUrdf);
  EXPECT_EQ(limits.robotName(), "facilitator_robot");
  const std::vector<std::string> expected = {
      "head_pan",           "head_tilt",   "left_elbow",           "left_shoulder_pitch",
      "left_shoulder_roll", "right_elbow", "right_shoulder_pitch", "right_shoulder_roll"};
  EXPECT_EQ(limits.jointNames(), expected);  // fixed joints left out, sorted by name
  const JointLimit& pan = limits.at("head_pan");
  EXPECT_DOUBLE_EQ(pan.lower, -1.4);
  EXPECT_DOUBLE_EQ(pan.upper, 1.4);
  EXPECT_DOUBLE_EQ(pan.velocity, 2.0);
  EXPECT_FALSE(pan.continuous);
  EXPECT_DOUBLE_EQ(limits.at("right_elbow").lower, 0.0);
  EXPECT_DOUBLE_EQ(limits.at("right_elbow").upper, 2.3);
  EXPECT_EQ(limits.indexOf("torso_fixed"), -1);
}

TEST(RetargetJointLimits, UnknownJointNamesTheMovableOnes) {
  const RobotJointLimits limits = RobotJointLimits::fromUrdfFile(kRobotUrdf);
  try {
    limits.at("neck_roll");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("neck_roll"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("head_tilt"), std::string::npos);
  }
}

TEST(RetargetJointLimits, ContinuousJointHasNoPositionLimit) {
  const auto limits = RobotJointLimits::fromUrdfString(
      urdfWithJoint("<joint name='spin' type='continuous'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
                    "<limit effort='1' velocity='3'/></joint>"));
  ASSERT_EQ(limits.joints().size(), 1u);
  const JointLimit& j = limits.joints()[0];
  EXPECT_TRUE(j.continuous);
  EXPECT_DOUBLE_EQ(j.clamp(100.0), 100.0);
  EXPECT_TRUE(j.contains(-100.0));
  EXPECT_DOUBLE_EQ(j.velocity, 3.0);
}

TEST(RetargetJointLimits, MissingVelocityMeansUnlimited) {
  const auto limits = RobotJointLimits::fromUrdfString(
      urdfWithJoint("<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
                    "<limit lower='-1' upper='1' effort='1' velocity='0'/></joint>"));
  EXPECT_TRUE(std::isinf(limits.joints()[0].velocity));
  EXPECT_DOUBLE_EQ(limits.joints()[0].clamp(5.0), 1.0);
  EXPECT_DOUBLE_EQ(limits.joints()[0].clamp(-5.0), -1.0);
  EXPECT_FALSE(limits.joints()[0].contains(1.01));
  EXPECT_TRUE(limits.joints()[0].contains(1.01, 0.02));
  EXPECT_FALSE(limits.joints()[0].contains(std::nan("")));
}

TEST(RetargetJointLimits, BadDescriptionsAreFormatErrors) {
  EXPECT_THROW(RobotJointLimits::fromUrdfString(""), FormatError);
  EXPECT_THROW(RobotJointLimits::fromUrdfString("<robot name='r'><link"), FormatError);
  EXPECT_THROW(RobotJointLimits::fromUrdfString(
                   urdfWithJoint("<joint name='f' type='floating'><parent link='a'/><child link='b'/></joint>")),
               FormatError);
  EXPECT_THROW(RobotJointLimits::fromUrdfFile("/nonexistent/robot.urdf"), FormatError);
}
