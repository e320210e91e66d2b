// Executing action chunks: the observation history a node hands the policy (newest first, strided, padded at
// the start of a stream) and receding-horizon stepping (execute k of H, the rest re-based to the present).
#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/observation_history.h"
#include "diffusion_facilitator/core/policy/receding_horizon.h"

using namespace diffusion_facilitator;

namespace {
ObservedFrame frameNumber(std::int64_t i) {
  ObservedFrame f;
  f.people.frame_index = i;
  return f;
}

// A chunk whose joint 0 moves 1 px per step in x and -2 px in y (cumulative: s + 1, -2 (s + 1)).
PolicyPrediction ramp(int steps) {
  PolicyPrediction p = zeroPrediction({4, 7}, steps);
  for (int s = 0; s < steps; ++s) {
    p.dx(s, 0) = static_cast<float>(s + 1);
    p.dy(s, 0) = static_cast<float>(-2 * (s + 1));
  }
  return p;
}
}  // namespace

TEST(ObservationHistory, NewestFirstStridedAndPaddedAtTheStart) {
  ObservationSpec spec;
  spec.history = 3;
  spec.history_stride = 2;
  ObservationHistory h(spec);
  EXPECT_THROW(h.observation(), InputError);
  h.push(frameNumber(0));
  PolicyObservation o = h.observation();
  ASSERT_EQ(o.frames.size(), 3u);
  for (const ObservedFrame& f : o.frames) EXPECT_EQ(f.people.frame_index, 0);  // padded with the first frame
  for (int i = 1; i <= 3; ++i) h.push(frameNumber(i));
  o = h.observation();
  EXPECT_EQ(o.frames[0].people.frame_index, 3);
  EXPECT_EQ(o.frames[1].people.frame_index, 1);
  EXPECT_EQ(o.frames[2].people.frame_index, 0);  // 3 - 4 = -1 is before the stream: the oldest stands in
  for (int i = 4; i <= 10; ++i) h.push(frameNumber(i));
  o = h.observation();
  EXPECT_EQ(o.frames[0].people.frame_index, 10);
  EXPECT_EQ(o.frames[1].people.frame_index, 8);
  EXPECT_EQ(o.frames[2].people.frame_index, 6);
  EXPECT_EQ(&o.current(), &o.frames[0]);
  h.reset();
  EXPECT_TRUE(h.empty());
}

TEST(RecedingHorizon, ExecutesKStepsThenAsksForADecision) {
  RecedingHorizon r(3);
  EXPECT_TRUE(r.needsDecision());
  EXPECT_THROW(r.remaining(), InputError);
  r.start(ramp(8));
  EXPECT_FALSE(r.needsDecision());
  // At the decision the whole chunk is ahead.
  PolicyPrediction now = r.remaining();
  EXPECT_EQ(now.steps(), 8);
  EXPECT_FLOAT_EQ(now.dx(0, 0), 1.f);
  r.advance();
  r.advance();
  // Two steps done: 6 left, measured from where the plan stands now (step 2 of the chunk).
  now = r.remaining();
  ASSERT_EQ(now.steps(), 6);
  EXPECT_FLOAT_EQ(now.dx(0, 0), 1.f);   // 3 - 2
  EXPECT_FLOAT_EQ(now.dy(0, 0), -2.f);  // -6 - -4
  EXPECT_FLOAT_EQ(now.dx(5, 0), 6.f);   // 8 - 2
  EXPECT_EQ(now.joints, (std::vector<int>{4, 7}));
  EXPECT_FALSE(r.needsDecision());
  r.advance();
  EXPECT_TRUE(r.needsDecision());  // k = 3 executed
  EXPECT_EQ(r.executed(), 3);
  // A short chunk asks for a decision once it is used up, even before k steps.
  RecedingHorizon long_k(10);
  long_k.start(ramp(2));
  long_k.advance();
  EXPECT_FALSE(long_k.needsDecision());
  long_k.advance();
  EXPECT_TRUE(long_k.needsDecision());
  EXPECT_THROW(RecedingHorizon(0), ConfigError);
  EXPECT_THROW(r.start(zeroPrediction({4}, 0)), InputError);
}

TEST(NoMotionPolicy, PredictsAZeroChunkOfTheSpecsHorizon) {
  ObservationSpec spec;
  spec.horizon = 12;
  spec.execute_steps = 4;
  NoMotionPolicy p(spec);
  const PolicyPrediction c = p.predict({});
  EXPECT_EQ(c.steps(), 12);
  EXPECT_EQ(c.joints, spec.joints);
  EXPECT_TRUE(c.dx.isZero() && c.dy.isZero());
  EXPECT_EQ(p.predictSamples({}, 3).size(), 3u);
  EXPECT_EQ(p.networkCallsPerDecision(), 0);
  EXPECT_THROW(p.predictSamples({}, 0), InputError);
}
