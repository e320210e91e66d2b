// The closed loop without a network: the rest pose from a facilitator's frames, the generated skeleton's
// bounds (bones, the pull toward rest, the root, the seam), and the rollout's composition of the
// observation (the robot's own detection dropped, the generated facilitator added) with a scripted policy.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/policy/chunk_combination.h"
#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"
#include "diffusion_facilitator/core/policy/generated_skeleton.h"
#include "diffusion_facilitator/core/policy/rest_pose.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

using namespace diffusion_facilitator;

namespace {

constexpr int kW = 960, kH = 480;
const EquirectGeometry kFrame(kW, kH);
constexpr double kPxPerRad = kW / (2.0 * M_PI);

// A seated upper body around column cx (wrapped), neck at row 250.
Body25Pose bodyAt(double cx, double wrist_dy = 0.0) {
  Body25Pose p{};
  auto set = [&](int j, double dx, double dy) {
    p[static_cast<std::size_t>(j)] = {kFrame.wrapX(cx + dx), 250.0 + dy, 0.8};
  };
  set(kNose, 0, -30);
  set(kNeck, 0, 0);
  set(kRShoulder, -15, 0);
  set(kLShoulder, 15, 0);
  set(kRElbow, -20, 20);
  set(kLElbow, 20, 20);
  set(kRWrist, -22, 40 + wrist_dy);
  set(kLWrist, 22, 40);
  set(kREye, -5, -34);
  set(kLEye, 5, -34);
  set(kREar, -10, -32);
  set(kLEar, 10, -32);
  set(kMidHip, 0, 50);
  return p;
}

double columnOf(double azimuth) { return kFrame.sphericalToPixel({azimuth, 0.0}).x(); }

double length(const Body25Pose& p, int a, int b) {
  const Eigen::Vector2d d = kFrame.seamAwareDifference({p[a].x, p[a].y}, {p[b].x, p[b].y});
  return d.norm();
}

RestPose restAt(double seat_azimuth) {
  std::vector<Body25Pose> poses;
  for (int i = 0; i < 20; ++i) poses.push_back(bodyAt(columnOf(seat_azimuth), (i % 5) - 2.0));
  return estimateRestPose(poses, kFrame, 0.05);
}

// The same without the reach bound, to see the other bounds alone.
RestPose unboundedRestAt(double seat_azimuth) {
  RestPose rest = restAt(seat_azimuth);
  rest.reach.fill(std::numeric_limits<double>::infinity());
  return rest;
}

// A policy that moves the right wrist right by `speed` pixels per step and remembers what it saw.
class ScriptedPolicy : public FacilitatorPolicy {
 public:
  explicit ScriptedPolicy(Conditioning conditioning, float speed = 1.0f) : speed_(speed) {
    spec_.conditioning = conditioning;
    spec_.horizon = 6;
    spec_.execute_steps = 3;
    spec_.frame_width = kW;
    spec_.frame_height = kH;
  }
  const ObservationSpec& spec() const override { return spec_; }
  PolicyPrediction predict(const PolicyObservation& o) override {
    seen.push_back(o.current().people);
    PolicyPrediction p = zeroPrediction(spec_.joints, spec_.horizon);
    for (std::size_t c = 0; c < spec_.joints.size(); ++c)
      if (spec_.joints[c] == kRWrist)
        for (int s = 0; s < spec_.horizon; ++s)
          p.dx(s, static_cast<Eigen::Index>(c)) = speed_ * static_cast<float>(s + 1);
    return p;
  }
  std::string name() const override { return "scripted"; }
  std::vector<PeopleFrame> seen;

 private:
  ObservationSpec spec_;
  float speed_;
};

PeopleFrame cameraFrame(std::int64_t index, std::vector<Person> people) {
  PeopleFrame f;
  f.frame_index = index;
  f.image_width = kW;
  f.image_height = kH;
  f.people = std::move(people);
  return f;
}

Person person(int id, Role role, double azimuth) {
  Person p;
  p.id = id;
  p.role = role;
  p.keypoints = bodyAt(columnOf(azimuth));
  return p;
}

}  // namespace

TEST(RestPose, EstimatedRelativeToTheSeatAndAcrossTheSeam) {
  for (double seat : {0.0, 0.4, M_PI - 0.01}) {  // the last: the body straddles the seam
    const RestPose rest = restAt(seat);
    EXPECT_EQ(rest.frames, 20);
    EXPECT_NEAR(rest.azimuth[kNeck], 0.0, 1e-9) << seat;
    EXPECT_NEAR(rest.azimuth[kRWrist], -22.0 / kPxPerRad, 1e-3) << seat;
    EXPECT_NEAR(rest.azimuth[kLWrist], 22.0 / kPxPerRad, 1e-3) << seat;
    EXPECT_NEAR(rest.elevation[kNeck], kFrame.pixelToSpherical(0, 250).elevation, 1e-9);
    EXPECT_FALSE(rest.has(kRKnee));
    // The wrist moved 2 px either way of its median (rows -2..2): its reach; the still neck gets the floor.
    EXPECT_NEAR(rest.reach[kRWrist], 2.0 / kPxPerRad, 1e-3) << seat;
    EXPECT_NEAR(rest.reach[kNeck], 1e-3, 1e-9) << seat;
    // Back to pixels at another seat: the same body, moved.
    const Body25Pose at = rest.toPixels(kFrame, 1.0);
    EXPECT_NEAR(at[kNeck].x, columnOf(1.0), 1e-6);
    EXPECT_NEAR(length(at, kRElbow, kRWrist), std::hypot(2.0, 20.0), 0.5);
  }
}

TEST(RestPose, JointsSeenInFewerThanHalfTheFramesAreLeftOut) {
  std::vector<Body25Pose> poses;
  for (int i = 0; i < 10; ++i) {
    Body25Pose p = bodyAt(480);
    if (i < 6) p[kLEar].confidence = 0.0;
    poses.push_back(p);
  }
  const RestPose rest = estimateRestPose(poses, kFrame, 0.05);
  EXPECT_FALSE(rest.has(kLEar));
  EXPECT_TRUE(rest.has(kREar));
  EXPECT_THROW(estimateRestPose({Body25Pose{}}, kFrame, 0.05), InputError);
}

TEST(RestPose, YamlRoundTripAndBadRecords) {
  const RestPose rest = restAt(0.3);
  const RestPose back = RestPose::fromYaml(YAML::Load(YAML::Dump(rest.toYaml())), "test");
  for (int j = 0; j < 25; ++j) {
    EXPECT_EQ(back.has(j), rest.has(j));
    EXPECT_NEAR(back.azimuth[j], rest.azimuth[j], 1e-12);
    EXPECT_NEAR(back.elevation[j], rest.elevation[j], 1e-12);
    EXPECT_NEAR(back.reach[j], rest.reach[j], 1e-12);
  }
  EXPECT_NO_THROW(RestPose::fromYaml(YAML::Load("joints: {Neck: [0, 0, 1, 0.1]}"), "test"));
  EXPECT_THROW(RestPose::fromYaml(YAML::Load("joints: {Elbow: [0, 0, 1, 0.1]}"), "test"), FormatError);
  EXPECT_THROW(RestPose::fromYaml(YAML::Load("joints: {Neck: [0, .nan, 1, 0.1]}"), "test"), FormatError);
  EXPECT_THROW(RestPose::fromYaml(YAML::Load("joints: {Neck: [0, 0, 1, 0]}"), "test"), FormatError);
  EXPECT_THROW(RestPose::fromYaml(YAML::Load("joints: {Neck: [0, 0, 1]}"), "test"), FormatError);
  EXPECT_THROW(RestPose::fromYaml(YAML::Load("joints: {}"), "test"), FormatError);
  EXPECT_THROW(RestPose::fromYaml(YAML::Node(), "test"), FormatError);
}

TEST(GeneratedSkeleton, StartsAtRestAndMovesThePredictedJoint) {
  GeneratedSkeleton s(unboundedRestAt(0.0), kFrame, 0.0, 30.0, SkeletonBounds{0.0, 0.1, 0.5, 1.2});
  const Body25Pose rest = s.pose();
  EXPECT_NEAR(rest[kNeck].x, columnOf(0.0), 1e-6);
  EXPECT_NEAR(rest[kNeck].confidence, 0.8, 1e-12);
  s.step({kRWrist}, Eigen::VectorXf::Constant(1, 3.0f), Eigen::VectorXf::Constant(1, -2.0f));
  EXPECT_NEAR(s.pose()[kRWrist].x, rest[kRWrist].x + 3.0, 1e-4);
  EXPECT_NEAR(s.pose()[kRWrist].y, rest[kRWrist].y - 2.0, 1e-4);
  EXPECT_NEAR(s.pose()[kLWrist].x, rest[kLWrist].x, 1e-9);
  // Undriven joints follow their parent: moving the neck carries the hips.
  s.step({kNeck}, Eigen::VectorXf::Constant(1, 4.0f), Eigen::VectorXf::Zero(1));
  EXPECT_NEAR(s.pose()[kMidHip].x, rest[kMidHip].x + 4.0, 1e-4);
  s.reset();
  EXPECT_NEAR(s.pose()[kRWrist].x, rest[kRWrist].x, 1e-9);
}

TEST(GeneratedSkeleton, BonesKeepTheirLengthAndTheRootStaysNearRest) {
  GeneratedSkeleton s(unboundedRestAt(0.0), kFrame, 0.0, 30.0, SkeletonBounds{0.0, 0.1, 0.5, 1.2});
  const Body25Pose rest = s.pose();
  const double forearm = length(rest, kRElbow, kRWrist);
  for (int i = 0; i < 50; ++i) s.step({kRWrist}, Eigen::VectorXf::Constant(1, -10.0f), Eigen::VectorXf::Zero(1));
  EXPECT_LE(length(s.pose(), kRElbow, kRWrist), 1.2 * forearm + 1e-6);
  EXPECT_GT(s.pose()[kRWrist].x, rest[kRWrist].x - 1.2 * forearm - 1.0);  // the arm did not leave the body
  for (int i = 0; i < 50; ++i) s.step({kRWrist}, Eigen::VectorXf::Constant(1, 10.0f), Eigen::VectorXf::Zero(1));
  EXPECT_GE(length(s.pose(), kRElbow, kRWrist), 0.5 * forearm - 1e-6);
  // The neck is held within max_root_offset (0.1 rad), and its subtree moves with it.
  for (int i = 0; i < 100; ++i) s.step({kNeck}, Eigen::VectorXf::Constant(1, 5.0f), Eigen::VectorXf::Zero(1));
  EXPECT_NEAR(s.pose()[kNeck].x - rest[kNeck].x, 0.1 * kPxPerRad, 1e-3);
  EXPECT_NEAR(length(s.pose(), kNeck, kRShoulder), length(rest, kNeck, kRShoulder), 1e-3);
}

TEST(GeneratedSkeleton, EveryJointStaysWithinItsReach) {
  RestPose rest = restAt(0.0);
  for (double& r : rest.reach) r = 30.0 / kPxPerRad;  // 30 px for every joint
  GeneratedSkeleton s(rest, kFrame, 0.0, 30.0, SkeletonBounds{0.0, 0.5, 0.5, 1.2});
  const Body25Pose at_rest = s.pose();
  for (int i = 0; i < 40; ++i)
    s.step({kRElbow}, Eigen::VectorXf::Constant(1, 0.0f), Eigen::VectorXf::Constant(1, -5.0f));
  // Held at its reach (the bone bound, passing the shoulder on the way up, moved it sideways a little).
  const double moved = std::hypot(s.pose()[kRElbow].x - at_rest[kRElbow].x, s.pose()[kRElbow].y - at_rest[kRElbow].y);
  EXPECT_NEAR(moved, 30.0, 1e-3);
  EXPECT_NEAR(at_rest[kRElbow].y - s.pose()[kRElbow].y, 30.0, 0.1);
}

TEST(GeneratedSkeleton, PullsBackTowardRest) {
  GeneratedSkeleton s(unboundedRestAt(0.0), kFrame, 0.0, 30.0, SkeletonBounds{1.0, 0.1, 0.5, 1.2});
  const Body25Pose rest = s.pose();
  s.step({kRWrist}, Eigen::VectorXf::Zero(1), Eigen::VectorXf::Constant(1, -10.0f));
  const double raised = rest[kRWrist].y - s.pose()[kRWrist].y;
  EXPECT_NEAR(raised, 10.0 * std::exp(-1.0 / 30.0), 1e-3);
  for (int i = 0; i < 30; ++i) s.step({kRWrist}, Eigen::VectorXf::Zero(1), Eigen::VectorXf::Zero(1));  // 1 s = tau
  EXPECT_NEAR(rest[kRWrist].y - s.pose()[kRWrist].y, raised * std::exp(-1.0), 1e-3);
}

TEST(GeneratedSkeleton, WholeAcrossTheSeamAndUnchangedByBadSteps) {
  GeneratedSkeleton s(unboundedRestAt(M_PI - 0.01), kFrame, M_PI - 0.01, 30.0, SkeletonBounds{});
  const Body25Pose rest = s.pose();
  EXPECT_GT(rest[kLWrist].x, 0.0);
  EXPECT_LT(rest[kLWrist].x, 40.0);  // wrapped to the left edge
  EXPECT_GT(rest[kRWrist].x, kW - 40.0);
  EXPECT_NEAR(length(rest, kRShoulder, kLShoulder), 30.0, 1e-6);
  for (int i = 0; i < 10; ++i) s.step({kLWrist}, Eigen::VectorXf::Constant(1, 1.0f), Eigen::VectorXf::Zero(1));
  EXPECT_NEAR(length(s.pose(), kLElbow, kLWrist), length(rest, kLElbow, kLWrist), 12.0);
  const Body25Pose before = s.pose();
  EXPECT_THROW(s.step({kLWrist}, Eigen::VectorXf::Constant(1, NAN), Eigen::VectorXf::Zero(1)), InputError);
  EXPECT_THROW(s.step({kLWrist, kRWrist}, Eigen::VectorXf::Zero(1), Eigen::VectorXf::Zero(1)), InputError);
  EXPECT_THROW(s.step({40}, Eigen::VectorXf::Zero(1), Eigen::VectorXf::Zero(1)), InputError);
  EXPECT_DOUBLE_EQ(s.pose()[kLWrist].x, before[kLWrist].x);
  EXPECT_THROW(GeneratedSkeleton(RestPose{}, kFrame, 0.0, 30.0, SkeletonBounds{}), ConfigError);
  EXPECT_THROW(GeneratedSkeleton(restAt(0.0), kFrame, 0.0, 30.0, SkeletonBounds{1.0, 0.1, 1.5, 1.2}), ConfigError);
}

TEST(ClosedLoopRollout, ComposesTheObservationWithTheGeneratedFacilitator) {
  ScriptedPolicy policy(Conditioning::kKeypoints);
  ClosedLoopOptions options;
  options.seat_azimuth = 0.0;
  options.facilitator_id = 7;
  options.bounds.rest_pull_time_s = 0.0;  // no pull: the wrist moves exactly as scripted
  options.samples = 1;
  ClosedLoopRollout rollout(policy, unboundedRestAt(0.0), options);
  EXPECT_FALSE(rollout.facilitator().has_value());
  // The robot itself is seen at its seat (tagged facilitator by a tracker), a participant 60 degrees away
  // is also tagged facilitator by mistake, another sits across the seam.
  const PeopleFrame camera =
      cameraFrame(0, {person(3, Role::kFacilitator, 0.05), person(1, Role::kFacilitator, M_PI / 3),
                      person(2, Role::kParticipant, M_PI - 0.02)});
  const ClosedLoopStep first = rollout.step(camera);
  EXPECT_TRUE(first.decided);
  EXPECT_EQ(first.dropped, 1);
  ASSERT_EQ(first.observation.people.size(), 3u);
  const Person& generated = first.observation.people[0];
  EXPECT_EQ(generated.role, Role::kFacilitator);
  EXPECT_EQ(generated.id, 7);
  EXPECT_NEAR(generated.keypoints[kNeck].x, columnOf(0.0), 1e-6);
  EXPECT_EQ(first.observation.people[1].id, 1);
  EXPECT_EQ(first.observation.people[1].role, Role::kParticipant);  // one facilitator: the generated one
  EXPECT_EQ(first.observation.people[2].id, 2);
  ASSERT_EQ(policy.seen.size(), 1u);
  EXPECT_EQ(policy.seen[0].facilitator()->id, 7);
  EXPECT_EQ(first.facilitator.keypoints[kRWrist].x, generated.keypoints[kRWrist].x);
  EXPECT_EQ(first.remaining.steps(), 6);

  // Receding horizon: decisions at frames 0, 3, 6; the wrist moves 1 px per frame in between.
  const double wrist0 = generated.keypoints[kRWrist].x;
  int decisions = 1;
  for (int i = 1; i <= 6; ++i) {
    const ClosedLoopStep s = rollout.step(cameraFrame(i, {}));  // nobody else in view is a valid observation
    decisions += s.decided ? 1 : 0;
    EXPECT_EQ(s.decided, i % 3 == 0) << i;
    EXPECT_NEAR(s.facilitator.keypoints[kRWrist].x, wrist0 + i, 1e-3) << i;
    EXPECT_EQ(s.observation.people.size(), 1u);
    EXPECT_EQ(s.remaining.steps(), s.decided ? 6 : 6 - i % 3);
  }
  EXPECT_EQ(decisions, 3);
  // The policy's next observation holds the pose the loop generated.
  EXPECT_NEAR(policy.seen.back().facilitator()->keypoints[kRWrist].x, wrist0 + 6, 1e-3);
}

TEST(ClosedLoopRollout, FrameSizeChangesRestartAndBadInputIsRefused) {
  ScriptedPolicy policy(Conditioning::kPlotted, 2.0f);
  ClosedLoopOptions one;
  one.samples = 1;
  ClosedLoopRollout rollout(policy, restAt(0.0), one);
  for (int i = 0; i < 4; ++i) rollout.step(cameraFrame(i, {}));
  PeopleFrame unsized = cameraFrame(4, {});
  unsized.image_width = 0;
  EXPECT_THROW(rollout.step(unsized), InputError);
  // The policy was trained on 960x480; a 1920x960 camera gets the chunk in its own pixels, from rest.
  PeopleFrame big = cameraFrame(5, {});
  big.image_width = 2 * kW;
  big.image_height = 2 * kH;
  const ClosedLoopStep s = rollout.step(big);
  EXPECT_TRUE(s.decided);
  EXPECT_FLOAT_EQ(s.remaining.dx(0, 4), 4.0f);  // RWrist column, 2 px per step at 960 wide
  EXPECT_NEAR(s.facilitator.keypoints[kNeck].x, EquirectGeometry(2 * kW, 2 * kH).sphericalToPixel({0.0, 0.0}).x(),
              1e-6);
}

TEST(ClosedLoopRollout, ExecutesTheMeanOfTheDecisionsSamples) {
  // Sample k of a decision moves the wrist by k + 1 px per step: three samples average to 2 px per step.
  class CountingPolicy : public ScriptedPolicy {
   public:
    CountingPolicy() : ScriptedPolicy(Conditioning::kKeypoints) {}
    std::vector<PolicyPrediction> predictSamples(const PolicyObservation& o, int count) override {
      std::vector<PolicyPrediction> out;
      for (int k = 0; k < count; ++k) {
        PolicyPrediction p = predict(o);
        p.dx *= static_cast<float>(k + 1);
        out.push_back(p);
      }
      return out;
    }
  } policy;
  ClosedLoopOptions three;
  three.samples = 3;
  ClosedLoopRollout rollout(policy, unboundedRestAt(0.0), three);
  const ClosedLoopStep s = rollout.step(cameraFrame(0, {}));
  EXPECT_FLOAT_EQ(s.remaining.dx(0, 4), 2.0f);  // RWrist column
  EXPECT_FLOAT_EQ(s.remaining.dx(5, 4), 12.0f);
  EXPECT_EQ(policy.seen.size(), 3u);  // one batch of three
}

// A chunk of two joints that moves the first by `speed` px per step in x.
PolicyPrediction movingChunk(float speed, int steps = 4) {
  PolicyPrediction p = zeroPrediction({kRWrist, kLWrist}, steps);
  for (int s = 0; s < steps; ++s) p.dx(s, 0) = speed * static_cast<float>(s + 1);
  return p;
}

TEST(ChunkCombination, MeanMedoidAndNearestToThePreviousPlan) {
  const std::vector<PolicyPrediction> samples = {movingChunk(1.0f), movingChunk(4.0f), movingChunk(-3.0f)};
  // The mean moves 2/3 px per step: smaller than two of the three samples.
  const PolicyPrediction mean = combineChunks(samples, ChunkCombination::kMean, nullptr);
  EXPECT_FLOAT_EQ(mean.dx(3, 0), 8.0f / 3.0f);
  // Without a plan: the sample nearest the mean (1 px per step), whole.
  EXPECT_FLOAT_EQ(combineChunks(samples, ChunkCombination::kCoherent, nullptr).dx(3, 0), 4.0f);
  // With a plan of 3.5 px per step over two rows: the 4 px sample, though the plan is shorter than the chunks.
  const PolicyPrediction plan = movingChunk(3.5f, 2);
  EXPECT_FLOAT_EQ(combineChunks(samples, ChunkCombination::kCoherent, &plan).dx(3, 0), 16.0f);
  const PolicyPrediction backwards = movingChunk(-2.0f, 3);
  EXPECT_FLOAT_EQ(combineChunks(samples, ChunkCombination::kCoherent, &backwards).dx(3, 0), -12.0f);
  // One sample is itself, whatever the combination; an empty plan is no plan.
  const PolicyPrediction empty_plan = movingChunk(1.0f, 0);
  EXPECT_FLOAT_EQ(combineChunks({samples[1]}, ChunkCombination::kMean, nullptr).dx(3, 0), 16.0f);
  EXPECT_FLOAT_EQ(combineChunks(samples, ChunkCombination::kCoherent, &empty_plan).dx(3, 0), 4.0f);
  EXPECT_DOUBLE_EQ(chunkDistance(samples[0], samples[1], 2), 9.0 + 36.0);

  EXPECT_THROW(combineChunks({}, ChunkCombination::kMean, nullptr), InputError);
  EXPECT_THROW(combineChunks({movingChunk(1.0f), movingChunk(1.0f, 5)}, ChunkCombination::kMean, nullptr), InputError);
  PolicyPrediction other_joints = movingChunk(1.0f, 2);
  other_joints.joints = {kRElbow, kLWrist};
  EXPECT_THROW(combineChunks(samples, ChunkCombination::kCoherent, &other_joints), InputError);
}

TEST(ClosedLoopRollout, CoherentCombinationKeepsExecutingOneSamplesMotion) {
  // Each decision draws samples moving the wrist 0.5, 1 and 3 px per step, in an order that rotates from
  // one decision to the next. Coherent executes one sample whole: the medoid (1 px, nearest to the mean of
  // 1.5 px) at the first decision, then always the sample that continues it, wherever in the batch it is
  // drawn. The mean would move 1.5 px per step, and taking the batch's first sample would change speed.
  class RotatingPolicy : public ScriptedPolicy {
   public:
    RotatingPolicy() : ScriptedPolicy(Conditioning::kKeypoints, 0.5f) {}
    std::vector<PolicyPrediction> predictSamples(const PolicyObservation& o, int count) override {
      std::vector<PolicyPrediction> out;
      for (int k = 0; k < count; ++k) {
        PolicyPrediction p = predict(o);
        const float scale[] = {1.0f, 2.0f, 6.0f};
        p.dx *= scale[(k + decisions) % 3];
        out.push_back(p);
      }
      ++decisions;
      return out;
    }
    int decisions = 0;
  } policy;
  ClosedLoopOptions options;
  options.samples = 3;
  options.combine = ChunkCombination::kCoherent;
  options.bounds.rest_pull_time_s = 0.0;
  ClosedLoopRollout rollout(policy, unboundedRestAt(0.0), options);
  // The camera's frame is the policy's, so the chunks are not rescaled.
  double previous_x = rollout.step(cameraFrame(0, {})).facilitator.keypoints[kRWrist].x;
  for (int f = 1; f < 12; ++f) {
    const ClosedLoopStep s = rollout.step(cameraFrame(f, {}));
    EXPECT_NEAR(s.facilitator.keypoints[kRWrist].x - previous_x, 1.0, 1e-3) << "frame " << f;
    EXPECT_FLOAT_EQ(s.remaining.dx(0, 4), 1.0f) << "frame " << f;
    previous_x = s.facilitator.keypoints[kRWrist].x;
  }
  EXPECT_EQ(policy.decisions, 4);  // every 3 frames
  rollout.reset();                 // no plan after a reset: the medoid again
  EXPECT_FLOAT_EQ(rollout.step(cameraFrame(0, {})).remaining.dx(0, 4), 1.0f);
}

TEST(ClosedLoopRollout, TheRestDeadbandHoldsSlowMotionAndPassesFastMotion) {
  // The scripted wrist plans 1 px per step: 3 px over the 3 steps executed per decision.
  for (const double deadband : {2.0, 5.0}) {
    ScriptedPolicy policy(Conditioning::kKeypoints);
    ClosedLoopOptions options;
    options.bounds.rest_pull_time_s = 0.0;
    options.samples = 1;
    options.rest_deadbands.body_px = deadband;  // the wrist is an arm's
    ClosedLoopRollout rollout(policy, unboundedRestAt(0.0), options);
    const ClosedLoopStep first = rollout.step(cameraFrame(0, {}));
    const double wrist0 = first.facilitator.keypoints[kRWrist].x;
    // Held, the chunk still plans its later steps from where the wrist stands.
    EXPECT_FLOAT_EQ(first.remaining.dx(5, 4), deadband > 3.0 ? 3.0f : 6.0f);
    ClosedLoopStep s;
    for (int i = 1; i <= 9; ++i) s = rollout.step(cameraFrame(i, {}));
    EXPECT_NEAR(s.facilitator.keypoints[kRWrist].x, wrist0 + (deadband > 3.0 ? 0.0 : 9.0), 1e-3) << deadband;
  }
}

TEST(ClosedLoopRollout, RawConditioningAndBadOptionsAreConfigErrors) {
  ScriptedPolicy raw(Conditioning::kRaw);
  try {
    ClosedLoopRollout rollout(raw, restAt(0.0), ClosedLoopOptions{});
    ADD_FAILURE() << "raw conditioning closed the loop";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rendered"), std::string::npos) << e.what();
  }
  ScriptedPolicy keypoints(Conditioning::kKeypoints);
  EXPECT_THROW(ClosedLoopRollout(keypoints, RestPose{}, ClosedLoopOptions{}), ConfigError);
  ClosedLoopOptions too_many;
  too_many.execute_steps = 7;  // the horizon is 6
  EXPECT_THROW(ClosedLoopRollout(keypoints, restAt(0.0), too_many), ConfigError);
  const ClosedLoopOptions read = ClosedLoopOptions::fromConfig(ConfigNode::fromString(
      "self_radius_deg: 10\nrest_pull_time_s: 2\nmax_root_offset_deg: 3\nexecute_steps: 4\nsamples: 6\n"));
  EXPECT_EQ(read.samples, 6);
  EXPECT_EQ(read.combine, ChunkCombination::kMean);
  EXPECT_EQ(ClosedLoopOptions::fromConfig(ConfigNode::fromString("combine: coherent\n")).combine,
            ChunkCombination::kCoherent);
  EXPECT_THROW(ClosedLoopOptions::fromConfig(ConfigNode::fromString("combine: median\n")), ConfigError);
  EXPECT_NEAR(read.self_radius, 10 * M_PI / 180, 1e-12);
  EXPECT_NEAR(read.bounds.max_root_offset, 3 * M_PI / 180, 1e-12);
  EXPECT_EQ(read.execute_steps, 4);
  EXPECT_DOUBLE_EQ(read.bounds.rest_pull_time_s, 2.0);
  EXPECT_THROW(ClosedLoopOptions::fromConfig(ConfigNode::fromString("self_radius: 10\n")), ConfigError);
  EXPECT_THROW(ClosedLoopOptions::fromConfig(ConfigNode::fromString("bone_max_ratio: 0.8\n")), ConfigError);
  EXPECT_THROW(ClosedLoopOptions::fromConfig(ConfigNode::fromString("samples: 0\n")), ConfigError);
}

TEST(ClosedLoopRollout, DecisionsOnAWorkerThreadKeepTheMotionContinuous) {
  ScriptedPolicy policy(Conditioning::kKeypoints);
  ClosedLoopOptions options;
  options.bounds.rest_pull_time_s = 0.0;
  options.samples = 1;
  int decisions = 0;
  {
    ClosedLoopRollout rollout(policy, unboundedRestAt(0.0), options, DecisionThread::kWorker);
    EXPECT_EQ(rollout.decisions(), DecisionThread::kWorker);
    const ClosedLoopStep first = rollout.step(cameraFrame(0, {}));
    EXPECT_TRUE(first.decided);
    EXPECT_TRUE(first.waited);  // nothing to execute before the first chunk
    const double wrist0 = first.facilitator.keypoints[kRWrist].x;
    for (int i = 1; i <= 12; ++i) {  // within the bone bounds of a 12 px reach
      const ClosedLoopStep s = rollout.step(cameraFrame(i, {}));
      decisions += s.decided ? 1 : 0;
      // Every chunk asks for 1 px per frame; a chunk entered late joins it at the step for the frames that
      // passed, so the wrist moves 1 px every frame whichever chunk is executing.
      EXPECT_NEAR(s.facilitator.keypoints[kRWrist].x, wrist0 + i, 1e-3) << i;
      EXPECT_GE(s.lag_frames, 0);
      EXPECT_GE(s.remaining.steps(), 1);
    }
  }
  EXPECT_GE(decisions, 2);  // one due every 3 frames (a slow one delays the next)
  // Every chunk entered was predicted once; one more may have been in flight when the rollout ended.
  EXPECT_GE(static_cast<int>(policy.seen.size()), decisions + 1);
  EXPECT_LE(static_cast<int>(policy.seen.size()), decisions + 2);
}
