// The one place policies come from (policy_node, evaluate_policy, rollout_policy): the no-motion
// pseudo-checkpoint, and clear errors for a checkpoint that is not there.
#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/policy/policy_factory.h"

namespace diffusion_facilitator {
namespace {

TEST(PolicyFactory, NoMotionTakesTheConditioningItIsGiven) {
  auto policy = makeFacilitatorPolicy(kNoMotionCheckpoint, {}, Conditioning::kRaw);
  ASSERT_NE(policy, nullptr);
  EXPECT_EQ(policy->conditioning(), Conditioning::kRaw);
  EXPECT_EQ(policy->joints(), defaultFacilitatorJoints());
  EXPECT_EQ(describePolicy(*policy), policy->name());
}

TEST(PolicyFactory, NoMotionFollowsAnExpectedSpec) {
  ObservationSpec spec;
  spec.conditioning = Conditioning::kKeypoints;
  spec.horizon = 16;
  PolicyLoadOptions options;
  options.expected_spec = spec;
  auto policy = makeFacilitatorPolicy(kNoMotionCheckpoint, options, Conditioning::kRaw);
  EXPECT_EQ(policy->conditioning(), Conditioning::kKeypoints);
  EXPECT_EQ(policy->spec().horizon, 16);
}

TEST(PolicyFactory, MissingCheckpointsAreClearErrors) {
  EXPECT_THROW(makeFacilitatorPolicy(""), ConfigError);
  EXPECT_THROW(makeFacilitatorPolicy("/nonexistent/checkpoint"), FormatError);
  EXPECT_THROW(restPoseOf(kNoMotionCheckpoint), ConfigError);
}

}  // namespace
}  // namespace diffusion_facilitator
