// FacilitatorRetargeter: predicted pose, mapping onto the URDF, hold while lost, configuration errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/retarget/facilitator_retargeter.h"
#include "retarget_test_skeleton.h"

using namespace diffusion_facilitator;

namespace {

const std::string kRobotUrdf = std::string(DF_SOURCE_DIR) + "/urdf/facilitator_robot.urdf";
const std::string kRetargetYaml = std::string(DF_SOURCE_DIR) + "/config/retarget.yaml";

const std::vector<int> kJoints = {kNose, kNeck, kRShoulder, kRElbow, kRWrist, kLShoulder, kLElbow, kLWrist};

RetargetInput inputFrom(const Body25Pose& pose, double stamp, int steps = 1) {
  RetargetInput in;
  in.stamp = stamp;
  in.image_width = 1920;
  in.image_height = 960;
  in.joints = kJoints;
  for (int j : kJoints) in.current.push_back(pose[j]);
  in.dx = Eigen::MatrixXf::Zero(steps, static_cast<int>(kJoints.size()));
  in.dy = Eigen::MatrixXf::Zero(steps, static_cast<int>(kJoints.size()));
  return in;
}

FacilitatorRetargeter makeRetargeter(RetargetConfig config = RetargetConfig::fromConfig(ConfigNode::loadFile(kRetargetYaml))) {
  return FacilitatorRetargeter(config, RobotJointLimits::fromUrdfFile(kRobotUrdf));
}

double position(const FacilitatorRetargeter& r, const std::string& joint) {
  return r.positions()[static_cast<std::size_t>(r.limits().indexOf(joint))];
}

}  // namespace

TEST(RetargetRetargeter, PackageConfigMatchesTheDefaults) {
  const RetargetConfig file = RetargetConfig::fromConfig(ConfigNode::loadFile(kRetargetYaml));
  const RetargetConfig defaults = RetargetConfig::defaults();
  EXPECT_EQ(file.lookahead_steps, defaults.lookahead_steps);
  EXPECT_DOUBLE_EQ(file.smoothing_time_constant, defaults.smoothing_time_constant);
  EXPECT_DOUBLE_EQ(file.geometry.upper_arm_ratio, defaults.geometry.upper_arm_ratio);
  for (int i = 0; i < kMappedQuantityCount; ++i) EXPECT_EQ(file.mappings[i].robot_joint, defaults.mappings[i].robot_joint);
}

TEST(RetargetRetargeter, PredictedPoseAddsTheLookaheadDeltas) {
  RetargetConfig config = RetargetConfig::defaults();
  config.lookahead_steps = 2;
  FacilitatorRetargeter r = makeRetargeter(config);
  RetargetInput in = inputFrom(test::restingSkeleton(), 0.0, 3);
  in.dx.col(4).setConstant(1.0);  // RWrist column: +1 px per step
  in.dy.col(4).setConstant(-2.0);
  const Body25Pose p = r.predictedPose(in);
  EXPECT_DOUBLE_EQ(p[kRWrist].x, 910.0 + 2.0);  // two of the three steps
  EXPECT_DOUBLE_EQ(p[kRWrist].y, 625.0 - 4.0);
  EXPECT_FALSE(p[kMidHip].valid());
}

TEST(RetargetRetargeter, RaisedArmDrivesTheRobotArmWithinLimits) {
  FacilitatorRetargeter r = makeRetargeter();
  Body25Pose pose = test::restingSkeleton();
  pose[kRElbow] = {910.0 - 75.0, 480.0, 0.9};  // right arm out sideways: roll pi/2 (limit 1.6)
  pose[kRWrist] = {910.0 - 145.0, 480.0, 0.9};
  double t = 0.0;
  for (int i = 0; i < 90; ++i, t += 1.0 / 30) r.update(inputFrom(pose, t));
  EXPECT_NEAR(position(r, "right_shoulder_roll"), M_PI / 2, 1e-3);
  EXPECT_NEAR(position(r, "left_shoulder_roll"), 0.0, 1e-9);
  EXPECT_NEAR(position(r, "head_pan"), 0.0, 1e-9);
  // An arm straight up reads as a forward raise of pi, beyond the 2.6 rad limit: clamped.
  pose[kRElbow] = {910.0, 480.0 - 75.0, 0.9};
  pose[kRWrist] = {910.0, 480.0 - 145.0, 0.9};
  for (int i = 0; i < 90; ++i, t += 1.0 / 30) r.update(inputFrom(pose, t));
  EXPECT_NEAR(position(r, "right_shoulder_pitch"), 2.6, 1e-6);
  EXPECT_LE(position(r, "right_shoulder_pitch"), 2.6);
}

TEST(RetargetRetargeter, HoldsTheLastPoseWhileTheFacilitatorIsLost) {
  FacilitatorRetargeter r = makeRetargeter();
  Body25Pose pose = test::restingSkeleton();
  pose[kLElbow] = {1010.0 + 53.0, 480.0 + 53.0, 0.9};  // left arm 45 degrees out
  double t = 0.0;
  for (int i = 0; i < 60; ++i, t += 1.0 / 30) r.update(inputFrom(pose, t));
  const std::vector<double> before = r.positions();
  RetargetInput lost = inputFrom(Body25Pose{}, t);  // every keypoint missing
  const RetargetOutput out = r.update(lost);
  EXPECT_FALSE(out.facilitator_seen);
  EXPECT_EQ(out.positions, before);
  EXPECT_EQ(r.hold(t + 1.0).positions, before);
  // Back in view: moves again.
  pose[kLElbow] = {1010.0, 480.0 + 75.0, 0.9};
  const RetargetOutput back = r.update(inputFrom(pose, t + 1.1));
  EXPECT_TRUE(back.facilitator_seen);
  EXPECT_LT(position(r, "left_shoulder_roll"), before[static_cast<std::size_t>(r.limits().indexOf("left_shoulder_roll"))]);
}

TEST(RetargetRetargeter, RandomSkeletonsStayWithinUrdfLimits) {
  FacilitatorRetargeter r = makeRetargeter();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-120.0, 120.0), conf(0.0, 1.0);
  double t = 0.0;
  for (int i = 0; i < 1000; ++i, t += 1.0 / 30) {
    Body25Pose p = test::restingSkeleton();
    for (Keypoint& k : p) {
      if (!k.valid()) continue;
      k.x += jitter(rng);
      k.y += jitter(rng);
      k.confidence = conf(rng);
    }
    const RetargetOutput out = r.update(inputFrom(p, t));
    for (std::size_t j = 0; j < out.positions.size(); ++j)
      ASSERT_TRUE(r.limits().joints()[j].contains(out.positions[j])) << r.limits().joints()[j].name;
  }
}

TEST(RetargetRetargeter, InconsistentActionsAreInputErrorsAndChangeNothing) {
  FacilitatorRetargeter r = makeRetargeter();
  const std::vector<double> before = r.positions();
  RetargetInput in = inputFrom(test::restingSkeleton(), 0.0);
  in.current.pop_back();
  EXPECT_THROW(r.update(in), InputError);
  in = inputFrom(test::restingSkeleton(), 0.0);
  in.dx = Eigen::MatrixXf::Zero(1, 3);
  EXPECT_THROW(r.update(in), InputError);
  in = inputFrom(test::restingSkeleton(), 0.0);
  in.dy(0, 2) = NAN;
  EXPECT_THROW(r.update(in), InputError);
  in = inputFrom(test::restingSkeleton(), 0.0);
  in.image_width = 0;
  EXPECT_THROW(r.update(in), InputError);
  in = inputFrom(test::restingSkeleton(), 0.0);
  in.joints[0] = 25;
  EXPECT_THROW(r.update(in), InputError);
  EXPECT_EQ(r.positions(), before);
}

TEST(RetargetRetargeter, ConfigurationErrorsNameTheKey) {
  EXPECT_THROW(RetargetConfig::fromConfig(ConfigNode::fromString("retarget: {lookahed_steps: 1}")), ConfigError);
  EXPECT_THROW(RetargetConfig::fromConfig(ConfigNode::fromString("retarget: {smoothing_time_constant: -1}")), ConfigError);
  EXPECT_THROW(RetargetConfig::fromConfig(ConfigNode::fromString("retarget: {joints: {head_yaw: {}}}")), ConfigError);
  const RetargetConfig bad_joint =
      RetargetConfig::fromConfig(ConfigNode::fromString("retarget: {joints: {head_pan: {robot_joint: neck_yaw}}}"));
  try {
    makeRetargeter(bad_joint);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("retarget.joints.head_pan.robot_joint"), std::string::npos) << e.what();
  }
  // A disabled mapping may name nothing and drives nothing.
  const RetargetConfig disabled = RetargetConfig::fromConfig(
      ConfigNode::fromString("retarget: {joints: {head_pan: {robot_joint: '', enabled: false}}}"));
  FacilitatorRetargeter r = makeRetargeter(disabled);
  Body25Pose p = test::restingSkeleton();
  p[kNose].x += 20.0;
  for (int i = 0; i < 30; ++i) r.update(inputFrom(p, i / 30.0));
  EXPECT_DOUBLE_EQ(position(r, "head_pan"), 0.0);
}
