// FacilitatorRetargeter: predicted pose, mapping onto the URDF, hold while lost, configuration errors, the
// velocity limit in wall-clock and stamp time.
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

FacilitatorRetargeter makeRetargeter(
    RetargetConfig config = RetargetConfig::fromConfig(ConfigNode::loadFile(kRetargetYaml))) {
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
  EXPECT_DOUBLE_EQ(file.default_velocity, defaults.default_velocity);
  for (int i = 0; i < kMappedQuantityCount; ++i)
    EXPECT_EQ(file.mappings[i].robot_joint, defaults.mappings[i].robot_joint);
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
  EXPECT_LT(position(r, "left_shoulder_roll"),
            before[static_cast<std::size_t>(r.limits().indexOf("left_shoulder_roll"))]);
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
  in = inputFrom(test::restingSkeleton(), 0.0);
  in.wall_time = INFINITY;
  EXPECT_THROW(r.update(in), InputError);
  EXPECT_EQ(r.positions(), before);
}

TEST(RetargetRetargeter, ConfigurationErrorsNameTheKey) {
  EXPECT_THROW(RetargetConfig::fromConfig(ConfigNode::fromString("retarget: {lookahed_steps: 1}")), ConfigError);
  EXPECT_THROW(RetargetConfig::fromConfig(ConfigNode::fromString("retarget: {smoothing_time_constant: -1}")),
               ConfigError);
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

// The measured defect: 200 actions stamped 0.1 s apart arriving within 1.4 s (7 ms apart) drove
// right_elbow at 20.7 rad/s against its 3.0. Here the facilitator's right arm flips between hanging and
// bent at every action, so every joint it drives is pushed to its limit.
TEST(RetargetRetargeter, BurstOfActionsStaysWithinUrdfVelocityInWallAndStampTime) {
  FacilitatorRetargeter r = makeRetargeter();
  const double velocity_scale = RetargetConfig::fromConfig(ConfigNode::loadFile(kRetargetYaml)).velocity_scale;
  Body25Pose hanging = test::restingSkeleton(), bent = hanging;
  bent[kRWrist] = {910.0 - 70.0, 480.0 + 75.0, 0.9};  // forearm sideways: elbow flexed pi/2
  const double stamp_step = 0.1, wall_step = 0.007;
  RetargetInput in = inputFrom(hanging, 0.0);
  in.wall_time = 321.0;
  r.update(in);
  std::vector<double> previous = r.positions();
  double elbow_speed = 0.0;
  const std::size_t elbow = static_cast<std::size_t>(r.limits().indexOf("right_elbow"));
  for (int i = 1; i <= 200; ++i) {
    in = inputFrom(i % 2 ? bent : hanging, i * stamp_step);
    in.wall_time = 321.0 + i * wall_step;
    const RetargetOutput out = r.update(in);
    for (std::size_t j = 0; j < out.positions.size(); ++j) {
      const JointLimit& lim = r.limits().joints()[j];
      const double moved = std::abs(out.positions[j] - previous[j]);
      ASSERT_LE(moved / wall_step, lim.velocity * velocity_scale * (1.0 + 1e-6)) << lim.name << " action " << i;
      ASSERT_LE(moved / stamp_step, lim.velocity * velocity_scale * (1.0 + 1e-6)) << lim.name << " action " << i;
      ASSERT_TRUE(lim.contains(out.positions[j])) << lim.name;
    }
    elbow_speed = std::max(elbow_speed, std::abs(out.positions[elbow] - previous[elbow]) / wall_step);
    previous = out.positions;
  }
  // It did run at the limit: the wall-clock bound is what held it (stamps alone allow 14 times more).
  EXPECT_GT(elbow_speed, 0.99 * r.limits().at("right_elbow").velocity * velocity_scale);
}

// Normal real-time input, stamps and wall time both 1/30 s apart: the same motion as without wall time.
TEST(RetargetRetargeter, RealTimeActionsMoveAsWithStampsAlone) {
  FacilitatorRetargeter stamps_only = makeRetargeter(), with_wall = makeRetargeter();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-60.0, 60.0);
  for (int i = 0; i < 300; ++i) {
    Body25Pose p = test::restingSkeleton();
    for (Keypoint& k : p)
      if (k.valid()) k.x += jitter(rng), k.y += jitter(rng);
    RetargetInput in = inputFrom(p, 20.0 + i / 30.0);
    stamps_only.update(in);
    in.wall_time = 7000.5 + i / 30.0;
    with_wall.update(in);
    for (std::size_t j = 0; j < with_wall.positions().size(); ++j)
      ASSERT_NEAR(with_wall.positions()[j], stamps_only.positions()[j], 1e-9) << j << " at " << i;
  }
}

// A URDF joint without a velocity limit moves at default_velocity (times velocity_scale) and is reported.
TEST(RetargetRetargeter, JointWithoutUrdfVelocityUsesDefaultVelocity) {
  const std::string urdf =
      "<robot name='small'><link name='base'/><link name='neck'/><link name='head'/>"
      "<joint name='head_pan' type='continuous'><parent link='base'/><child link='neck'/></joint>"
      "<joint name='head_tilt' type='revolute'><parent link='neck'/><child link='head'/>"
      "<limit lower='-0.5' upper='0.7' effort='5' velocity='2.0'/></joint></robot>";
  const RetargetConfig config =
      RetargetConfig::fromConfig(ConfigNode::fromString("retarget:\n"
                                                        "  default_velocity: 0.5\n"
                                                        "  velocity_scale: 0.8\n"
                                                        "  joints:\n"
                                                        "    right_shoulder_pitch: {enabled: false}\n"
                                                        "    right_shoulder_roll: {enabled: false}\n"
                                                        "    right_elbow: {enabled: false}\n"
                                                        "    left_shoulder_pitch: {enabled: false}\n"
                                                        "    left_shoulder_roll: {enabled: false}\n"
                                                        "    left_elbow: {enabled: false}\n"));
  EXPECT_DOUBLE_EQ(config.default_velocity, 0.5);
  FacilitatorRetargeter r(config, RobotJointLimits::fromUrdfString(urdf));
  EXPECT_EQ(r.defaultVelocityJoints(), std::vector<std::string>{"head_pan"});
  Body25Pose p = test::restingSkeleton();
  p[kNose].x += 20.0;  // head turned well away: far from the start at 0
  double previous = position(r, "head_pan"), fastest = 0.0;
  for (int i = 0; i < 30; ++i) {
    RetargetInput in = inputFrom(p, i / 30.0);
    in.wall_time = 50.0 + i / 30.0;
    r.update(in);
    const double speed = std::abs(position(r, "head_pan") - previous) * 30.0;
    ASSERT_LE(speed, 0.5 * 0.8 * (1.0 + 1e-6)) << i;
    fastest = std::max(fastest, speed);
    previous = position(r, "head_pan");
  }
  EXPECT_GT(fastest, 0.99 * 0.5 * 0.8);
  // The package robot gives every velocity.
  EXPECT_TRUE(makeRetargeter().defaultVelocityJoints().empty());
  for (const char* bad : {"0", "-1", "1000", "fast"})
    EXPECT_THROW(
        RetargetConfig::fromConfig(ConfigNode::fromString(std::string("retarget: {default_velocity: ") + bad + "}")),
        ConfigError)
        << bad;
}
